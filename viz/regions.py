"""The regions of a plan's knots, as polygons and lines to draw (shared by rerun recordings and figures).

Every region is recomputed from the knot's supporting contacts with `models`, never read from the
NLP: the robust polygon (Or & Rimon Thm. 2), the nominal frictional strip (Thm. 1), the stable
region (Rimon et al. Sec. V: the three-leg strip or the two-leg half-line) and, during swings, the
bounded-sliding cone (Lemma 6.2) with ``theta_max`` from the scenario's sliding tolerance.
A degenerate stance that `models` refuses yields an empty region, not an error.
"""

import math
from dataclasses import dataclass

import numpy as np

from models import Contact, Wrench, WrenchBox
from models.equilibrium import equilibrium_multipliers, feasible_region, robust_region
from models.errors import ModelInputError
from models.sliding import sliding_cone, theta_max_from_tolerance
from models.stability import stable_region

EMPTY = np.zeros((0, 2))


@dataclass(frozen=True)
class Bounds:
    """An axis-aligned box [m] of the world frame (x right, y up)."""

    xmin: float
    xmax: float
    ymin: float
    ymax: float

    @property
    def box(self):
        return self.xmin, self.xmax, self.ymin, self.ymax


def plan_bounds(plan, margin=0.4, below=None):
    """The box around every knot's base, pads and COM, and the terrain under them, plus ``margin`` [m]
    (``below`` [m] under the lowest of them, default ``margin``)."""
    points = np.array([p for _, _, k in plan.knots for p in (k.com, k.base, *k.pads)], dtype=float)
    vertices = np.array(plan.scenario["terrain"]["vertices"], dtype=float)
    xmin, xmax = points[:, 0].min() - margin, points[:, 0].max() + margin
    under = vertices[(vertices[:, 0] >= xmin) & (vertices[:, 0] <= xmax)]
    ys = np.concatenate([points[:, 1], under[:, 1], np.interp([xmin, xmax], vertices[:, 0], vertices[:, 1])])
    return Bounds(float(xmin), float(xmax), float(ys.min() - (margin if below is None else below)),
                  float(ys.max() + margin))


def contacts_of(knot):
    """`models.Contact` of the knot's loaded pads (a point pad has infinite curvature)."""
    return [Contact(c.point, c.normal, c.mu, math.inf if c.pad_curvature is None else c.pad_curvature)
            for c in knot.contacts]


def box_of(plan):
    """The plan's disturbance box (weight-relative p, q)."""
    return WrenchBox(tuple(plan.disturbance["p"]), tuple(plan.disturbance["q"]))


def weight(plan):
    """[N] the robot's weight M g: base and pads."""
    robot = plan.scenario["robot"]
    return (robot["base_mass"] + robot["legs"] * robot["pad_mass"]) * plan.scenario["gravity"]


def nominal_forces(knot, box, weight):
    """[N] (contacts, 2): contact forces holding the nominal wrench (the weight ``weight`` [N] alone, p = q = 0).

    When the box holds (0, 0): the bilinear blend of the plan's forces at the box vertices that
    reproduces (0, 0); by linearity they hold the nominal wrench, by convexity they lie in the cones.
    A box without (0, 0) (a steady push) says nothing about the nominal wrench: then the forces of
    least total cone-edge multiplier (`models.equilibrium.equilibrium_multipliers`), or None if
    the stance cannot hold the weight alone.
    """
    (p_lo, p_hi), (q_lo, q_hi) = box.p, box.q
    if p_lo <= 0.0 <= p_hi and q_lo <= 0.0 <= q_hi:
        s = 0.5 if p_hi == p_lo else -p_lo / (p_hi - p_lo)
        t = 0.5 if q_hi == q_lo else -q_lo / (q_hi - q_lo)
        blend = np.array([(1 - s) * (1 - t), (1 - s) * t, s * (1 - t), s * t])   # WrenchBox.vertices order
        forces = np.asarray(knot.forces, dtype=float).reshape(len(blend), -1, 2)
        return np.tensordot(blend, forces, axes=1)
    contacts = contacts_of(knot)
    try:
        f = equilibrium_multipliers(contacts, knot.com)
    except ModelInputError:
        return None
    if f is None:
        return None
    return weight * np.array([f[2 * i] * np.asarray(c.edges[0]) + f[2 * i + 1] * np.asarray(c.edges[1])
                              for i, c in enumerate(contacts)])


def robust_polygon(knot, box, bounds):
    """CCW (n, 2) robust polygon of the knot's stance, clipped to ``bounds``."""
    try:
        return robust_region(contacts_of(knot), box).clip(*bounds.box)
    except ModelInputError:
        return EMPTY


def strip_polygon(knot, bounds):
    """CCW (n, 2) nominal frictional strip (unit weight, no torque), clipped to ``bounds``."""
    try:
        return feasible_region(contacts_of(knot), Wrench()).clip(*bounds.box)
    except ModelInputError:
        return EMPTY


def stable_shape(knot, bounds):
    """``("polygon" | "line", (n, 2))``: the stable region of the stance inside ``bounds``.

    Strips and half-planes are polygons; the two-leg half-line ``x = x0, y < y_max`` is a line.
    """
    try:
        region = stable_region(contacts_of(knot))
    except ModelInputError:
        return "polygon", EMPTY
    if region.is_empty:
        return "polygon", EMPTY
    lo, hi = region.x_interval
    lo, hi = max(lo, bounds.xmin), min(hi, bounds.xmax)
    top = min(region.y_max, bounds.ymax)
    if hi < lo or top < bounds.ymin:
        return "polygon", EMPTY
    if region.kind in ("line", "half_line") or hi - lo < 1e-9:
        return "line", np.array([[lo, bounds.ymin], [lo, top]])
    return "polygon", np.array([[lo, bounds.ymin], [hi, bounds.ymin], [hi, top], [lo, top]])


def sliding_polygon(liftoff, tolerance, bounds):
    """(3, 2) the Lemma 6.2 cone of a swing, from its liftoff knot: apex, then its two feet at ``bounds.ymin``.

    ``theta_max`` keeps every footprint within ``tolerance`` [m] (`theta_max_from_tolerance`);
    the cone holds the COM, so it is drawn in world coordinates from its apex down.
    """
    contacts = contacts_of(liftoff)
    try:
        theta_max = theta_max_from_tolerance(contacts, liftoff.com, tolerance)
        cone = sliding_cone(contacts, liftoff.com, min(theta_max, math.pi))
    except ModelInputError:
        return EMPTY
    (ax, ay), depth = cone.apex, max(cone.apex[1] - bounds.ymin, 0.0)
    half = cone.slope * depth
    return np.array([[ax - half, ay - depth], [ax, ay], [ax + half, ay - depth]])


def clip_polyline(points, bounds):
    """The parts of the polyline ``points`` inside ``bounds``: a list of (n, 2) arrays, split where it leaves."""
    points = np.asarray(points, dtype=float)
    parts, current = [], []
    for a, b in zip(points[:-1], points[1:]):
        inside = _clip_segment(a, b, bounds)
        if inside is not None and current and np.allclose(current[-1], inside[0]):
            current.append(inside[1])
            continue
        if len(current) > 1:
            parts.append(np.array(current))
        current = [] if inside is None else list(inside)
    if len(current) > 1:
        parts.append(np.array(current))
    return parts


def outline_parts(polygon, bounds, tolerance=1e-9):
    """The outline of a (clipped, CCW) ``polygon`` without its edges along a side of ``bounds``: those are cuts
    of the clipping, not edges of the region (a strip has none of its own). (n, 2) polylines in outline order,
    whose vertices, concatenated, are those of ``polygon`` (rotated; a box corner between two cuts left out).
    """
    polygon = np.asarray(polygon, dtype=float)
    if len(polygon) == 0:
        return []
    closed = np.vstack([polygon, polygon[:1]])
    cut = [_along_side(a, b, bounds, tolerance) for a, b in zip(closed[:-1], closed[1:])]
    if not any(cut):
        return [closed]
    parts, current = [], []
    start = cut.index(True) + 1
    for k in range(len(polygon)):
        e = (start + k) % len(polygon)
        if cut[e]:
            if current:
                parts.append(np.array(current))
            current = []
        else:
            current = (current or [closed[e]]) + [closed[e + 1]]
    if current:
        parts.append(np.array(current))
    return parts


def _along_side(a, b, bounds, tolerance):
    return any(abs(a[axis] - side) <= tolerance and abs(b[axis] - side) <= tolerance
               for axis, side in ((0, bounds.xmin), (0, bounds.xmax), (1, bounds.ymin), (1, bounds.ymax)))


def _clip_segment(a, b, bounds):
    """The part of the segment ``a``-``b`` inside ``bounds`` as two points, or None (Liang and Barsky, 1984)."""
    d, (t0, t1) = b - a, (0.0, 1.0)
    for p, q in ((-d[0], a[0] - bounds.xmin), (d[0], bounds.xmax - a[0]),
                 (-d[1], a[1] - bounds.ymin), (d[1], bounds.ymax - a[1])):
        if p == 0.0:
            if q < 0.0:
                return None
        elif p < 0.0:
            t0 = max(t0, q / p)
        else:
            t1 = min(t1, q / p)
    return None if t0 > t1 else (a + t0 * d, a + t1 * d)


def swing_knots(plan):
    """``[(leg, (g, ...))]``, one per swing: the swinging leg and the plan-order indices (as in `plan.knots`) of
    the swing's knots from its liftoff through its touchdown, the first knot of the next phase."""
    out, g = [], 0
    for p, phase in enumerate(plan.phases):
        if phase.kind == "swing":
            end = g + len(phase.knots) + (1 if p + 1 < len(plan.phases) else 0)
            out.append((phase.swing_leg, tuple(range(g, end))))
        g += len(phase.knots)
    return out


def swing_liftoffs(plan):
    """``{global knot index: liftoff PlanKnot}`` for every knot of a swing and the touchdown knot after it."""
    out, liftoff = {}, None
    for g, (p, _, knot) in enumerate(plan.knots):
        phase = plan.phases[p]
        if phase.kind == "swing":
            liftoff = knot if knot.liftoff else liftoff
            if liftoff is not None:
                out[g] = liftoff
        elif knot.touchdown and liftoff is not None:
            out[g] = liftoff
            liftoff = None
    return out
