"""Exact geometry of straight motions between knots against a polyline terrain.

Between two knots of a plan every body moves on a straight line at one common parameter
``t`` in [0, 1] (``planner/plan/motion.py``): ``X(t) = (1 - t) X0 + t X1``. Checking a few samples
of ``t`` can miss a short collision; this module decides the questions below exactly, from
the geometry of segments moving linearly, with no sampling in any pass/fail decision:

`path_clearance`
    a point moving on a segment against a clearance that varies linearly with ``t``
    (the swinging pad, the base). The distance to one terrain segment is convex along a
    straight path, so the minimum of distance minus clearance is found in closed form for
    every segment; the side of the terrain (body or ground) changes only where the path
    meets the terrain, which an exact segment-segment test finds.
`leg_sweep`
    a leg (the segment from the base to a pad, both ends moving) against the terrain,
    its pad end excluded. Two segments can start or stop meeting only at an instant where
    an endpoint of one lies on the other; those instants are roots of linear and quadratic
    polynomials in ``t``, solved in closed form, and a static segment test between them
    decides the rest.
`min_distance_along`
    the closest approach of two points moving linearly (closed form), for the inner bound
    of the leg-reach annulus between knots; the outer bound is at a knot by convexity.

"Exact" is up to floating-point rounding and one snap tolerance, `TOUCH` = 1e-12 m: a
point that close to a terrain segment lies on it (footholds computed in floating point sit
within rounding of their segment). The pad end of a leg owns a neighbourhood of
`PAD_TOLERANCE` along the leg. The terrain is a `models.Terrain` laid out left to right,
body on the left of the walk; beyond its end vertices the side is that of
`Terrain.signed_distance` (the extension of the end segments).

This module owns no physics and never imports ``planner`` or ``viz``.
"""

import math
import weakref
from dataclasses import dataclass

import numpy as np

from .errors import ModelInputError
from .geometry import finite_scalar, finite_vector
from .terrain import Terrain

TOUCH = 1e-12          # [m] a point this close to a terrain segment (within its span) lies on it
PAD_TOLERANCE = 1e-9   # [m] leg-terrain contacts this close to the pad end belong to its foothold
NEAR = 1e-6            # [m] segments farther than this from a motion's bounding box cannot touch it (>> TOUCH)
_CHUNK = 64            # motions decided together by `leg_sweeps` (bounds the size of its arrays)

__all__ = ["LegSweep", "PAD_TOLERANCE", "PathClearance", "TOUCH", "leg_sweep", "leg_sweeps", "min_distance_along",
           "path_clearance", "path_clearances"]


@dataclass(frozen=True)
class PathClearance:
    """Worst clearance of a straight path (`path_clearance`).

    slack : float    # [m] min over t of (signed distance - required clearance); < 0 fails
    t : float        # where the minimum is attained, in [0, 1]
    segment : int    # terrain segment nearest the path there
    """

    slack: float
    t: float
    segment: int


@dataclass(frozen=True)
class LegSweep:
    """Whether a moving leg meets the terrain (`leg_sweep`).

    crosses : bool          # the leg meets the terrain other than at its pad end, for some t (exact)
    t : float | None        # an instant where it does (the deepest one found); None if never
    depth : float           # [m] >= 0, how far the terrain pokes through the leg there (for messages)
    vertex : int | None     # the terrain vertex that pokes through (or touches the leg), if any
    """

    crosses: bool
    t: float | None
    depth: float
    vertex: int | None


# ---------------------------------------------------------------------------------------------
# terrain arrays, cached per Terrain (a Terrain is immutable)

class _Geometry:
    """Plain arrays of a terrain: segments, and the lines used for side changes."""

    def __init__(self, terrain):
        v = np.array(terrain.vertices, dtype=float)
        d = np.diff(v, axis=0)
        self.vertices = v
        self.starts = v[:-1]
        self.ends = v[1:]
        self.lengths = np.hypot(d[:, 0], d[:, 1])
        self.units = d / self.lengths[:, None]
        self.normals = np.column_stack([-self.units[:, 1], self.units[:, 0]])
        self.count = len(self.lengths)
        # The sign of Terrain.signed_distance changes across the polyline and, beyond its end
        # vertices, across the rays that extend the end segments: the "lines" are both.
        self.line_origin = np.vstack([self.starts, v[:1], v[-1:]])
        self.line_unit = np.vstack([self.units, -self.units[:1], self.units[-1:]])
        self.line_normal = np.column_stack([-self.line_unit[:, 1], self.line_unit[:, 0]])
        self.line_length = np.concatenate([self.lengths, [math.inf, math.inf]])
        n = len(v)
        self.vertex_pairs = np.triu_indices(n, 1)
        self.line_pairs = np.triu_indices(self.count, 1)
        self.box_lo, self.box_hi = np.minimum(self.starts, self.ends), np.maximum(self.starts, self.ends)


class _Near:
    """Per motion, the terrain segments whose bounding boxes come within `NEAR` of the motion's: a body that stays
    inside the convex hull of its end positions can touch no other. Arrays (motions, K') padded with NaN (a NaN
    segment has no events and meets nothing); ``vertices`` (motions, 2 K', 2): both ends of each kept segment."""

    def __init__(self, g, lo, hi):
        keep = np.all((g.box_lo <= hi[:, None] + NEAR) & (g.box_hi >= lo[:, None] - NEAR), axis=2)   # (motions, K)
        if len(keep) == 1:                                   # one motion: no padding
            order = np.flatnonzero(keep[0])[None]

            def gather(values):
                return values[order]
        else:
            width = int(keep.sum(axis=1).max(initial=0))
            order = np.argsort(~keep, axis=1, kind="stable")[:, :width]     # kept segments first, in terrain order
            kept = np.take_along_axis(keep, order, axis=1)

            def gather(values):
                out = values[order]
                out[~kept] = np.nan
                return out

        width = order.shape[1]

        self.count = width
        self.starts, self.ends, self.lengths = gather(g.starts), gather(g.ends), gather(g.lengths)
        self.units, self.normals = gather(g.units), gather(g.normals)
        self.vertices = np.concatenate([self.starts, self.ends], axis=1)


_CACHE = weakref.WeakKeyDictionary()


def _geometry(terrain):
    if not isinstance(terrain, Terrain):
        raise ModelInputError(f"terrain must be a models.Terrain, got {type(terrain).__name__}: {terrain!r}")
    geometry = _CACHE.get(terrain)
    if geometry is None:
        geometry = _CACHE[terrain] = _Geometry(terrain)
    return geometry


def _point(value, name):
    return np.array(finite_vector(value, name), dtype=float)


def _points(values, name):
    """(n, 2) the points ``values`` as `_point` checks each; one array operation when all are finite numbers."""
    array = np.array(values)
    if array.shape != (len(values), 2) or array.dtype.kind not in "biuf" or not np.isfinite(array).all():
        array = np.array([_point(value, name) for value in values]).reshape(-1, 2)
    return array.astype(float)


def _clearances(values, name):
    """(n,) the clearances ``values`` [m] as `finite_scalar` checks each (>= 0); one array operation when all are."""
    array = np.array(values)
    if array.shape != (len(values),) or array.dtype.kind not in "biuf" or not (np.isfinite(array) & (array >= 0)).all():
        array = np.array([finite_scalar(value, name, minimum=0.0) for value in values])
    return array.astype(float)


def _segment_distances(g, points):
    """(M, K) unsigned distances of ``points`` (M, 2) to every terrain segment."""
    rx = points[:, 0, None] - g.starts[:, 0]
    ry = points[:, 1, None] - g.starts[:, 1]
    s = np.clip(rx * g.units[:, 0] + ry * g.units[:, 1], 0.0, g.lengths)
    return np.hypot(rx - s * g.units[:, 0], ry - s * g.units[:, 1])


def _linear_roots(a, b):
    """Roots t of a + b t = 0 (elementwise; non-finite where b = 0)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return -a / b


def _quadratic_roots(a, b, c, axis=None):
    """Both roots of a t^2 + b t + c = 0 and the extremum -b / 2a, elementwise, stable.

    Non-real or undefined entries come back non-finite. A linear equation (a = 0) gives its
    root. The extremum is returned too so that a tangency (double root) lost to rounding
    still yields its instant: extra candidate instants never change an exact answer. The
    three are concatenated flat, or along ``axis``.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        disc = b * b - 4.0 * a * c
        root = np.sqrt(np.where(disc >= 0.0, disc, np.nan))
        q = -0.5 * (b + np.where(b >= 0.0, root, -root))
        r1 = q / a
        r2 = c / q
        linear = a == 0.0
        r1 = np.where(linear, -c / b, r1)
        r2 = np.where(linear, np.nan, r2)
        extremum = -b / (2.0 * a)
    if axis is None:
        return np.concatenate([r1.ravel(), r2.ravel(), extremum.ravel()])
    return np.concatenate([r1, r2, extremum], axis=axis)


def _unit_interval(values):
    values = values[np.isfinite(values)]
    return values[(values >= 0.0) & (values <= 1.0)]


# ---------------------------------------------------------------------------------------------
# path_clearance

def path_clearance(terrain, start, end, clearance_start, clearance_end):
    """Worst clearance of the straight path from ``start`` to ``end`` against ``terrain``.

    The path is ``P(t) = (1 - t) start + t end`` and the required clearance
    ``c(t) = (1 - t) clearance_start + t clearance_end``, for t in [0, 1]. The result is
    ``slack = min_t (sd(P(t)) - c(t))`` with ``sd`` = `Terrain.signed_distance` (positive on
    the body side), the ``t`` where it is attained and the terrain segment nearest there.

    Parameters
    ----------
    terrain : models.Terrain
    start, end : (x, y)                      # [m] the path's ends (t = 0, t = 1)
    clearance_start, clearance_end : float   # [m] >= 0, required clearance at the ends

    Returns
    -------
    PathClearance

    Notes
    -----
    Why the sign of ``slack`` is exact:

    1. *Unsigned part.* For terrain segment k, ``d_k(P(t))`` is the distance to a convex set
       composed with an affine map, hence convex in t, and ``g_k = d_k(P(t)) - c(t)`` is convex.
       The projection parameter of P(t) on segment k is affine in t, so [0, 1] splits into at
       most three pieces: on the middle one g_k = |h0 + t hv| - c(t) (piecewise linear, kink
       at the line crossing), on the outer ones g_k = |P(t) - w| - c(t) for an end vertex w,
       whose stationary point solves ``tau / sqrt(h^2 + tau^2) = c' / |P'|`` in closed form
       (tau: arc length from the closest approach, h: distance of w from the path's line;
       none when |c'| >= |P'|). A convex function's minimum over a piece is at its stationary
       point or at a piece end, so ``m = min_k min_t g_k`` is the minimum over these
       candidates, evaluated with the true distance: exact to rounding.
    2. *Side.* sd(P(t)) changes sign only where the path meets the terrain (or, beyond the
       end vertices, the extension rays that `Terrain.signed_distance` uses). An exact
       segment-segment test against every segment gives those instants; between two of them
       the path stays on one side, given by sd at the midpoint. An end point within `TOUCH`
       of a segment is on it: a pad leaving its foothold (clearance 0 there) touches at t = 0
       and then lies on the side it moves to, so lifting off gives slack >= 0 and leaving
       into the ground gives slack < 0.
    3. On the body side ``sd - c = d - c >= m``; on the ground side ``sd - c = -(d + c) < 0``.
       So ``slack = min(m, ground)`` with ``ground = -max (d + c)`` over the ground pieces,
       and ``slack >= 0`` exactly when no piece is on the ground side and ``m >= 0``. A slack
       within `TOUCH` of 0 is a touch and is returned as 0.0 (a foothold is on its segment only
       to rounding, so lifting off it would otherwise give -1e-17 or +1e-17 by chance).
       ``d = min_k d_k`` is a minimum of convex pieces (vertex and line distances), so its
       maximum on a piece lies where two of them are equal: every pairwise equation
       (linear or quadratic in t) is solved, which makes the depth exact as well.

    The cost is a few vectorised passes over the K segments (and O(K^2) candidate instants,
    only when the path goes under the terrain).
    """
    g = _geometry(terrain)
    p0 = _point(start, "start")
    p1 = _point(end, "end")
    c0 = finite_scalar(clearance_start, "clearance_start", minimum=0.0)
    c1 = finite_scalar(clearance_end, "clearance_end", minimum=0.0)
    slack, t, segment = _path_clearance(g, terrain, p0, p1, c0, c1)
    if abs(slack) <= TOUCH:
        slack = 0.0       # touching, within the snap tolerance (e.g. a foothold off by rounding)
    return PathClearance(slack=slack, t=t, segment=segment)


def path_clearances(terrain, paths):
    """`path_clearance` of every ``(start, end, clearance_start, clearance_end)`` of ``paths``: the same PathClearance
    each.

    The common case, a path that meets the terrain (or an end ray) nowhere but possibly at its ends and whose
    midpoint is on the body side, has no ground piece: its slack is the unsigned minimum of step 1, evaluated
    for all such paths at once on the segments that can attain it (`_unsigned_mins`). Any other path is
    `path_clearance`'s own computation.
    """
    g = _geometry(terrain)
    p0 = _points([start for start, _, _, _ in paths], "start")
    p1 = _points([end for _, end, _, _ in paths], "end")
    c0 = _clearances([c for _, _, c, _ in paths], "clearance_start")
    c1 = _clearances([c for _, _, _, c in paths], "clearance_end")
    aloft = np.concatenate([_aloft(g, terrain, p0[i:i + _CHUNK], p1[i:i + _CHUNK]) for i in range(0, len(p0), _CHUNK)]
                           or [np.zeros(0, dtype=bool)])
    out = [None] * len(paths)
    simple = np.flatnonzero(aloft)
    for i in range(0, len(simple), _CHUNK):
        rows = simple[i:i + _CHUNK]
        for row, (slack, t, segment) in zip(rows, _unsigned_mins(g, p0[rows], p1[rows], c0[rows], c1[rows])):
            out[row] = (slack, t, segment)
    for row in np.flatnonzero(~aloft):
        out[row] = _path_clearance(g, terrain, p0[row], p1[row], float(c0[row]), float(c1[row]))
    return [PathClearance(slack=0.0 if abs(slack) <= TOUCH else slack, t=t, segment=segment)
            for slack, t, segment in out]


def _aloft(g, terrain, p0, p1):
    """(paths,) whether each path has no ground piece because it meets no terrain line (segment or end ray) but
    at its ends, and its midpoint is on the body side (`_ground_pieces` then finds the one piece [0, 1] aloft)."""
    near = _Near(g, np.minimum(p0, p1), np.maximum(p0, p1))
    lines = [(near.starts, near.units, near.normals, near.lengths)]
    for origin, unit in ((g.line_origin[-2], g.line_unit[-2]), (g.line_origin[-1], g.line_unit[-1])):   # end rays
        lines.append((np.broadcast_to(origin, (len(p0), 1, 2)), np.broadcast_to(unit, (len(p0), 1, 2)),
                      np.broadcast_to((-unit[1], unit[0]), (len(p0), 1, 2)), np.full((len(p0), 1), math.inf)))
    inside = np.zeros(len(p0), dtype=bool)
    for origin, unit, normal, length in lines:
        ax, ay = p0[:, 0, None] - origin[..., 0], p0[:, 1, None] - origin[..., 1]
        bx, by = p1[:, 0, None] - origin[..., 0], p1[:, 1, None] - origin[..., 1]
        with np.errstate(invalid="ignore"):
            sa, sb = ax * unit[..., 0] + ay * unit[..., 1], bx * unit[..., 0] + by * unit[..., 1]
            ha, hb = ax * normal[..., 0] + ay * normal[..., 1], bx * normal[..., 0] + by * normal[..., 1]
            colinear, t = _cross_lines(ha, hb, sa, sb, length)
            colinear &= np.isfinite(sa)
        inside |= colinear.any(axis=1) | ((t > 0.0) & (t < 1.0)).any(axis=1)
    aloft = ~inside
    if aloft.any():
        v = p1 - p0
        sides = np.atleast_1d(terrain.signed_distance(p0[aloft] + 0.5 * v[aloft]))
        speed = np.hypot(v[aloft, 0], v[aloft, 1])
        touch = (speed <= TOUCH) & (np.abs(sides) <= TOUCH)       # a touch, at most 2 TOUCH deep: no piece
        aloft[np.flatnonzero(aloft)] = touch | (sides >= 0.0)
    return aloft


def _unsigned_mins(g, p0, p1, c0, c1):
    """``(slack, t, segment)`` of `_unsigned_min` for paths (n, 2), all at once: each on the segments whose distance
    from its bounding box, less its largest clearance, is at most its value at t = 0 on the nearest segment (the
    others are farther all along, so the minimum and its first attainer are the same), packed per path in terrain
    order with padding that never attains the minimum."""
    v = p1 - p0
    start = _segment_distances(g, p0).min(axis=1) - c0
    beyond = np.maximum(0.0, g.box_lo[None] - np.maximum(p0, p1)[:, None])      # (paths, K, 2): per axis, the
    before = np.maximum(0.0, np.minimum(p0, p1)[:, None] - g.box_hi[None])      # segment's box past the path's
    gap = np.hypot(*np.maximum(beyond, before).transpose(2, 0, 1))                # box to box
    near = gap - np.maximum(c0, c1)[:, None] <= start[:, None] + NEAR
    keep = np.argsort(~near, axis=1, kind="stable")[:, :max(int(near.sum(axis=1).max(initial=0)), 1)]
    return _unsigned_min(g, keep, np.take_along_axis(near, keep, axis=1), p0, v, c0, c1)


def _unsigned_min(g, keep, valid, p0, v, c0, c1):
    """``[(slack, t, segment)]``: min_t min_k (d_k(P(t)) - c(t)) over the closed-form candidates (step 1 of the
    notes) of each path (p0, v = P'(t): (n, 2)) on its segments ``keep`` (n, kept) where ``valid``, and its first
    attainer in the order of ``keep``."""
    n = len(p0)
    starts, ends, lengths = g.starts[keep], g.ends[keep], g.lengths[keep]
    ux, uy, nx, ny = g.units[keep, 0], g.units[keep, 1], g.normals[keep, 0], g.normals[keep, 1]
    vx, vy, x0, y0 = v[:, 0, None], v[:, 1, None], p0[:, 0, None], p0[:, 1, None]
    dc = c1 - c0
    speed = np.array([math.hypot(x, y) for x, y in v.tolist()]).reshape(n)
    rx, ry = x0 - starts[..., 0], y0 - starts[..., 1]
    s0, sv = rx * ux + ry * uy, vx * ux + vy * uy
    h0, hv = rx * nx + ry * ny, vx * nx + vy * ny
    columns = [np.zeros_like(s0), np.ones_like(s0), _linear_roots(s0, sv), _linear_roots(s0 - lengths, sv),
               _linear_roots(h0, hv)]
    curved = (speed > 0.0) & (np.abs(dc) < speed)      # else only the five columns above (t = 0 pads the rest)
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = dc / speed
        lean = (kappa / np.sqrt(1.0 - kappa * kappa) / speed)[:, None]
        for w in (starts, ends):
            qx, qy = x0 - w[..., 0], y0 - w[..., 1]
            closest = -(qx * vx + qy * vy) / (speed * speed)[:, None]
            offset = np.abs(vx * qy - vy * qx) / speed[:, None]
            columns.append(np.where(curved[:, None], closest + lean * offset, 0.0))
    t = np.stack(columns, axis=-1)                                                # (paths, kept, candidates)
    t = np.where(np.isfinite(t), np.clip(t, 0.0, 1.0), 0.0)
    px = x0[..., None] + t * vx[..., None] - starts[..., 0, None]
    py = y0[..., None] + t * vy[..., None] - starts[..., 1, None]
    s = np.clip(px * ux[..., None] + py * uy[..., None], 0.0, lengths[..., None])
    d = np.hypot(px - s * ux[..., None], py - s * uy[..., None])
    f = np.where(valid[..., None], d - (c0[:, None, None] + dc[:, None, None] * t), np.inf)
    first = np.argmin(f.reshape(n, -1), axis=1)
    k, j = np.divmod(first, f.shape[2])
    rows = np.arange(n)
    return list(zip(f[rows, k, j].tolist(), t[rows, k, j].tolist(), keep[rows, k].tolist()))


def _path_clearance(g, terrain, p0, p1, c0, c1):
    v = p1 - p0
    dc = c1 - c0
    speed = math.hypot(v[0], v[1])
    every = np.arange(g.count)[None]
    (m, t_m, seg_m), = _unsigned_min(g, every, np.ones(every.shape, dtype=bool), p0[None], v[None],
                                     np.array([c0]), np.array([c1]))
    ground = _ground_pieces(g, terrain, p0, p1, v, speed)
    if not ground:
        return m, t_m, seg_m
    value, t_g, seg_g = _deepest(g, p0, v, c0, dc, speed, ground)
    if m <= value:
        return m, t_m, seg_m
    return value, t_g, seg_g


def _cross_lines(ha, hb, sa, sb, lengths):
    """``(colinear, t)`` of a segment a-b against every terrain line: heights ``ha, hb`` above each line and
    arc positions ``sa, sb`` along it (heights within `TOUCH` snap to 0); ``t`` is the segment parameter
    where it meets the line within ``[0, length]`` (NaN where it does not, or runs along it: ``colinear``)."""
    ha = np.where(np.abs(ha) <= TOUCH, 0.0, ha)
    hb = np.where(np.abs(hb) <= TOUCH, 0.0, hb)
    colinear = (ha == 0.0) & (hb == 0.0)
    meets = ~colinear & (ha * hb <= 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(meets, ha / (ha - hb), np.nan)
        s = sa + t * (sb - sa)
    return colinear, np.where(meets & (s >= -TOUCH) & (s <= lengths + TOUCH), t, np.nan)


def _crossings(g, p0, p1):
    """Instants where the segment p0-p1 meets a terrain segment or an end ray, and overlaps.

    Returns (instants, overlaps): the instants of proper or touching contacts and the
    [t_lo, t_hi] intervals where the path runs along a line (colinear within `TOUCH`).
    """
    ox, oy = g.line_origin[:, 0], g.line_origin[:, 1]
    ux, uy = g.line_unit[:, 0], g.line_unit[:, 1]
    nx, ny = g.line_normal[:, 0], g.line_normal[:, 1]
    ax, ay, bx, by = p0[0] - ox, p0[1] - oy, p1[0] - ox, p1[1] - oy
    sa, sb = ax * ux + ay * uy, bx * ux + by * uy
    colinear, t = _cross_lines(ax * nx + ay * ny, bx * nx + by * ny, sa, sb, g.line_length)
    instants = [t[~np.isnan(t)]]
    overlaps = []
    for k in np.flatnonzero(colinear):
        lo_s, hi_s, ds = -TOUCH - sa[k], g.line_length[k] + TOUCH - sa[k], sb[k] - sa[k]
        if ds == 0.0:
            if lo_s <= 0.0 <= hi_s:
                overlaps.append((0.0, 1.0))
            continue
        lo, hi = sorted((lo_s / ds, hi_s / ds))
        lo, hi = max(lo, 0.0), min(hi, 1.0)
        if lo <= hi:
            overlaps.append((lo, hi))
            instants.append(np.array([lo, hi]))
    return np.concatenate(instants), overlaps


def _ground_pieces(g, terrain, p0, p1, v, speed):
    """The [t_a, t_b] pieces of the path on the ground side (step 2 of the notes)."""
    instants, overlaps = _crossings(g, p0, p1)
    ts = np.unique(np.concatenate([[0.0, 1.0], np.clip(instants, 0.0, 1.0)]))
    mids = 0.5 * (ts[:-1] + ts[1:])
    keep = np.ones(len(mids), dtype=bool)
    for lo, hi in overlaps:
        keep &= ~((mids >= lo) & (mids <= hi))
    if not keep.any():
        return []
    points = p0 + mids[keep, None] * v
    side = np.atleast_1d(terrain.signed_distance(points))
    pieces = []
    for (a, b), sd in zip(zip(ts[:-1][keep], ts[1:][keep]), side):
        if (b - a) * speed <= TOUCH and abs(sd) <= TOUCH:
            continue          # a touch, at most 2 TOUCH deep
        if sd < 0.0:
            pieces.append((float(a), float(b)))
    return pieces


def _deepest(g, p0, v, c0, dc, speed, pieces):
    """-max (d + c) over the ground pieces: at a piece end or where two distance pieces are equal."""
    w = g.vertices
    qx, qy = p0[0] - w[:, 0], p0[1] - w[:, 1]
    q0 = qx * qx + qy * qy                         # |P(t) - w|^2 = q0 + 2 q1 t + speed^2 t^2
    q1 = qx * v[0] + qy * v[1]
    h0 = (p0[0] - g.starts[:, 0]) * g.normals[:, 0] + (p0[1] - g.starts[:, 1]) * g.normals[:, 1]
    hv = v[0] * g.normals[:, 0] + v[1] * g.normals[:, 1]
    i, j = g.vertex_pairs
    k, l = g.line_pairs
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex_vertex = (q0[j] - q0[i]) / (2.0 * (q1[i] - q1[j]))
        line_line = np.concatenate([(h0[l] - h0[k]) / (hv[k] - hv[l]), -(h0[k] + h0[l]) / (hv[k] + hv[l])])
    # (h0 + hv t)^2 = q0 + 2 q1 t + speed^2 t^2, every line with every vertex
    a = (hv * hv - speed * speed)[:, None] + np.zeros(len(w))
    b = 2.0 * (h0[:, None] * hv[:, None] - q1[None, :])
    c = (h0 * h0)[:, None] - q0[None, :]
    candidates = np.concatenate([vertex_vertex, line_line, _quadratic_roots(a, b, c)])
    candidates = _unit_interval(candidates)
    lows = np.array([p[0] for p in pieces])
    highs = np.array([p[1] for p in pieces])
    index = np.searchsorted(lows, candidates, side="right") - 1
    inside = (index >= 0) & (candidates <= highs[np.maximum(index, 0)])
    t = np.concatenate([lows, highs, 0.5 * (lows + highs), candidates[inside]])
    points = p0 + t[:, None] * v
    distances = _segment_distances(g, points)
    depth = distances.min(axis=1) + c0 + dc * t
    best = int(np.argmax(depth))
    return -float(depth[best]), float(t[best]), int(np.argmin(distances[best]))


# ---------------------------------------------------------------------------------------------
# leg_sweep

def leg_sweep(terrain, base0, base1, pad0, pad1, pad_tolerance=PAD_TOLERANCE):
    """Whether the leg from base(t) to pad(t) meets ``terrain`` other than at its pad end.

    ``base(t) = (1 - t) base0 + t base1`` and ``pad(t) = (1 - t) pad0 + t pad1``, t in [0, 1].
    The leg at t is the segment from base(t) to pad(t); its pad end is excluded (a loaded pad
    rests on its foothold, and a swinging pad's own clearance is `path_clearance`'s
    business), so are contacts within ``pad_tolerance`` of it along the leg. The base end is
    not excluded: a base on the terrain touches it, which counts as crossing.

    Parameters
    ----------
    terrain : models.Terrain
    base0, base1 : (x, y)       # [m] base at t = 0 and t = 1
    pad0, pad1 : (x, y)         # [m] pad at t = 0 and t = 1 (equal for a loaded leg)
    pad_tolerance : float       # [m] >= 0, the pad end's own neighbourhood along the leg

    Returns
    -------
    LegSweep

    Notes
    -----
    Why it is exact (continuous collision detection by events): whether two segments meet
    can change, as they move continuously, only at an instant where an endpoint of one lies
    on the other. For the leg against terrain segment j these instants are roots of

    * ``n_j . (B(t) - w_j) = 0`` and ``n_j . (P(t) - w_j) = 0`` (an end of the leg on the
      line of segment j; linear in t), with ``u_j . (X(t) - w_j) in {0, L_j}`` for the case
      where that end slides along the line itself (linear);
    * ``cross(P(t) - B(t), w - B(t)) = 0`` for every terrain vertex w (w on the leg's line;
      quadratic in t, solved in closed form, its extremum kept for tangencies).

    The pad-end events also cover the half-open leg: a contact can enter the leg through
    its pad end only when the pad is on the terrain, and a pad resting on segment j meets
    it elsewhere only when the base is on the line of segment j (a root above). Between
    consecutive events the answer is constant, so a static segment-segment test at every
    event and at every midpoint between events decides ``crosses`` exactly; extra instants
    never change it. The static test snaps orientations within `TOUCH` to zero, so
    touching (a grazed vertex, the base on the terrain, a colinear overlap) counts as
    meeting.

    ``depth`` is for messages only: at a crossing instant each stretch of the leg inside
    the ground has both ends on the terrain, and the terrain between them pokes through
    the leg by the largest distance of its vertices from the leg's line (a stretch that
    ends at a base or pad under the terrain counts that end's depth). It is maximised over
    the crossing instants found and a grid, then refined by zooming into the best bracket.

    A leg wholly inside the ground (its base under the terrain, never touching it) does not
    meet the terrain and gives ``crosses=False``: the base's own `path_clearance` fails then.
    """
    return leg_sweeps(terrain, [(base0, base1, pad0, pad1)], pad_tolerance)[0]


def leg_sweeps(terrain, motions, pad_tolerance=PAD_TOLERANCE):
    """`leg_sweep` of every ``(base0, base1, pad0, pad1)`` of ``motions``: a list of LegSweep, the same each.

    Which legs meet the terrain is decided for all of them at once, each against the segments near it
    (`_Near`: a leg stays inside the convex hull of its four end positions, and the events of segments it
    cannot reach change nothing); the instant and depth of a crossing leg come from the whole terrain, as in
    `leg_sweep`'s notes.
    """
    g = _geometry(terrain)
    tol = finite_scalar(pad_tolerance, "pad_tolerance", minimum=0.0)
    ends = np.array([[_point(b0, "base0"), _point(b1, "base1"), _point(q0, "pad0"), _point(q1, "pad1")]
                     for b0, b1, q0, q1 in motions], dtype=float).reshape(-1, 4, 2)
    crosses = np.concatenate([_crossing(g, ends[i:i + _CHUNK], tol) for i in range(0, len(ends), _CHUNK)]
                             or [np.zeros(0, dtype=bool)])
    return [_worst_crossing(g, terrain, b0, b1 - b0, q0, q1 - q0, tol) if crossing
            else LegSweep(crosses=False, t=None, depth=0.0, vertex=None)
            for (b0, b1, q0, q1), crossing in zip(ends, crosses)]


def _instants(events):
    """The instants of the static tests (legs along the first axis, NaN entries ignored): 0, 1, every event in
    [0, 1] and the midpoint of every two consecutive ones (`leg_sweep`'s notes)."""
    events = np.where((events >= 0.0) & (events <= 1.0), events, np.nan)
    ts = np.sort(np.concatenate([np.zeros(events.shape[:-1] + (1,)), np.ones(events.shape[:-1] + (1,)), events],
                                axis=-1), axis=-1)
    return np.concatenate([ts, 0.5 * (ts[..., :-1] + ts[..., 1:])], axis=-1)


def _crossing(g, ends, tol):
    """(legs,) whether each leg of ``ends`` (legs, 4, 2: base0, base1, pad0, pad1) meets the terrain away from its
    pad end for some t, each against the segments near it: the static test at every event and between events."""
    near = _Near(g, ends.min(axis=1), ends.max(axis=1))
    if near.count == 0:
        return np.zeros(len(ends), dtype=bool)
    b0, q0 = ends[:, 0], ends[:, 2]
    db, dq = ends[:, 1] - b0, ends[:, 3] - q0
    instants = _instants(_leg_events(near, b0, db, q0, dq))[..., None]        # (legs, instants, 1)
    with np.errstate(invalid="ignore"):
        hits = _leg_hits(near, b0[:, None] + instants * db[:, None], q0[:, None] + instants * dq[:, None], tol)
    return hits.any(axis=-1)


def _leg_events(g, b0, db, q0, dq):
    """Every instant where a leg end meets a segment's line or a vertex the leg's line: the roots (any t, not
    finite where there is none), along the last axis. Legs (..., 2) against segments (..., K) of ``g``."""
    roots = []
    for x0, dx in ((b0, db), (q0, dq)):
        rx, ry = x0[..., 0, None] - g.starts[..., 0], x0[..., 1, None] - g.starts[..., 1]
        h0 = rx * g.normals[..., 0] + ry * g.normals[..., 1]
        hv = dx[..., 0, None] * g.normals[..., 0] + dx[..., 1, None] * g.normals[..., 1]
        s0 = rx * g.units[..., 0] + ry * g.units[..., 1]
        sv = dx[..., 0, None] * g.units[..., 0] + dx[..., 1, None] * g.units[..., 1]
        roots += [_linear_roots(h0, hv), _linear_roots(s0, sv), _linear_roots(s0 - g.lengths, sv)]
    # cross(e0 + t de, r0 - t db) with e = P - B, r = w - B
    (e0x, e0y), (dex, dey) = _columns(q0 - b0), _columns(dq - db)
    dbx, dby = _columns(db)
    r0x, r0y = g.vertices[..., 0] - b0[..., 0, None], g.vertices[..., 1] - b0[..., 1, None]
    c = e0x * r0y - e0y * r0x
    b = (e0x * -dby - e0y * -dbx) + (dex * r0y - dey * r0x)
    a = np.broadcast_to(dex * -dby - dey * -dbx, c.shape)
    roots.append(_quadratic_roots(a, b, c, axis=-1))
    return np.concatenate(roots, axis=-1)


def _columns(v):
    """The components of vectors (..., 2), each shaped (..., 1) to broadcast against segments."""
    return v[..., 0, None], v[..., 1, None]


def _leg_contacts(g, base, pad):
    """Static leg-terrain geometry at M instants: base (..., M, 2), pad (..., M, 2).

    Returns the (..., M, K) arrays: base distance to each segment, ``lam`` (leg parameter of a
    proper or touching contact, NaN if none) and the colinear overlap as leg parameters
    ``(lam_lo, lam_hi)`` (NaN if none); then the (..., M, 1) leg lengths.
    """
    e = pad - base
    length = np.hypot(e[..., 0], e[..., 1])[..., None]
    # segments (K, 2) or, per leg, (legs, K, 2): broadcast against the instants of base and pad (..., M, 2)
    sx, sy = g.starts[..., None, :, 0], g.starts[..., None, :, 1]
    ux, uy, nx, ny = (g.units[..., None, :, 0], g.units[..., None, :, 1], g.normals[..., None, :, 0],
                      g.normals[..., None, :, 1])
    lengths = g.lengths[..., None, :]
    bx, by = base[..., 0, None] - sx, base[..., 1, None] - sy
    px, py = pad[..., 0, None] - sx, pad[..., 1, None] - sy
    sb, sp = bx * ux + by * uy, px * ux + py * uy
    base_distance = np.hypot(bx - np.clip(sb, 0.0, lengths) * ux, by - np.clip(sb, 0.0, lengths) * uy)
    colinear, lam = _cross_lines(bx * nx + by * ny, px * nx + py * ny, sb, sp, lengths)
    with np.errstate(divide="ignore", invalid="ignore"):
        # colinear: the leg's arc range [sb, sp] against [0, L], back to leg parameters
        lo = np.maximum(np.minimum(sb, sp), -TOUCH)
        hi = np.minimum(np.maximum(sb, sp), lengths + TOUCH)
        overlap = colinear & (lo <= hi)
        ds = sp - sb
        lam_a = np.where(ds != 0.0, (lo - sb) / ds, 0.0)
        lam_b = np.where(ds != 0.0, (hi - sb) / ds, 0.0)
    lam_lo = np.where(overlap, np.clip(np.minimum(lam_a, lam_b), 0.0, 1.0), np.nan)
    lam_hi = np.where(overlap, np.clip(np.maximum(lam_a, lam_b), 0.0, 1.0), np.nan)
    return base_distance, lam, lam_lo, lam_hi, length


def _leg_hits(g, base, pad, tol, contacts=None):
    """(..., M) whether the leg meets the terrain away from its pad end, at each of M instants."""
    base_distance, lam, lam_lo, lam_hi, length = contacts or _leg_contacts(g, base, pad)
    with np.errstate(invalid="ignore"):
        proper = (1.0 - lam) * length > tol
        overlap = (1.0 - lam_lo) * length > tol     # the overlap point farthest from the pad
    return (base_distance <= TOUCH).any(axis=-1) | (proper | overlap).any(axis=-1)


def _pokes(g, terrain, base, pad, tol):
    """(depth [m], vertex or -1, crosses) of the terrain poking through the leg, each (M,), at M instants.

    Along the leg, the contacts with the terrain (and its two ends) cut it into stretches; a
    stretch whose midpoint is under the terrain is inside the ground. If both its ends are on
    the terrain, on segments ja < jb, the terrain between them (vertices ja + 1 .. jb) pokes
    through the leg by the largest distance of those vertices from the leg's line; a stretch
    that ends at a base or a pad under the terrain counts that end's depth (no vertex).
    """
    count = g.count
    contacts = _leg_contacts(g, base, pad)
    hits = _leg_hits(g, base, pad, tol, contacts)
    _, lam, lam_lo, lam_hi, length = contacts
    rows = len(base)
    pad_distances = _segment_distances(g, pad)
    pad_segment = np.where(pad_distances.min(axis=1) <= max(tol, TOUCH), pad_distances.argmin(axis=1), -1)
    marks = np.hstack([np.zeros((rows, 1)), lam, lam_lo, lam_hi, np.ones((rows, 1))])
    segments = np.hstack([np.full((rows, 1), -1), np.tile(np.arange(count), (1, 3)).repeat(rows, axis=0),
                          pad_segment[:, None]])
    with np.errstate(invalid="ignore"):
        near_pad = (segments[:, 1:-1] >= 0) & ((1.0 - marks[:, 1:-1]) * length <= tol)
    marks[:, 1:-1][near_pad] = np.nan
    order = np.argsort(np.where(np.isfinite(marks), marks, np.inf), axis=1, kind="stable")
    marks = np.take_along_axis(marks, order, axis=1)
    segments = np.take_along_axis(segments, order, axis=1)
    a, b = marks[:, :-1], marks[:, 1:]
    with np.errstate(invalid="ignore"):
        valid = np.isfinite(a) & np.isfinite(b) & ((b - a) * length > TOUCH)
    row, column = np.nonzero(valid)
    e = pad - base
    mids = base[row] + (0.5 * (a[row, column] + b[row, column]))[:, None] * e[row]
    sides = np.atleast_1d(terrain.signed_distance(np.vstack([mids, base, pad])))
    sides, base_side, pad_side = sides[:len(row)], sides[len(row):len(row) + rows], sides[len(row) + rows:]
    ground = sides < 0.0
    row, column = row[ground], column[ground]
    ja, jb = segments[row, column], segments[row, column + 1]
    # stretches between two terrain contacts: the vertices between them
    both = (ja >= 0) & (jb >= 0)
    r, lo, hi = row[both], np.minimum(ja[both], jb[both]), np.maximum(ja[both], jb[both])
    with np.errstate(divide="ignore", invalid="ignore"):
        direction = e / length
    rel = g.vertices[None] - base[r][:, None]                                # (N, K + 1, 2)
    away = np.abs(rel[..., 0] * direction[r, 1, None] - rel[..., 1] * direction[r, 0, None])
    index = np.arange(count + 1)
    poke = np.where((index > lo[:, None]) & (index <= hi[:, None]), away, -1.0)
    best = poke.argmax(axis=1) if len(r) else np.zeros(0, dtype=int)
    value = poke[np.arange(len(r)), best]
    # stretches ending at the base or at a pad off the terrain: that end's depth
    ends = ~both
    s = row[ends]
    at_base = (column[ends] == 0) & (ja[ends] < 0)
    at_pad = (jb[ends] < 0) & (b[s, column[ends]] == 1.0)
    under = np.maximum(np.where(at_base, -base_side[s], 0.0), np.where(at_pad, -pad_side[s], 0.0))
    # the deepest stretch of every instant
    which = np.concatenate([r, s])
    amount = np.concatenate([value, under])
    vertices = np.concatenate([best, np.full(len(s), -1)])
    depth = np.zeros(rows)
    vertex = np.full(rows, -1)
    order = np.lexsort((amount, which))
    last = order[np.r_[which[order][1:] != which[order][:-1], True]] if len(order) else order
    deeper = amount[last] > 0.0
    depth[which[last][deeper]] = amount[last][deeper]
    vertex[which[last][deeper]] = vertices[last][deeper]
    return depth, vertex, hits


def _touching_vertex(g, base, pad, tol):
    """A terrain vertex on the leg (within 10 TOUCH), away from the pad end, or None."""
    e = pad - base
    length2 = float(e @ e)
    rel = g.vertices - base
    lam = np.clip(rel @ e / length2, 0.0, 1.0) if length2 > 0.0 else np.zeros(len(rel))
    gap = np.hypot(*(rel - lam[:, None] * e).T)
    away = (1.0 - lam) * math.sqrt(length2) > tol
    close = np.flatnonzero((gap <= 10.0 * TOUCH) & away)
    return int(close[np.argmin(gap[close])]) if len(close) else None


def _worst_crossing(g, terrain, b0, db, q0, dq, tol):
    """The LegSweep of a crossing motion: the deepest poke over its crossing instants.

    The depth is evaluated at every crossing instant (the events of the whole terrain and
    between them) and on a grid, then the best bracket is zoomed into five times (33 instants
    each); only crossing instants count.
    """
    ts = np.unique(np.concatenate([[0.0, 1.0], _unit_interval(_leg_events(g, b0, db, q0, dq))]))
    instants = np.sort(np.concatenate([ts, 0.5 * (ts[:-1] + ts[1:])]))
    hits = _leg_hits(g, b0 + instants[:, None] * db, q0 + instants[:, None] * dq, tol)
    if not hits.any():      # the near segments met the leg only within rounding of a touch: none here
        return LegSweep(crosses=False, t=None, depth=0.0, vertex=None)
    def depths(times):
        base, pad = b0 + times[:, None] * db, q0 + times[:, None] * dq
        depth, vertex, crosses = _pokes(g, terrain, base, pad, tol)
        return np.where(crosses, depth, -1.0), vertex

    grid = np.linspace(0.0, 1.0, 33)
    everything = np.unique(np.concatenate([instants, grid]))
    depth, vertex = depths(everything)
    best = int(np.argmax(depth))
    t_best, d_best, v_best = float(everything[best]), float(depth[best]), int(vertex[best])
    if d_best > 0.0:
        lo, hi = everything[max(best - 1, 0)], everything[min(best + 1, len(everything) - 1)]
        for _ in range(5):
            times = np.linspace(lo, hi, 33)
            depth, vertex = depths(times)
            i = int(np.argmax(depth))
            if depth[i] > d_best:
                t_best, d_best, v_best = float(times[i]), float(depth[i]), int(vertex[i])
            i = int(np.searchsorted(times, t_best))
            lo, hi = times[max(i - 1, 0)], times[min(i + 1, len(times) - 1)]
    else:
        t_best = float(instants[hits][0])      # a touch only: the first instant of contact
        d_best = 0.0
        v_best = -1
    if v_best < 0 and d_best == 0.0:
        found = _touching_vertex(g, b0 + t_best * db, q0 + t_best * dq, tol)
        v_best = -1 if found is None else found
    return LegSweep(crosses=True, t=t_best, depth=d_best, vertex=None if v_best < 0 else v_best)

# ---------------------------------------------------------------------------------------------
# min_distance_along

def min_distance_along(a0, a1, b0, b1):
    """Closest approach of two points moving linearly at one parameter t in [0, 1].

    ``A(t) = (1 - t) a0 + t a1``, ``B(t) = (1 - t) b0 + t b1``. With ``D(t) = A(t) - B(t) =
    D0 + t (D1 - D0)``, ``|D(t)|^2`` is a convex quadratic in t, minimised at
    ``t* = -D0 . (D1 - D0) / |D1 - D0|^2`` clipped to [0, 1] (any t when D1 = D0; 0 is
    returned). The maximum of the convex ``|D(t)|`` over [0, 1] is at t = 0 or t = 1, so the
    outer bound of a reach annulus holds between knots when it holds at the knots; the inner
    bound needs this minimum.

    Parameters
    ----------
    a0, a1 : (x, y)     # [m] first point at t = 0 and t = 1
    b0, b1 : (x, y)     # [m] second point at t = 0 and t = 1

    Returns
    -------
    (distance [m], t)
    """
    d0 = _point(a0, "a0") - _point(b0, "b0")
    d1 = _point(a1, "a1") - _point(b1, "b1")
    dd = d1 - d0
    rate = float(dd @ dd)
    t = 0.0 if rate == 0.0 else min(max(-float(d0 @ dd) / rate, 0.0), 1.0)
    gap = d0 + t * dd
    return math.hypot(gap[0], gap[1]), t
