"""Necessary conditions on terrain segments, before any foothold on them is chosen (issue 15's search).

A contact-sequence search asks, for a stance on given segments, whether some footholds on them could
possibly satisfy the conditions every plan must meet. These functions answer from the segments' slopes,
friction and geometry alone; ``False`` proves that no footholds on those segments can work, ``True``
proves nothing. Conventions of `models.contact`: weight-relative wrenches (M g = 1), slopes in radians,
the body on the left of the walk, so a face of slope ``beta`` has the normal ``(-sin beta, cos beta)`` at
the angle ``pi/2 + beta``, and its friction cone (``phi = atan mu``) the directions
``[pi/2 + beta - phi, pi/2 + beta + phi]``.

- `pair_spans_vertical`: two frictionless contacts can hold the weight (Rimon et al. Prop. 5.1): the
  vertical lies in the cone of the two normals. The planner puts the COM on the two-leg equilibrium line
  at every liftoff (eq. 20), which needs exactly this.
- `pair_force_closure`: two frictional contacts can cancel the force part ``(-p, 1)`` of every wrench of
  the box, the necessary part of Or & Rimon Thm. 1 (the region R(w) is a non-empty strip only then).
- `force_margin_bound`: an upper bound of the force margin sigma of a knot (the robustness cost term).
- `segment_distance`: the least distance between two segments (reach: a base within ``reach[1]`` of two
  pads puts them at most ``2 reach[1]`` apart).

This module never imports ``planner`` or ``viz``.
"""

import math

from .contact import WrenchBox
from .errors import ModelInputError
from .geometry import finite_scalar, finite_vector
from .stability import PARALLEL_TOL

__all__ = ["force_margin_bound", "pair_force_closure", "pair_spans_vertical", "segment_distance"]

_ANGLE_TOL = 1e-12   # [rad] a direction on a cone's boundary is in the cone


def _slope(value, name):
    slope = finite_scalar(value, name)
    if not -math.pi / 2 < slope < math.pi / 2:
        raise ModelInputError(f"{name} must be a slope in (-pi/2, pi/2) rad (terrain walked left to right), "
                              f"got {slope!r}")
    return slope


def pair_spans_vertical(slope_a, slope_b):
    """Whether two frictionless contacts on faces of slopes ``slope_a``, ``slope_b`` [rad] hold the weight with
    an equilibrium line: the upward vertical ``(0, 1)`` lies in the cone of their normals (Rimon et al.
    Prop. 5.1 for two contacts) and the normal lines meet (eq. 20 puts the COM above their intersection).
    The normals are at ``pi/2 + beta``, so this holds iff one slope is <= 0 and the other >= 0 and the two
    differ (parallel normals, e.g. two level faces, have no intersection; `PARALLEL_TOL`)."""
    low, high = sorted((_slope(slope_a, "slope_a"), _slope(slope_b, "slope_b")))
    return low <= 0.0 <= high and abs(math.sin(high - low)) > PARALLEL_TOL


def pair_force_closure(slope_a, mu_a, slope_b, mu_b, box):
    """Whether two contacts (faces of slopes [rad], friction ``mu_a``, ``mu_b``) can cancel the force
    ``(-p, 1)`` of every wrench of the `WrenchBox` ``box``: ``(-p, 1)`` in ``C_a + C_b`` (Or & Rimon Thm. 1).

    The sum of two planar cones is the cone spanned by their extreme edges while its opening is below pi,
    and the whole plane beyond (`models.necessary`, item 1, with one friction per face). ``(-p, 1)`` is at
    the angle ``pi/2 + atan(p)``; the cone is convex, so the two ends of ``box.p`` decide.
    """
    if not isinstance(box, WrenchBox):
        raise ModelInputError(f"box must be a WrenchBox, got {type(box).__name__}: {box!r}")
    edges = []
    for slope, mu, name in ((slope_a, mu_a, "a"), (slope_b, mu_b, "b")):
        axis = math.pi / 2 + _slope(slope, f"slope_{name}")
        half = math.atan(finite_scalar(mu, f"mu_{name}", minimum=0.0))
        edges += [axis - half, axis + half]
    low, high = min(edges), max(edges)
    if high - low >= math.pi:
        return True
    return all(low - _ANGLE_TOL <= math.pi / 2 + math.atan(p) <= high + _ANGLE_TOL for p in box.p)


def force_margin_bound(slopes, mus):
    """An upper bound of a knot's force margin sigma [-] for contacts on faces of ``slopes`` [rad] with
    friction ``mus``: every cone-edge multiplier is >= sigma and the forces carry the weight, whose vertical
    component is 1 for every wrench of the box, so ``sigma * sum(e_y) <= 1`` over the unit edges ``e`` when
    none points down. A face contributes ``cos(beta + phi) + cos(beta - phi) = 2 cos(beta) cos(phi)``.
    math.inf when an edge points down (the pads could then squeeze without bound)."""
    total = 0.0
    for slope, mu in zip(slopes, mus, strict=True):
        beta, phi = abs(_slope(slope, "slope")), math.atan(finite_scalar(mu, "mu", minimum=0.0))
        if beta + phi > math.pi / 2:
            return math.inf
        total += 2.0 * math.cos(beta) * math.cos(phi)
    return math.inf if total <= 0.0 else 1.0 / total


def _point_segment_distance(p, a, b):
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0.0 else min(1.0, max(0.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / length2))
    return math.hypot(p[0] - ax - t * dx, p[1] - ay - t * dy)


def _properly_cross(a0, a1, b0, b1):
    def side(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    return side(a0, a1, b0) * side(a0, a1, b1) < 0 and side(b0, b1, a0) * side(b0, b1, a1) < 0


def segment_distance(a0, a1, b0, b1):
    """[m] the least distance between the segments ``a0 a1`` and ``b0 b1`` (points [m]; a segment may be a
    point): 0 when they cross, else the least of the four endpoint-to-segment distances."""
    a0, a1, b0, b1 = (finite_vector(p, name) for p, name in ((a0, "a0"), (a1, "a1"), (b0, "b0"), (b1, "b1")))
    if _properly_cross(a0, a1, b0, b1):
        return 0.0
    return min(_point_segment_distance(a0, b0, b1), _point_segment_distance(a1, b0, b1),
               _point_segment_distance(b0, a0, a1), _point_segment_distance(b1, a0, a1))
