"""Bounded sliding of a frictionless two-contact stance (Rimon et al. Sec. VI-A, Lemmas 6.1-6.2, App. II).

A body on two contacts with non-parallel normals, in stable equilibrium with its COM at
``com0`` on the vertical through ``p`` (the intersection of the normal lines), has its
COM shifted by ``shift`` (world axes = body axes at the nominal stance). Body frame:
origin at ``p``, axes aligned with the world at the nominal stance (Appendix II).

Derivation (checked against exact rolling geometry in tests/models/test_sliding.py). On the
double-contact stratum the body turns about ``p`` to first order, so the origin moves
only to second order: ``n_i . d + kappa_i theta^2 / 2 = 0`` with ``kappa_i`` of eq. (14) at
``rho_i`` (``rho_i - rB_i`` on a straight segment). Then
``U(theta) = e . (R(theta) g + d(theta))`` with ``g = com0 - p + shift`` gives
``U'(theta) = dx - (y0 + dy + kappa) theta + O(theta^2)``, ``kappa = sum lambda_i kappa_i``,
``y0 = com0_y - p_y``. Its root is eq. (25),
``delta_theta = dx / (y0 + dy + kappa) = dx / (com_y - y_max)`` (no OCR slip: the sign makes
a stable stance turn so the COM goes back under ``p``), and
``delta_d = -1/2 [n_1 n_2]^-T (kappa_1, kappa_2) delta_theta^2`` (Lemma 6.1). The lemma is stated
for straight segments; the same first-order argument holds with eq. (14) for curved ones.

Lemma 6.2: released at rest at ``theta_0``, the body swings in ``[theta_0, theta_0 + 2 delta_theta]``,
so ``2 |delta_theta| <= theta_max`` gives the cone
``A = {|dx| <= theta_max / 2 (y_max - com_y)}`` with apex at the top of the stable half-line.
The paper writes ``|kappa + y0 + dy|``; its mirror image above the apex lies in the unstable
half-line, where the lemma does not apply, so A is the downward cone only.
"""

import functools
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .contact import check_contacts
from .errors import ModelInputError
from .geometry import finite_scalar, finite_vector
from . import stability as _st

COM_LINE_TOL = 1e-6   # [m] how far com0 may sit from the equilibrium line through p


@dataclass(frozen=True)
class SlidingCone:
    """The bounded-sliding cone A(theta_max) of Lemma 6.2, in COM-shift coordinates.

    Attributes
    ----------
    com0 : (float, float)   # [m] nominal COM, on the stable half-line
    apex : (float, float)   # [m] world point (p_x, y_max): top of the stable half-line
    theta_max : float       # [rad] allowed rotation excursion |theta - theta_0|
    """

    com0: tuple
    apex: tuple
    theta_max: float

    @property
    def apex_shift(self):
        """[m] the apex as a shift from ``com0``."""
        return (self.apex[0] - self.com0[0], self.apex[1] - self.com0[1])

    @property
    def slope(self):
        """[-] half-width of the cone per metre below the apex: ``theta_max / 2``."""
        return 0.5 * self.theta_max

    def margin(self, shift):
        """[m] signed horizontal slack ``theta_max / 2 (y_max - com_y) - |dx|``: >= 0 inside A."""
        dx, dy = finite_vector(shift, "shift")
        return self.slope * (self.apex[1] - (self.com0[1] + dy)) - abs(dx)

    def contains(self, shift):
        """True when the COM shift keeps the rotation excursion within ``theta_max`` (Lemma 6.2)."""
        return self.margin(shift) >= 0.0

    def delta_theta(self, shift):
        """[rad] the rotation of the new equilibrium, eq. (25)."""
        dx, dy = finite_vector(shift, "shift")
        den = self.com0[1] + dy - self.apex[1]
        if abs(den) <= 1e-12:
            raise ModelInputError(
                f"shift puts the COM at the apex height y = {self.apex[1]:.9g}: eq. 25 divides by kappa_G = 0")
        return dx / den


def _stance(contacts, com0, tol, stable=False):
    """(contacts, p, rho, lambda, kappa_i, y_max) of a two-contact stance with COM ``com0`` on its line.

    ``stable``: also require ``com0`` on the stable half-line ``y < y_max`` (Lemma 6.2).
    """
    contacts = check_contacts(contacts, count=2)
    x0, y0 = finite_vector(com0, "com0")
    p, rho, lam, kap, y_max = _st._two_contact_curvatures(contacts)
    if min(lam) <= _st.LAMBDA_TOL:
        raise ModelInputError(
            f"contacts: the normals must positively span the vertical strictly (lambda = {lam}); "
            f"bounded sliding needs two active contacts")
    if abs(x0 - p[0]) > tol:
        raise ModelInputError(
            f"com0 must lie on the equilibrium line x = {p[0]:.9g} (vertical through p), "
            f"got x = {x0:.9g}")
    if stable and not y0 < y_max:
        raise ModelInputError(
            f"com0 must be on the stable half-line y < {y_max:.9g} (Lemma 6.2), got y = {y0:.9g}")
    return contacts, p, rho, lam, kap, y_max


def equilibrium_shift(contacts, com0, shift, tol=COM_LINE_TOL):
    """Change of the two-contact equilibrium for a COM shift, Lemma 6.1 (eq. 25 and delta_d).

    Parameters
    ----------
    contacts : two Contact with non-parallel normals spanning e
    com0 : (x, y)   # [m] nominal COM, on the vertical through p (within ``tol``)
    shift : (dx, dy) # [m] COM shift in body axes (= world axes at the nominal stance)

    Returns
    -------
    (delta_theta, delta_d) : float [rad] (counter-clockwise), (float, float) [m], the second-order
    displacement of the body point that sits at ``p`` at the nominal stance.
    """
    contacts, p, _, _, kap, y_max = _stance(contacts, com0, tol)
    dx, dy = finite_vector(shift, "shift")
    den = com0[1] + dy - y_max
    if abs(den) <= 1e-12:
        raise ModelInputError(
            f"shift puts the COM at the top of the stable half-line (y = {y_max:.9g}): "
            f"the new equilibrium is degenerate (eq. 25 divides by kappa_G = 0)")
    dtheta = dx / den
    (n1x, n1y), (n2x, n2y) = contacts[0].normal, contacts[1].normal
    r1, r2 = -0.5 * kap[0] * dtheta ** 2, -0.5 * kap[1] * dtheta ** 2
    det = n1x * n2y - n1y * n2x
    return dtheta, ((r1 * n2y - n1y * r2) / det, (n1x * r2 - r1 * n2x) / det)


def sliding_cone(contacts, com0, theta_max, tol=COM_LINE_TOL):
    """The bounded-sliding cone A(theta_max) of Lemma 6.2 for a stable two-contact stance."""
    theta_max = finite_scalar(theta_max, "theta_max")
    if theta_max <= 0.0:
        raise ModelInputError(f"theta_max must be > 0 [rad], got {theta_max}")
    _, p, _, _, _, y_max = _stance(contacts, com0, tol, stable=True)
    return SlidingCone(com0=finite_vector(com0, "com0"), apex=(p[0], y_max), theta_max=theta_max)


def sliding_lever_arms(contacts):
    """[m / rad] footprint displacement of each contact per radian of rotation about p.

    Under a rotation ``omega`` about ``p`` the pad's centre of curvature ``x_i + rB_i n_i`` (at
    distance ``rho_i - rB_i`` from p) moves by ``(rho_i - rB_i) omega`` along the tangent; the
    contact point follows on the terrain at the ratio ``rA / (rA + rB) = kB / (kA + kB)``:
    ``|rho_i kB_i - 1| / (kA_i + kB_i)``, i.e. ``|rho_i - rB_i|`` on a straight segment (the pad
    centre and the contact point move together) and ``|rho_i|`` for a point pad.
    """
    contacts = check_contacts(contacts, count=2)
    _, rho = _st.normal_intersection(contacts)
    arms = []
    for r, c in zip(rho, contacts):
        kb, ka = c.pad_curvature, c.terrain_curvature
        arms.append(abs(r) if math.isinf(kb) else abs(r * kb - 1.0) / (ka + kb))
    return tuple(arms)


def theta_max_from_tolerance(contacts, com0, tolerance_m, tol=COM_LINE_TOL):
    """[rad] the rotation bound of Lemma 6.2 that keeps every footprint within ``tolerance_m`` [m].

    First order: during the sliding event the body turns at most ``theta_max`` from ``theta_0``
    (Lemma 6.2), which moves contact i by ``arm_i * |theta - theta_0|`` along its support
    (`sliding_lever_arms`); the worst contact sets ``theta_max = tolerance_m / max_i arm_i``
    (``inf`` when both arms vanish). ``com0`` is checked to be a stable two-contact COM; the
    conversion itself does not depend on it to first order.
    """
    tolerance_m = finite_scalar(tolerance_m, "tolerance_m")
    if tolerance_m <= 0.0:
        raise ModelInputError(f"tolerance_m must be > 0 [m], got {tolerance_m}")
    contacts = check_contacts(contacts, count=2)
    _stance(contacts, com0, tol, stable=True)
    worst = max(sliding_lever_arms(contacts))
    return math.inf if worst <= 1e-15 else tolerance_m / worst


@dataclass(frozen=True)
class Excursion:
    """The exact bounded-sliding excursion of a two-pad stance (round pads on straight segments).

    Attributes
    ----------
    theta_eq : float     # [rad] rotation of the new equilibrium: tan(theta_eq) = eq. (25)'s delta_theta
    theta_far : float    # [rad] far end of the swing released at rest at theta = 0: 2 theta_eq
    travel : tuple       # [m] each footprint's travel along its segment direction at theta_far
    extent : tuple       # [m] per contact (lo, hi): the extreme travel over theta between 0 and theta_far
    """

    theta_eq: float
    theta_far: float
    travel: tuple
    extent: tuple


def _rolling_geometry(contacts):
    """(p, q, rho_i - rB_i, l_i, d_i) of the exact rolling motion of two round pads on straight segments.

    Each pad centre ``c_i = x_i + rB n_i`` stays on the line parallel to segment i at distance rB.
    Rotating the body by theta and keeping both centres on their lines moves body point b by
    ``(cos theta - 1)(b - q) + sin theta J (b - p)``, with p the intersection of the normal lines and
    q the intersection of the two centre lines (J the rotation by +90 deg). So the footprint of
    contact i travels along its segment direction ``d_i = (n_y, -n_x)`` by exactly
    ``(rho_i - rB) sin theta - l_i (1 - cos theta)``, ``l_i = d_i . (c_i - q)``; and the COM height
    is ``U(theta) = U(0) + (c_x - p_x) sin theta - (c_y - q_y)(1 - cos theta)``, so q_y is y_max of eq. (20).
    """
    contacts = check_contacts(contacts, count=2)
    for i, c in enumerate(contacts):
        if c.terrain_curvature != 0.0:
            raise ModelInputError(f"contacts[{i}].terrain_curvature must be 0: the exact excursion is for "
                                  f"straight segments, got {c.terrain_curvature}")
        if c.pad_curvature == 0.0:
            raise ModelInputError(f"contacts[{i}] is a flat pad (curvature 0): the exact excursion needs a "
                                  f"round or point pad")
    p, rho = _st.normal_intersection(contacts)
    radii = [0.0 if math.isinf(c.pad_curvature) else 1.0 / c.pad_curvature for c in contacts]
    normals = [c.normal for c in contacts]
    centres = [(c.point[0] + r * n[0], c.point[1] + r * n[1]) for c, r, n in zip(contacts, radii, normals)]
    (a1, b1), (a2, b2) = normals
    h1 = a1 * centres[0][0] + b1 * centres[0][1]
    h2 = a2 * centres[1][0] + b2 * centres[1][1]
    det = a1 * b2 - a2 * b1
    q = ((h1 * b2 - h2 * b1) / det, (a1 * h2 - a2 * h1) / det)
    directions = [(n[1], -n[0]) for n in normals]
    arms = tuple(r - rb for r, rb in zip(rho, radii))
    lengths = tuple(d[0] * (c[0] - q[0]) + d[1] * (c[1] - q[1]) for d, c in zip(directions, centres))
    return p, q, arms, lengths, directions


def footprint_travel(contacts, theta):
    """[m] exact travel of each footprint along its segment when the stance rolls by ``theta`` [rad].

    ``(rho_i - rB) sin theta - l_i (1 - cos theta)`` (`_rolling_geometry`); to first order the
    lever arm of `sliding_lever_arms` times theta, as Lemma 6.1 assumes.
    """
    theta = finite_scalar(theta, "theta")
    _, _, arms, lengths, _ = _rolling_geometry(contacts)
    return tuple(a * math.sin(theta) - l * (1.0 - math.cos(theta)) for a, l in zip(arms, lengths))


def _sinusoid_extent(arm, length, lo, hi):
    """(min, max) of ``arm sin t - length (1 - cos t)`` over t in [lo, hi] (|hi - lo| < pi): ends and stationary points."""
    values = [arm * math.sin(t) - length * (1.0 - math.cos(t)) for t in (lo, hi)]
    stationary = math.atan2(arm, length)             # derivative arm cos t - length sin t vanishes
    for t in (stationary - 2 * math.pi, stationary - math.pi, stationary, stationary + math.pi):
        if lo < t < hi:
            values.append(arm * math.sin(t) - length * (1.0 - math.cos(t)))
    return min(values), max(values)


def travel_extent(contacts, theta_lo, theta_hi):
    """[m] per contact (lo, hi): the exact extreme footprint travel while the stance rolls over [theta_lo, theta_hi]."""
    lo, hi = sorted((finite_scalar(theta_lo, "theta_lo"), finite_scalar(theta_hi, "theta_hi")))
    if hi - lo >= math.pi:
        raise ModelInputError(f"the rotation range [{lo:.6g}, {hi:.6g}] rad must be narrower than pi")
    _, _, arms, lengths, _ = _rolling_geometry(contacts)
    return tuple(_sinusoid_extent(a, l, lo, hi) for a, l in zip(arms, lengths))


def exact_excursion(contacts, com):
    """The exact excursion of Lemmas 6.1-6.2 for round pads on straight segments (`Excursion`).

    With the COM at ``com`` (shifted from the two-leg equilibrium line by ``dx = com_x - p_x``),
    ``U'(theta) = dx cos theta - (com_y - y_max) sin theta`` exactly (`_rolling_geometry`), so the new
    equilibrium is ``theta_eq = atan(dx / (com_y - y_max))`` (eq. 25 is its tangent) and, released at rest
    at theta = 0, the frictionless stance swings to ``U(theta) = U(0)``: exactly ``2 theta_eq``. Needs the
    COM below the top of the stable half-line (``com_y < y_max``).
    """
    cx, cy = finite_vector(com, "com")
    p, q, arms, lengths, _ = _rolling_geometry(contacts)
    if not cy < q[1]:
        raise ModelInputError(f"com y = {cy:.9g} must be below the top of the stable half-line y_max = {q[1]:.9g}: "
                              f"above it the two-leg stance is unstable and does not oscillate (Lemma 6.2)")
    theta_eq = math.atan((cx - p[0]) / (cy - q[1]))
    far = 2.0 * theta_eq
    travel = tuple(a * math.sin(far) - l * (1.0 - math.cos(far)) for a, l in zip(arms, lengths))
    extent = tuple(_sinusoid_extent(a, l, min(0.0, far), max(0.0, far)) for a, l in zip(arms, lengths))
    return Excursion(theta_eq=theta_eq, theta_far=far, travel=travel, extent=extent)


# ----------------------------------------------------------------------------- symbolic twins

def _sx_inputs():
    return (ca.SX.sym("points", 2, 2), ca.SX.sym("normals", 2, 2), ca.SX.sym("pad_curvature", 1, 2),
            ca.SX.sym("terrain_curvature", 1, 2), ca.SX.sym("com0", 2), ca.SX.sym("com", 2))


def _sx_y_max(points, normals, kb, ka):
    p, _, curv = _st._sx_two_contact(points, normals, kb, ka)
    return p[1] - curv


@functools.lru_cache(maxsize=None)
def sliding_margin_function():
    """CasADi twin of `SlidingCone.margin` (Lemma 6.2) and of eq. (25).

    Inputs ``points`` (2 x 2), ``normals`` (2 x 2), ``pad_curvature`` (1 x 2, inf for a point
    pad, not 0), ``terrain_curvature`` (1 x 2), ``com0`` (2 x 1), ``com`` (2 x 1, = com0 + shift),
    ``theta_max`` (1 x 1). Outputs ``margin`` (>= 0 inside A, non-smooth at dx = 0),
    ``delta_theta``, ``margin_sides`` (2 x 1, ``theta_max/2 (y_max - com_y) -+ dx``: both >= 0 iff
    inside, smooth, for NLP constraints) and ``y_max``.
    """
    points, normals, kb, ka, com0, com = _sx_inputs()
    theta_max = ca.SX.sym("theta_max")
    y_max = _sx_y_max(points, normals, kb, ka)
    dx = com[0] - com0[0]
    depth = 0.5 * theta_max * (y_max - com[1])
    margin = depth - ca.fabs(dx)
    sides = ca.vertcat(depth - dx, depth + dx)
    return ca.Function("sliding_margin", [points, normals, kb, ka, com0, com, theta_max],
                       [margin, dx / (com[1] - y_max), sides, y_max],
                       ["points", "normals", "pad_curvature", "terrain_curvature", "com0", "com", "theta_max"],
                       ["margin", "delta_theta", "margin_sides", "y_max"])


@functools.lru_cache(maxsize=None)
def delta_theta_function():
    """CasADi twin of eq. (25): inputs as `sliding_margin_function` without ``theta_max``; output ``delta_theta``."""
    points, normals, kb, ka, com0, com = _sx_inputs()
    y_max = _sx_y_max(points, normals, kb, ka)
    return ca.Function("delta_theta", [points, normals, kb, ka, com0, com],
                       [(com[0] - com0[0]) / (com[1] - y_max)],
                       ["points", "normals", "pad_curvature", "terrain_curvature", "com0", "com"],
                       ["delta_theta"])


@functools.lru_cache(maxsize=None)
def footprint_excursion_function():
    """CasADi twin of `exact_excursion`'s ``travel`` (round or point pads on straight segments).

    Inputs ``points`` (2 x 2), ``normals`` (2 x 2, unit), ``pad_curvature`` (1 x 2, inf for a point
    pad, not 0), ``com`` (2 x 1). Outputs ``travel`` (2 x 1) [m], each footprint's travel along its
    segment direction ``(n_y, -n_x)`` at the far end ``2 theta_eq`` of the excursion, written with
    ``u = tan theta_eq = dx / (com_y - y_max)``: ``sin 2theta = 2u / (1 + u^2)``,
    ``1 - cos 2theta = 2u^2 / (1 + u^2)`` (smooth, no trigonometry); and ``u``.
    """
    points, normals, kb = ca.SX.sym("points", 2, 2), ca.SX.sym("normals", 2, 2), ca.SX.sym("pad_curvature", 1, 2)
    com = ca.SX.sym("com", 2)
    p, rho, _ = _st._sx_pair(points, normals)
    radii = 1.0 / kb
    centres = points + ca.repmat(radii, 2, 1) * normals
    n1, n2 = normals[:, 0], normals[:, 1]
    h1, h2 = ca.dot(n1, centres[:, 0]), ca.dot(n2, centres[:, 1])
    det = n1[0] * n2[1] - n2[0] * n1[1]
    q = ca.vertcat(h1 * n2[1] - h2 * n1[1], n1[0] * h2 - n2[0] * h1) / det
    u = (com[0] - p[0]) / (com[1] - q[1])
    travel = []
    for i, (normal, r) in enumerate(((n1, rho[0]), (n2, rho[1]))):
        direction = ca.vertcat(normal[1], -normal[0])
        length = ca.dot(direction, centres[:, i] - q)
        travel.append((2.0 * u * (r - radii[i]) - 2.0 * u ** 2 * length) / (1.0 + u ** 2))
    return ca.Function("footprint_excursion", [points, normals, kb, com], [ca.vertcat(*travel), u],
                       ["points", "normals", "pad_curvature", "com"], ["travel", "tan_theta_eq"])





# ----------------------------------------------------------------------------- under a tilted wrench

@dataclass(frozen=True)
class TiltedExcursion:
    """The rolling two-pad stance under a constant wrench (p, q) instead of gravity alone (`tilted_excursion`).

    Attributes
    ----------
    shift : float        # [m] the effective COM shift A - q = dx + p (c_y - P_y) - q (first order: U'(0) / W)
    stiffness : float    # [m] K = (y_max - c_y) + p (c_x - Q_x): U''(0) / W, > 0 for a stable stance
    theta_eq : float     # [rad] the exact rotation of the new equilibrium: A cos t + K sin t = q
    theta_far : float    # [rad] the far end of the swing released at rest at theta = 0 (inf: it tips over)
    """

    shift: float
    stiffness: float
    theta_eq: float
    theta_far: float

    def cone_margin(self, theta_max):
        """[m] first-order slack of Lemma 6.2's cone under the wrench: ``theta_max / 2 K - |A - q|`` (>= 0 keeps the
        first-order excursion 2 |A - q| / K within ``theta_max``)."""
        return 0.5 * theta_max * self.stiffness - abs(self.shift)


def tilted_excursion(contacts, com, p, q, line_x=None):
    """The exact excursion of two round pads rolling on straight segments under the wrench (p, q) (`TiltedExcursion`);
    ``line_x``: the abscissa the COM's shift ``dx`` is measured from, the equilibrium line P_x by default (a plan
    measures it from its liftoff COM, on that line to within its tolerance).

    The wrench is gravity plus whatever else acts at the COM (the inertial wrench of the moving masses, Or & Rimon
    Sec. III-A), in the box's weight-relative homogeneous units: force ``W (p, -1)``, torque ``W q`` (W > 0). With
    the exact rolling motion of `_rolling_geometry` (``c(t) = c + (cos t - 1)(c - Q) + sin t J (c - P)``) its
    potential is ``U(t) / W = c_y(t) - p c_x(t) - q t``, so

        U'(t) / W = A cos t + K sin t - q,      A = (c_x - P_x) + p (c_y - P_y),  K = (Q_y - c_y) + p (c_x - Q_x)
        (U(t) - U(0)) / W = A sin t + K (1 - cos t) - q t

    (with p = q = 0: eq. 25 and Lemma 6.2's exact form, `exact_excursion`). To first order the COM is shifted by
    ``A - q = dx + p (c_y - P_y) - q`` against the stiffness K: the inertial wrench tilts gravity and adds a moment.
    The new equilibrium is the root of U' nearest 0; released at rest, the frictionless stance swings to the
    other root of U(t) = U(0), found by bracketing (inf when U keeps falling for half a turn: it tips over).
    """
    cx, cy = finite_vector(com, "com")
    p, q = finite_scalar(p, "p"), finite_scalar(q, "q")
    centre, apex, _, _, _ = _rolling_geometry(contacts)
    a, k = _tilted_first_order(centre, apex, cx, cy, p, centre[0] if line_x is None else finite_scalar(line_x, "line_x"))
    if not k > 0.0:
        raise ModelInputError(f"the stance is not stable under the wrench (p, q) = ({p:.4g}, {q:.4g} m): its stiffness "
                              f"K = (y_max - c_y) + p (c_x - Q_x) = {k:.4g} m must be > 0 (Lemma 6.2)")
    rise = math.hypot(a, k)
    if abs(q) >= rise:
        raise ModelInputError(f"no equilibrium near the stance under (p, q) = ({p:.4g}, {q:.4g} m): |q| >= "
                              f"sqrt(A^2 + K^2) = {rise:.4g} m")
    phase = math.atan2(a, k)                    # A cos t + K sin t = rise sin(t + phase)
    theta_eq = math.asin(q / rise) - phase
    return TiltedExcursion(shift=a - q, stiffness=k, theta_eq=theta_eq,
                           theta_far=_turning_point(lambda t: a * math.sin(t) + k * (1.0 - math.cos(t)) - q * t,
                                                    theta_eq))


def _tilted_first_order(centre, apex, cx, cy, p, line_x):
    """``(A, K)`` of `tilted_excursion` for COMs (cx, cy) under p (scalars or arrays alike): ``A = (c_x - line_x)
    + p (c_y - P_y)``, ``K = (Q_y - c_y) + p (c_x - Q_x)``, P the normals' intersection ``centre``, Q ``apex``."""
    return (cx - line_x) + p * (cy - centre[1]), (apex[1] - cy) + p * (cx - apex[0])


def tilted_cone_margins(contacts, com0, coms, p, q, theta_max):
    """(n,) [m] `TiltedExcursion.cone_margin` of `tilted_excursion` at each COM of ``coms`` (n, 2) under its own
    wrench (p_i, q_i), the shift measured from the liftoff COM ``com0``: many samples of one swing at once (the
    stance's rolling geometry computed once). A stance that is not stable under its wrench (K <= 0) has a
    margin <= -|A - q| there."""
    centre, apex, _, _, _ = _rolling_geometry(contacts)
    coms = np.asarray(coms, dtype=float)
    a, k = _tilted_first_order(centre, apex, coms[:, 0], coms[:, 1], np.asarray(p, dtype=float), float(com0[0]))
    return 0.5 * theta_max * k - np.abs(a - np.asarray(q, dtype=float))


def _turning_point(rise, theta_eq):
    """The root of ``rise`` (U(t) - U(0), zero at 0 and falling towards ``theta_eq``) beyond ``theta_eq``, or +-inf."""
    if theta_eq == 0.0:
        return 0.0
    side = math.copysign(1.0, theta_eq)
    lo, hi = abs(theta_eq), 2.0 * abs(theta_eq)
    while rise(side * hi) < 0.0:                 # step out until the potential is back above its start
        lo, hi = hi, 2.0 * hi
        if hi > math.pi:
            return side * math.inf
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if rise(side * mid) < 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-15 * hi:
            break
    return side * 0.5 * (lo + hi)



@functools.lru_cache(maxsize=None)
def tilted_margin_function():
    """CasADi twin of `TiltedExcursion.cone_margin` as two smooth sides, for the NLP (Lemma 6.2 under a wrench).

    Inputs ``points`` (2 x 2), ``normals`` (2 x 2, unit), ``pad_curvature`` (1 x 2, inf for a point pad),
    ``com0`` (2 x 1, the liftoff COM: its x is the equilibrium line's), ``com`` (2 x 1), ``theta_max`` (1 x 1),
    ``wrench`` (2 x 1: p [-], q [m]). Output ``sides`` (2 x 1): ``theta_max / 2 K -+ (A - q)`` with
    ``A = dx + p (c_y - P_y)``, ``dx = com_x - com0_x``, ``K = (Q_y - c_y) + p (c_x - Q_x)`` (`tilted_excursion`;
    straight segments); both >= 0 iff the first-order excursion under the wrench is within ``theta_max``.
    """
    points, normals, kb = ca.SX.sym("points", 2, 2), ca.SX.sym("normals", 2, 2), ca.SX.sym("pad_curvature", 1, 2)
    com0, com, theta_max, wrench = ca.SX.sym("com0", 2), ca.SX.sym("com", 2), ca.SX.sym("theta_max"), ca.SX.sym("wrench", 2)
    p_point, _, _ = _st._sx_pair(points, normals)
    centres = points + ca.repmat(1.0 / kb, 2, 1) * normals
    n1, n2 = normals[:, 0], normals[:, 1]
    h1, h2 = ca.dot(n1, centres[:, 0]), ca.dot(n2, centres[:, 1])
    det = n1[0] * n2[1] - n2[0] * n1[1]
    q_point = ca.vertcat(h1 * n2[1] - h2 * n1[1], n1[0] * h2 - n2[0] * h1) / det
    p, q = wrench[0], wrench[1]
    shift = (com[0] - com0[0]) + p * (com[1] - p_point[1]) - q
    stiffness = (q_point[1] - com[1]) + p * (com[0] - q_point[0])
    half = 0.5 * theta_max * stiffness
    return ca.Function("tilted_sliding_margin", [points, normals, kb, com0, com, theta_max, wrench],
                       [ca.vertcat(half - shift, half + shift)],
                       ["points", "normals", "pad_curvature", "com0", "com", "theta_max", "wrench"], ["sides"])


def robust_sliding_margin(contacts, com0, com, tolerance, budget):
    """``(margin, (theta_max, p, q))``: the least first-order slack [m] of Lemma 6.2's cone for the COM ``com`` of a
    swing, over the corners (p, q) of the wrench box ``budget`` (a `WrenchBox`: the cone is affine in (p, q), so
    the corners decide the box; `tilted_excursion`, the shift measured from the liftoff COM ``com0``), and the
    corner that sets it; ``theta_max`` from ``tolerance`` [m] (`theta_max_from_tolerance`). ``(None, ...)`` when
    no contact has a lever arm (nothing can slide)."""
    contacts = check_contacts(contacts, count=2)
    theta_max = theta_max_from_tolerance(contacts, com0, tolerance)
    if math.isinf(theta_max):
        return None, (theta_max, 0.0, 0.0)
    sliding_cone(contacts, com0, theta_max)        # com0 on the stable half-line of its stance, or ModelInputError
    return min((tilted_excursion(contacts, com, p, q, line_x=com0[0]).cone_margin(theta_max), (theta_max, p, q))
               for p in budget.p for q in budget.q)

__all__ = ["Excursion", "exact_excursion", "footprint_travel", "travel_extent", "footprint_excursion_function",
           "SlidingCone", "equilibrium_shift", "sliding_cone", "sliding_lever_arms",
           "theta_max_from_tolerance", "sliding_margin_function", "delta_theta_function", "TiltedExcursion",
           "tilted_excursion", "tilted_cone_margins", "tilted_margin_function", "robust_sliding_margin"]
