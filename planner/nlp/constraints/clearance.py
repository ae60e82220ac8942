"""Terrain clearance of the base and of the swinging pad, at the knots and along the straight motion between them.

Rows, at every knot for the base and at every air knot for the swinging pad:

- **planes**: ``n_s . (point - v_s) >= clearance`` for a few segments s. Which ones
  (`planes_under`) is decided from the configuration the structure was selected at:
  the segment nearest to the point (at a convex vertex, the one of its two segments
  the point is most in front of), plus each neighbour across a concave (valley) vertex,
  whose line there runs below the terrain. Near the chosen segment this is the signed
  distance itself; across a convex (peak) vertex the extended line rises above the
  terrain, so it errs on the safe side. A point also keeps above the planes of its
  neighbours on its path (`planner.nlp.solve.structure_of`) when no peak lies between them,
  so both ends of such an interval are above the same half-planes and, by convexity,
  so is the whole interval.
- **peak discs**, for every interval across a peak vertex ``w``: with ``u = (X0 + X1) / 2 - w``
  (the direction to the interval's middle), ``u . (X0 - w) >= c0 |u|`` and ``u . (X1 - w) >= c1 |u|``.
  ``u . (X(t) - w)`` is affine along the interval, so ``|X(t) - w| >= c(t)`` all along: the
  motion passes the peak at the required distance, and on either side of the peak's normal
  lines it is above that side's segment by as much as at its own end (linear in between).

The swinging pad's required clearance is ``robot.pad_clearance`` at air knots and 0 at
its footholds (liftoff and touchdown knots), linear in between (`planner.plan.motion`). Caveat:
the segments and peaks are those of the selection configuration (the guess, then the
solution, `planner.nlp.solve.solve` re-selects); `climb verify` computes the exact distance along
every interval.
"""

import casadi as ca
import numpy as np

from planner.nlp.constraints.rows import Rows

FAMILY = "clearance"


def planes_under(terrain, point):
    """Indices of the segments whose half-planes keep ``point`` above the terrain (see module doc)."""
    return planes_beside(turns_of(terrain), int(nearest_segments(terrain, [point])[0]))


def peaks_between(terrain, first, second):
    """Terrain vertices that are peaks (convex) between the segments nearest to ``first`` and ``second``."""
    return peaks_spanned(turns_of(terrain), *nearest_segments(terrain, [first, second]).tolist())


def planes_beside(turns, nearest):
    """`planes_under` of a point whose nearest segment (`nearest_segments`) is ``nearest``; ``turns``: `turns_of`."""
    chosen = [nearest]
    for neighbour, vertex in ((nearest - 1, nearest - 1), (nearest + 1, nearest)):
        if 0 <= neighbour < len(turns) + 1 and turns[vertex] > 0:
            chosen.append(neighbour)
    return tuple(sorted(chosen))


def peaks_spanned(turns, a, b):
    """`peaks_between` of two points whose nearest segments are ``a`` and ``b``."""
    return tuple(v for v in range(min(a, b) + 1, max(a, b) + 1) if turns[v - 1] < 0)


def peak_vertices(terrain):
    """Indices of the terrain's convex (peak) vertices: where the polyline turns right."""
    return [i + 1 for i in np.flatnonzero(turns_of(terrain) < 0)]


def turns_of(terrain):
    """Turn of every inner vertex of ``terrain``: > 0 valley, < 0 peak."""
    direction = np.diff(terrain.vertices, axis=0)
    return direction[:-1, 0] * direction[1:, 1] - direction[:-1, 1] * direction[1:, 0]


def nearest_segments(terrain, points):
    """(n,) the index of the segment nearest to each of ``points`` (n, 2); nearest to a convex (peak) vertex, the
    one of its two segments the point is most in front of."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    vertices = terrain.vertices
    starts, direction = vertices[:-1], np.diff(vertices, axis=0)
    lengths = np.hypot(direction[:, 0], direction[:, 1])
    relative = points[:, None, :] - starts[None]                                          # (n, segments, 2)
    along = np.clip(np.einsum("nkj,kj->nk", relative, direction) / lengths ** 2, 0.0, 1.0)
    distance = np.hypot(*np.moveaxis(relative - along[..., None] * direction, -1, 0))
    nearest = np.argmin(distance, axis=1)
    turns = turns_of(terrain)
    rows = np.arange(len(points))
    at = along[rows, nearest]
    corner = np.where(at == 0.0, nearest - 1, np.where(at == 1.0, nearest, -1))
    peak = (corner >= 0) & (corner < len(turns))
    peak[peak] = turns[corner[peak]] < 0
    if peak.any():
        normals = np.column_stack([-direction[:, 1], direction[:, 0]]) / lengths[:, None]
        sides = np.column_stack([corner, corner + 1])[peak]                               # (m, 2)
        front = np.einsum("mij,mij->mi", normals[sides], relative[rows[peak][:, None], sides])
        nearest[peak] = sides[np.arange(len(sides)), np.argmax(front, axis=1)]
    return nearest


def _above_function():
    point, plane, clearance = ca.SX.sym("point", 2), ca.SX.sym("plane", 4), ca.SX.sym("clearance")
    return ca.Function("above_plane", [point, plane, clearance],
                       [plane[2] * (point[0] - plane[0]) + plane[3] * (point[1] - plane[1]) - clearance],
                       ["point", "plane", "clearance"], ["slack"])


def _disc_function():
    start, end, vertex = ca.SX.sym("start", 2), ca.SX.sym("end", 2), ca.SX.sym("vertex", 2)
    clearance = ca.SX.sym("clearance", 2)
    u = 0.5 * (start + end) - vertex
    norm = ca.sqrt(ca.dot(u, u))
    return ca.Function("peak_disc", [start, end, vertex, clearance],
                       [ca.vertcat(ca.dot(u, start - vertex) - clearance[0] * norm,
                                   ca.dot(u, end - vertex) - clearance[1] * norm)],
                       ["start", "end", "vertex", "clearance"], ["slack"])


def constrain(problem):
    rows = _plane_rows(problem)
    structure, index = problem.structure, problem.indices
    for name, discs, what in (("base_discs", structure.base_discs, "base"),
                              ("pad_discs", structure.pad_discs, "swinging pad")):
        if not discs:
            continue
        first = problem.view([k for k, _ in discs])
        second = problem.view([k + 1 for k, _ in discs], first.template, "next_")
        if what == "base":
            ends = first.base, second.base
        else:
            legs = [problem.schedule.swinging_leg(k) for k, _ in discs]
            ends = first.pad(legs), second.pad(legs)
        disc = first.template.field(name, index.p(name)[:, :len(discs)])
        rows.append(Rows(FAMILY, f"{what} clears a terrain peak between the knots", first.template,
                         _disc_function()(*ends, disc[:2], disc[2:]), [k for k, _ in discs], 0.0, float("inf")))
    return rows


def _plane_rows(problem):
    above = _above_function()
    rows = []
    air = sorted((knot.air, k) for k, knot in enumerate(problem.knots) if knot.air is not None)
    base = [(k, None, segments) for k, segments in enumerate(problem.structure.base_planes)]
    pad = [(k, problem.knots[k].lifted_leg, problem.structure.pad_planes[a]) for a, k in air]
    for name, detail, clearance, assignments in (
            ("base_planes", "base above the terrain by robot.base_clearance", 0, base),
            ("pad_planes", "swinging pad above the terrain by robot.pad_clearance", 1, pad)):
        calls = [(k, leg) for k, leg, segments in assignments for _ in segments]
        if not calls:
            continue
        view = problem.view([k for k, _ in calls])
        point = view.base if clearance == 0 else view.pad([leg for _, leg in calls])
        plane = view.template.field(name, problem.indices.p(name)[:, :len(calls)])
        rows.append(Rows(FAMILY, detail, view.template, above(point, plane, view.param("clearance")[clearance]),
                         [k for k, _ in calls], 0.0, float("inf")))
    return rows
