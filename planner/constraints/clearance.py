"""Terrain clearance of the base (every knot) and of the swinging pad (swing knots after liftoff).

The signed distance to a polyline is not smooth, so each point is kept above
the lines of a few segments instead: ``n_s . (point - v_s) >= clearance``.
Which segments (`planes_under`) is decided once, from the initial guess: the
segment nearest to the point (at a convex vertex, the one of its two segments
the point is most in front of), plus each neighbour across a concave (valley)
vertex, whose line there runs below the terrain. Near the chosen segment this is
the signed distance itself; across a convex (peak) vertex the extended line
rises above the terrain, so it errs on the safe side. Caveats: enforced at the
knots only; a point that moves far from its guess keeps its guess's segments
(the plan reports the true signed distance, `Terrain.signed_distance`).
"""

import casadi as ca
import numpy as np

from .rows import Rows, mapped

FAMILY = "clearance"


def planes_under(terrain, point):
    """Indices of the segments whose half-planes keep ``point`` above the terrain (see module doc)."""
    point = np.asarray(point, dtype=float)
    vertices = terrain.vertices
    starts, direction = vertices[:-1], np.diff(vertices, axis=0)
    lengths = np.hypot(direction[:, 0], direction[:, 1])
    along = np.clip(np.einsum("kj,kj->k", point - starts, direction) / lengths ** 2, 0.0, 1.0)
    distance = np.hypot(*(starts + along[:, None] * direction - point).T)
    nearest = int(np.argmin(distance))
    turns = direction[:-1, 0] * direction[1:, 1] - direction[:-1, 1] * direction[1:, 0]   # > 0: valley
    corner = nearest - 1 if along[nearest] == 0.0 else nearest if along[nearest] == 1.0 else None
    if corner is not None and 0 <= corner < len(turns) and turns[corner] < 0:
        # nearest to a convex (peak) vertex: keep the side the point is in front of
        normals = np.column_stack([-direction[:, 1], direction[:, 0]]) / lengths[:, None]
        sides = [corner, corner + 1]
        nearest = max(sides, key=lambda s: float(normals[s] @ (point - starts[s])))
    chosen = [nearest]
    for neighbour, vertex in ((nearest - 1, nearest - 1), (nearest + 1, nearest)):
        if 0 <= neighbour < len(lengths) and turns[vertex] > 0:
            chosen.append(neighbour)
    return tuple(sorted(chosen))


def _above_function():
    point, plane, clearance = ca.SX.sym("point", 2), ca.SX.sym("plane", 4), ca.SX.sym("clearance")
    return ca.Function("above_plane", [point, plane, clearance],
                       [plane[2] * (point[0] - plane[0]) + plane[3] * (point[1] - plane[1]) - clearance],
                       ["point", "plane", "clearance"], ["slack"])


def constrain(problem):
    above = _above_function()
    rows = []
    for name, detail, clearance, assignments in (
            ("base_planes", "base above the terrain by robot.base_clearance", 0, _base_points(problem)),
            ("pad_planes", "swinging pad above the terrain by robot.pad_clearance", 1, _pad_points(problem))):
        points = [point for point, _, segments in assignments for _ in segments]
        knots = [knot for _, knot, segments in assignments for _ in segments]
        if points:
            slack = mapped(above, len(points), ca.horzcat(*points), problem.params[name][:, :len(points)],
                           problem.params["clearance"][clearance])
            rows.append(Rows(FAMILY, detail, slack, knots, 0.0, float("inf")))
    return rows


def _base_points(problem):
    """(base, knot, segments) at every knot, in the order of ``structure.base_planes``."""
    return [(s.base, s.id, problem.structure.base_planes[s.id]) for s in problem.knot_symbols]


def _pad_points(problem):
    """(swinging pad, knot, segments) at every air knot, in the order of ``structure.pad_planes``."""
    air = sorted((s.knot.air, s) for s in problem.knot_symbols if s.knot.air is not None)
    return [(s.pads[:, s.knot.lifted_leg], s.id, problem.structure.pad_planes[a]) for a, s in air]
