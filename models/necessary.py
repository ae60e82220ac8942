"""Closed-form necessary conditions for a two-legged stance on a zigzag: what every plan needs.

While a leg swings, the robot stands on two pads, and the planner asks the COM to lie in the robust
region R(W) of those two contacts at every two-legged knot (Or & Rimon eq. 1 for every vertex of
the disturbance box, Theorem 2). Two consequences have closed forms in the friction coefficient
``mu`` and the zigzag angle ``alpha``; a scenario failing either has no plan. Units are those of
`models.contact`: weight-relative (M g = 1), so a box vertex is the wrench force ``(p, -1)`` and
torque ``q`` [m]; slopes and angles in radians; body on the left of the walk, so a face of slope
``beta`` has the normal ``(-sin beta, cos beta)``, at the angle ``pi/2 + beta``.

1. Force closure (`two_contact_force_closure_mu`; Or & Rimon Thm. 1 / eq. 1). The region R(w) of
   one wrench is non-empty iff the contact forces can cancel its force part:
   ``-f_ext = (-p, 1)`` must lie in ``C_a + C_b``, the sum of the friction cones (the torque
   equation then fixes ``cross(x, f_ext)``, a line of COMs, for every such split). With
   ``phi = atan(mu)``, the cone of a face of slope ``beta`` holds the directions
   ``[pi/2 + beta - phi, pi/2 + beta + phi]``; the sum of two planar cones is the cone spanned by
   their extreme edges while its opening ``beta_2 - beta_1 + 2 phi`` is below ``pi`` (slopes
   ``beta_1 <= beta_2``), and the whole plane beyond. ``(-p, 1)`` has the direction
   ``pi/2 + atan(p)``, and the cone is convex, so the two ends of ``[p_lo, p_hi]`` decide:
   ``phi >= max(0, beta_1 - atan(p_lo), atan(p_hi) - beta_2)``, or the opening exceeds ``pi``
   (``phi > (pi - (beta_2 - beta_1)) / 2``). On a zigzag, pads on opposite faces (slopes
   ``-alpha, +alpha``) need ``mu >= tan(atan(P) - alpha)`` with ``P = max(p_hi, -p_lo)``: nothing
   at all once ``alpha >= atan(P)``. Pads on one face need ``mu >= tan(alpha + atan(P))``.

   Which pair does the planner use? The 3-2-3 gait (planner.plan.schedule) keeps the three pads on
   three consecutive segments and swings the rear one onto the segment after the front one
   (gait.order = [0, 1, 2], no gait.targets, as in scenarios/zigzag_30.toml), so the two pads
   that stay are on consecutive segments: always opposite faces. The necessary condition for the
   planner's problem is therefore the opposite-face one, which the default box (P = 0.05,
   atan P = 2.9 deg) meets at every angle above 2.9 deg whatever mu, even mu = 0 (Rimon et al.
   Prop. 5.1: normals that positively span the vertical). The same-face bound is what a gait that
   left both pads on one face would need.

2. A robust region (`two_contact_robust_region_exists`; Or & Rimon Thm. 2). The strips of the
   vertices ``(p, q_lo)`` and ``(p, q_hi)`` are parallel: the same contact-torque interval
   ``[t_min(p), t_max(p)]`` shifted by q (see `models.equilibrium.robust_region`), so they meet
   iff ``t_max(p) - t_min(p) >= q_hi - q_lo``; strips of two different forces ``(p_lo, -1)``,
   ``(p_hi, -1)`` are not parallel and always meet. So R(W) is non-empty iff, at ``p_lo`` and at
   ``p_hi``, the force part is feasible and the contact torque can vary by ``q_hi - q_lo``. The
   contact torque of a split is ``cross(x_a, f_a) + cross(x_b, F - f_a) = cross(x_a - x_b, f_a) +
   cross(x_b, F)``, linear in ``f_a`` over the polygon ``C_a ∩ (F - C_b)`` of feasible forces of
   pad a; its range is found at the polygon's vertices, which are intersections of its boundary
   lines: the apex 0 (when F is in C_b), the apex F (when F is in C_a) and the crossings
   ``a e + b g = F`` (``a, b >= 0``) of an edge ``e`` of ``C_a`` with an edge ``g`` of ``C_b``
   (Cramer's rule). When ``C_a`` and ``-C_b`` share a direction the polygon is unbounded (the pads
   can squeeze) and so is the range. This depends on where the pads are; at the first liftoff
   they stand on the fixed start footholds, so the condition is exact there
   (`zigzag_first_liftoff_robust_mu`): the default scenario's first swing lifts the rear leg
   (segment 0) and leaves the pads on segments 1 (falling) and 2 (rising), 0.5 m from the valley
   vertex between them. The range grows with mu (the cones grow), so the least mu is a bisection
   of this closed form.

Both are necessary only: the planner also needs strong equilibrium (Pang & Trinkle), bounded
sliding, the three-leg multipliers, the liftoff curvature kappa_G, reach and clearances, with the
COM on the two-leg equilibrium line at liftoff (planner.nlp.certificates checks that line).
This module never imports ``planner`` or ``viz``.
"""

import math

from .contact import WrenchBox
from .errors import ModelInputError
from .geometry import finite_scalar

__all__ = ["necessary_condition_holds", "two_contact_force_closure_mu", "two_contact_robust_region_exists",
           "two_contact_torque_width", "zigzag_first_liftoff_robust_mu", "zigzag_same_face_force_closure_mu",
           "zigzag_two_contact_force_closure_mu", "zigzag_valley_pads"]

_EPS = 1e-12          # relative tolerance of the cone-membership and crossing sign tests
MU_SEARCH_MAX = 1e3   # [-] `zigzag_first_liftoff_robust_mu` returns inf when even this friction is not enough
MU_SEARCH_TOL = 1e-9  # [-] its bisection stops at this width


def _check_slope(slope, name):
    value = finite_scalar(slope, name)
    if not -math.pi / 2 < value < math.pi / 2:
        raise ModelInputError(f"{name} must be a slope in (-pi/2, pi/2) rad, got {value!r}")
    return value


def _p_interval(p_box):
    """``(p_lo, p_hi)`` of a `WrenchBox` or a ``(lo, hi)`` pair."""
    return WrenchBox(p=p_box.p if isinstance(p_box, WrenchBox) else p_box).p


def two_contact_force_closure_mu(slope_a, slope_b, p_box):
    """The least mu at which two contacts on faces of slopes ``slope_a``, ``slope_b`` [rad] can cancel the
    force ``(-p, 1)`` for every p of ``p_box`` (a `WrenchBox` or ``(p_lo, p_hi)``): Or & Rimon Thm. 1, the
    region R(w) is non-empty (module docstring, item 1). math.inf when no friction suffices."""
    low, high = sorted((_check_slope(slope_a, "slope_a"), _check_slope(slope_b, "slope_b")))
    p_lo, p_hi = _p_interval(p_box)
    cone_sum = max(0.0, low - math.atan(p_lo), math.atan(p_hi) - high)
    whole_plane = (math.pi - (high - low)) / 2      # beyond this half-angle the cone sum is the whole plane
    half_angle = min(cone_sum, whole_plane)
    return math.inf if half_angle >= math.pi / 2 else math.tan(half_angle)


def zigzag_two_contact_force_closure_mu(alpha, p_box):
    """The least mu for two pads on opposite faces of a zigzag of angle ``alpha`` [rad] (slopes -alpha,
    +alpha): the pair the 3-2-3 gait stands on while a leg swings (module docstring)."""
    alpha = _check_slope(alpha, "alpha")
    return two_contact_force_closure_mu(-alpha, alpha, p_box)


def zigzag_same_face_force_closure_mu(alpha, p_box):
    """The least mu for two pads on one face of a zigzag of angle ``alpha`` [rad], the harder face of the
    two (a gait the planner does not use; for comparison)."""
    alpha = _check_slope(alpha, "alpha")
    return max(two_contact_force_closure_mu(alpha, alpha, p_box), two_contact_force_closure_mu(-alpha, -alpha, p_box))


def _direction(angle):
    return math.cos(angle), math.sin(angle)


def _cross(u, v):
    return u[0] * v[1] - u[1] * v[0]


def _in_cone(force, axis, half_angle):
    """Whether ``force`` lies in the cone of directions within ``half_angle`` of ``axis`` (0 counts)."""
    norm = math.hypot(*force)
    if norm == 0.0:
        return True
    a = _direction(axis)
    along, across = a[0] * force[0] + a[1] * force[1], abs(_cross(a, force))
    return along >= 0.0 and across <= math.tan(half_angle) * along + _EPS * norm


def _angle_gap(a, b):
    """The angle between directions ``a`` and ``b`` [rad], in [0, pi]."""
    return abs(math.remainder(a - b, 2 * math.pi))


def two_contact_torque_width(point_a, slope_a, point_b, slope_b, mu, p):
    """[m] how far the contact torque can vary while two contacts cancel the force ``(-p, 1)``: the width
    ``t_max - t_min`` of the strip R(w) of Or & Rimon Thm. 1 in torque, in closed form (module docstring,
    item 2). None when the force part is infeasible (the strip is empty), math.inf when it is unbounded.

    ``point_a``, ``point_b`` [m] are the contact points, on faces of slopes ``slope_a``, ``slope_b`` [rad]
    with friction ``mu`` (both).
    """
    slopes = (_check_slope(slope_a, "slope_a"), _check_slope(slope_b, "slope_b"))
    mu, p = finite_scalar(mu, "mu", minimum=0.0), finite_scalar(p, "p")
    half = math.atan(mu)
    axis_a, axis_b = (math.pi / 2 + s for s in slopes)
    total = (-p, 1.0)
    if _angle_gap(axis_a, axis_b + math.pi) <= 2 * half:       # C_a and -C_b share a direction: unbounded
        return math.inf if _force_feasible(axis_a, axis_b, half, total) else None
    forces_a = [f for f, ok in (((0.0, 0.0), _in_cone(total, axis_b, half)), (total, _in_cone(total, axis_a, half)))
                if ok]
    for edge_a in (_direction(axis_a - half), _direction(axis_a + half)):
        for edge_b in (_direction(axis_b - half), _direction(axis_b + half)):
            det = _cross(edge_a, edge_b)
            if abs(det) <= _EPS:
                continue                                       # parallel edges: their lines meet at no vertex
            a, b = _cross(total, edge_b) / det, _cross(edge_a, total) / det
            if a >= -_EPS and b >= -_EPS:
                forces_a.append((a * edge_a[0], a * edge_a[1]))
    if not forces_a:
        return None
    arm = (point_a[0] - point_b[0], point_a[1] - point_b[1])
    torques = [_cross(arm, force) for force in forces_a]
    return max(torques) - min(torques)


def _force_feasible(axis_a, axis_b, half, total):
    """Whether ``total`` is in ``C_a + C_b`` (cones of half-angle ``half`` about the two axes)."""
    slopes = (axis_a - math.pi / 2, axis_b - math.pi / 2)
    p = -total[0] / total[1]
    return math.tan(half) >= two_contact_force_closure_mu(*slopes, (p, p)) - _EPS


def two_contact_robust_region_exists(point_a, slope_a, point_b, slope_b, mu, box):
    """Whether two contacts (points [m] on faces of slopes [rad], friction ``mu``) have a non-empty robust
    region R(W) for the `WrenchBox` ``box``: Or & Rimon Thm. 2 in closed form (module docstring, item 2)."""
    if not isinstance(box, WrenchBox):
        raise ModelInputError(f"box must be a WrenchBox, got {type(box).__name__}: {box!r}")
    need = box.q[1] - box.q[0]
    for p in sorted(set(box.p)):
        width = two_contact_torque_width(point_a, slope_a, point_b, slope_b, mu, p)
        if width is None or width < need:
            return False
    return True


def zigzag_valley_pads(alpha, distances):
    """The two pads around a valley of a zigzag of angle ``alpha`` [rad], as ``(point, slope)`` pairs: the
    left one on the falling face (slope -alpha), the right one on the rising face, ``distances`` [m] along
    their faces from the valley vertex, which is the origin."""
    alpha = _check_slope(alpha, "alpha")
    left, right = (finite_scalar(d, "distances", minimum=0.0) for d in distances)
    c, s = math.cos(alpha), math.sin(alpha)
    return ((-left * c, left * s), -alpha), ((right * c, right * s), alpha)


def zigzag_first_liftoff_robust_mu(alpha, box, distances=(0.5, 0.5)):
    """The least mu at which the two pads that stay at the first liftoff of a zigzag scenario have a robust
    region R(W) (Or & Rimon Thm. 2): the pads around a valley, ``distances`` [m] from its vertex along their
    faces (the default scenario: segments 1 and 2, feet at s = 0.5 of 1 m). math.inf beyond
    `MU_SEARCH_MAX`. Bisection on the closed form, which only grows with mu."""
    (a, slope_a), (b, slope_b) = zigzag_valley_pads(alpha, distances)

    def holds(mu):
        return two_contact_robust_region_exists(a, slope_a, b, slope_b, mu, box)

    if holds(0.0):
        return 0.0
    if not holds(MU_SEARCH_MAX):
        return math.inf
    lo, hi = 0.0, MU_SEARCH_MAX
    while hi - lo > MU_SEARCH_TOL * max(1.0, hi):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if holds(mid) else (mid, hi)
    return hi


def necessary_condition_holds(mu, alpha, box, distances=(0.5, 0.5)):
    """Whether a zigzag scenario of friction ``mu`` and angle ``alpha`` [rad] with the disturbance `WrenchBox`
    ``box`` passes both closed-form conditions every plan needs: force closure of the opposite-face pad
    pair of every swing (Or & Rimon Thm. 1) and a robust region of the first liftoff's pads, ``distances``
    [m] from their valley vertex (Thm. 2). False proves that no plan exists; True proves nothing."""
    mu = finite_scalar(mu, "mu", minimum=0.0)
    if not isinstance(box, WrenchBox):
        raise ModelInputError(f"box must be a WrenchBox, got {type(box).__name__}: {box!r}")
    if mu < zigzag_two_contact_force_closure_mu(alpha, box):
        return False
    (a, slope_a), (b, slope_b) = zigzag_valley_pads(alpha, distances)
    return two_contact_robust_region_exists(a, slope_a, b, slope_b, mu, box)
