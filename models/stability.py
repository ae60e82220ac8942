"""Frictionless stance stability of a planar body with a variable center of mass.

Rimon, Mason, Burdick & Or, *A general stance stability test based on stratified
Morse theory* (papers/002): Theorem 1 (Sec. IV-C), the curvature forms of
Sec. IV-D (eqs. 12-16) and the equilibrium / stable regions of the center of mass
of Sec. V (Prop. 5.1, eqs. 17-24, Table I). Bounded sliding (Sec. VI-A) lives in
`models.sliding`, which builds on this module (this one never imports it).

Conventions (DESIGN.md): world frame x right, y up, ``e = (0, 1)``, ``m g = 1``;
a contact normal ``n_i`` points from the terrain into the body; curvatures are
``1 / radius``, convex positive (``kappa_B`` pad, ``kappa_A`` terrain). The
contacts' friction coefficient is ignored: everything here is frictionless.

Multipliers. ``lambda_i`` multiplies the *unnormalised* c-obstacle normal
``(n_i, cross(x_i, n_i))`` (body origin at the world origin), so eq. (1)/(3) reads
``sum lambda_i n_i = e`` and ``sum lambda_i cross(x_i, n_i) = c_x`` (eq. 12:
``grad U = (e, c_x)``); ``lambda_i`` is the normal force of contact i in units
of the weight. The paper's unit normals ``eta_i = (n_i, x_i x n_i) / c_i`` carry
``lambda_i^paper = c_i lambda_i``; ``lambda_i^paper / c_i`` (eq. 24) is our
``lambda_i`` and does not depend on the choice of body origin.

Regions are `Region` objects: ``kind`` is one of ``"empty"``, ``"line"``,
``"half_line"``, ``"strip"``, ``"half_plane"``, ``"plane"``. Equilibrium regions
E are closed; stable regions E^S are open (their boundary is not Morse).
"""

import functools
import itertools
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .contact import check_contacts
from .errors import ModelInputError
from .geometry import cross, finite_vector

LAMBDA_TOL = 1e-12   # [-] |lambda| below this is "zero" (a contact on the boundary of the cone)
PARALLEL_TOL = 1e-9  # [-] |cross(n_i, n_j)| below this: parallel normals; |n_x| below this: vertical
LINE_TOL = 1e-9      # [m] default tolerance of Region.contains on vertical lines

_NOT_SPANNING = "the contact normals do not positively span the vertical (Prop. 5.1)"

KINDS = ("empty", "line", "half_line", "strip", "half_plane", "plane")


@dataclass(frozen=True)
class Region:
    """A region of center-of-mass positions: every one of them is vertically invariant or a half-line.

    Attributes
    ----------
    kind : str                   # one of KINDS
    x_interval : (float, float)  # [m] (lo, hi), +-inf when unbounded; (inf, -inf) when empty;
                                 #     (x, x) for a line or a half-line
    y_max : float                # [m] top of a half-line (excluded); +inf for every other kind
    closed : bool                # boundary included (equilibrium regions) or not (stable regions)
    neutral_translation : bool   # stable except for a neutral pure translation (Table I, last row)
    note : str                   # why a region is empty or degenerate, in words
    """

    kind: str
    x_interval: tuple = (math.inf, -math.inf)
    y_max: float = math.inf
    closed: bool = False
    neutral_translation: bool = False
    note: str = ""

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ModelInputError(f"Region.kind must be one of {KINDS}, got {self.kind!r}")
        try:
            lo, hi = (float(v) for v in self.x_interval)
            y_max = float(self.y_max)
        except (TypeError, ValueError):
            raise ModelInputError(f"Region.x_interval must be a pair (lo, hi) and Region.y_max a number [m], "
                                  f"got {self.x_interval!r}, {self.y_max!r}") from None
        if math.isnan(lo) or math.isnan(hi) or math.isnan(y_max):
            raise ModelInputError(f"Region.x_interval and Region.y_max must not be NaN, got {self.x_interval!r}, {self.y_max!r}")
        object.__setattr__(self, "x_interval", (lo, hi))
        object.__setattr__(self, "y_max", y_max)

    @property
    def is_empty(self):
        return self.kind == "empty"

    def contains(self, point, tol=LINE_TOL):
        """True when the COM ``point`` is in the region; ``tol`` [m] is the width allowed to a line."""
        x, y = finite_vector(point, "point")
        lo, hi = self.x_interval
        if self.kind == "empty":
            return False
        if self.kind in ("line", "half_line"):
            if abs(x - lo) > tol:
                return False
            return self.kind == "line" or y < self.y_max
        if self.closed:
            return lo - tol <= x <= hi + tol
        return lo < x < hi


def _empty(note, closed=False):
    return Region("empty", (math.inf, -math.inf), closed=closed, note=note)


def _from_interval(lo, hi, closed, note="", neutral=False):
    """The vertical strip / half-plane / plane / line over [lo, hi] (open unless ``closed``)."""
    if lo > hi or (lo == hi and not closed) or (math.isinf(lo) and lo == hi):
        return _empty(note or "no center-of-mass position satisfies the conditions", closed)
    if lo == hi:
        kind = "line"
    elif math.isinf(lo) and math.isinf(hi):
        kind = "plane"
    elif math.isinf(lo) or math.isinf(hi):
        kind = "half_plane"
    else:
        kind = "strip"
    return Region(kind, (lo, hi), closed=closed, neutral_translation=neutral, note=note)


# ----------------------------------------------------------------------------- input checks

def _is_up(n):
    return abs(n[0]) <= PARALLEL_TOL and n[1] > 0.0


def _is_vertical(n):
    return abs(n[0]) <= PARALLEL_TOL


def _columns(contacts):
    """The unnormalised c-obstacle normals ``(n_x, n_y, cross(x_i, n_i))`` (Sec. IV-A)."""
    return [(c.normal[0], c.normal[1], cross(c.point, c.normal)) for c in contacts]


# ----------------------------------------------------------------------------- curvature forms

def rotation_curvature(rho, pad_curvature, terrain_curvature):
    """c-obstacle curvature ``kappa_i`` along a unit rotation about the point at ``rho`` on l_i (eq. 14).

    ``(rho kB - 1)(rho kA + 1) / (kA + kB)``, evaluated as ``(rho - rB)(rho kA + 1) / (1 + kA rB)``
    (eq. 16 with ``rB = 1 / kB``) so that a point pad (``kB = inf``, ``rB = 0``) gives
    ``rho (rho kA + 1)``; a flat pad (``kB = 0``) gives ``-(rho kA + 1) / kA``. For a straight
    segment (``kA = 0``) it is ``rho - rB`` (Lemma 6.1).
    """
    kb, ka = pad_curvature, terrain_curvature
    if not kb + ka > 0.0:
        raise ModelInputError(
            f"pad_curvature + terrain_curvature must be > 0 (eq. 14 divides by it), got {kb} + {ka}")
    if math.isinf(kb):
        return rho * (rho * ka + 1.0)
    if kb == 0.0:
        return -(rho * ka + 1.0) / ka
    rb = 1.0 / kb
    return (rho - rb) * (rho * ka + 1.0) / (1.0 + ka * rb)


def translation_curvature(pad_curvature, terrain_curvature):
    """c-obstacle curvature along a unit translation along the tangent: ``kA kB / (kA + kB)`` (eq. 15).

    Per unit of our (unnormalised) multiplier, i.e. eq. (15) times ``c_i``.
    """
    kb, ka = pad_curvature, terrain_curvature
    if math.isinf(kb):
        return ka
    return ka * kb / (ka + kb)


# ----------------------------------------------------------------------------- two contacts

def normal_intersection(contacts):
    """Intersection ``p`` of the two normal lines and ``rho_i``: ``p = x_i + rho_i n_i`` (Sec. V-C, Fig. 6).

    ``rho_i`` is the signed distance from contact i to ``p`` along its normal, positive on
    the body's side. Raises when the normals are parallel.
    """
    c1, c2 = check_contacts(contacts, count=2)
    (n1, n2), (x1, x2) = (c1.normal, c2.normal), (c1.point, c2.point)
    det = cross(n1, n2)
    if abs(det) <= PARALLEL_TOL:
        raise ModelInputError(
            f"contacts: the two normals {n1} and {n2} are parallel, their normal lines do not "
            f"meet (use stable_region, which handles eq. 24)")
    gap = (x2[0] - x1[0], x2[1] - x1[1])
    rho1, rho2 = cross(gap, n2) / det, cross(gap, n1) / det
    p = (x1[0] + rho1 * n1[0], x1[1] + rho1 * n1[1])
    return p, (rho1, rho2)


def _force_multipliers(n1, n2):
    """eq. (21): ``lambda_1 = (e x n2) / (n1 x n2)``, ``lambda_2 = (e x n1) / (n2 x n1)``."""
    det = cross(n1, n2)
    return (-n2[0] / det, n1[0] / det)


def _two_contact_curvatures(contacts):
    """(p, rho, lambda, kappa_i, y_max) of a non-parallel two-contact stance (eqs. 14, 20, 21).

    ``y_max = p_y - sum_i lambda_i kappa_i``: the COM height at which kappa_G (eq. 20) vanishes.
    """
    p, rho = normal_intersection(contacts)
    lam = _force_multipliers(contacts[0].normal, contacts[1].normal)
    kap = tuple(rotation_curvature(r, c.pad_curvature, c.terrain_curvature) for r, c in zip(rho, contacts))
    return p, rho, lam, kap, p[1] - lam[0] * kap[0] - lam[1] * kap[1]


def relative_curvature(contacts, com):
    """Gravity relative curvature form ``kappa_G`` of a two-contact stance (eq. 20, unit rotation about p).

    ``kappa_G = (c_y - p_y) + sum_i lambda_i (rho_i kB_i - 1)(rho_i kA_i + 1) / (kA_i + kB_i)``
    with ``lambda`` of eq. (21). Stable (given ``lambda > 0``) iff ``kappa_G < 0``. Only the COM
    height enters: the value is meaningful at equilibrium, i.e. for ``com`` on the vertical
    through ``p`` (`equilibrium_region`).
    """
    contacts = check_contacts(contacts, count=2)
    _, cy = finite_vector(com, "com")
    p, _, lam, kap, _ = _two_contact_curvatures(contacts)
    return (cy - p[1]) + lam[0] * kap[0] + lam[1] * kap[1]


def stability_points_z(contacts):
    """The points ``z_i`` of eq. (23) (two straight supports) and the top of the stable half-line.

    ``z_i`` is where the vertical l' through ``p`` meets the line perpendicular to l_i
    through the pad's center of curvature ``x_i + rB_i n_i``; the half-line lies below
    ``z_1 + sin(a1) cos(a2) / sin(a1 + a2) (z_2 - z_1)`` (``a_i``: angle of ``n_i`` from the
    vertical). Returns ``(z_1, z_2, top)``, each a point (x, y).
    """
    contacts = check_contacts(contacts, count=2)
    for i, c in enumerate(contacts):
        if c.terrain_curvature != 0.0:
            raise ModelInputError(
                f"contacts[{i}].terrain_curvature must be 0 (eq. 23 is for straight supports), "
                f"got {c.terrain_curvature}")
        if c.pad_curvature == 0.0:
            raise ModelInputError(f"contacts[{i}] needs a finite pad radius for eq. 23, got a flat pad")
    p, rho = normal_intersection(contacts)
    lam = _force_multipliers(contacts[0].normal, contacts[1].normal)
    zs = []
    for r, c in zip(rho, contacts):
        cos_a = c.normal[1]
        if abs(cos_a) <= PARALLEL_TOL:
            raise ModelInputError("contacts: a horizontal normal has no point z_i (eq. 23)")
        zs.append((p[0], p[1] - (r - c.pad_radius) / cos_a))
    w2 = lam[1] * contacts[1].normal[1]          # = sin(a1) cos(a2) / sin(a1 + a2)
    top = (p[0], zs[0][1] + w2 * (zs[1][1] - zs[0][1]))
    return zs[0], zs[1], top


# ----------------------------------------------------------------------------- multipliers

def _affine_solve(cols):
    """For independent columns: ``lambda(c_x) = u + c_x w`` solving the rows that determine it.

    Three columns: the 3x3 system ``M lambda = (0, 1, c_x)``. Two columns with parallel
    vertical normals: rows (n_y, torque). Returns (u, w) or None when the columns are
    linearly dependent.
    """
    if len(cols) == 3:
        m = np.array(cols, dtype=float).T
        scale = np.prod(np.linalg.norm(m, axis=0))
        if abs(np.linalg.det(m)) <= 1e-12 * scale:
            return None
        sol = np.linalg.solve(m, np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]))
        return sol[:, 0], sol[:, 1]
    (_, a1, t1), (_, a2, t2) = cols
    det = a1 * t2 - a2 * t1
    if abs(det) <= 1e-12 * math.hypot(a1, t1) * math.hypot(a2, t2):
        return None
    return np.array([t2, -t1]) / det, np.array([-a2, a1]) / det


def _interval(u, w, strict):
    """The c_x interval where ``u + c_x w >= 0`` (or ``> 0`` when ``strict``)."""
    lo, hi = -math.inf, math.inf
    for ui, wi in zip(u, w):
        if abs(wi) <= 1e-12 * max(1.0, abs(ui)):
            if ui < -LAMBDA_TOL or (strict and ui <= LAMBDA_TOL):
                return math.inf, -math.inf
            continue
        bound = -ui / wi
        if wi > 0:
            lo = max(lo, bound)
        else:
            hi = min(hi, bound)
    if not strict and hi < lo <= hi + 1e-9 * (1.0 + abs(lo) + abs(hi)):
        # A one-point interval (e along one normal, the others unable to help: the line l_i)
        # comes back with its ends swapped by rounding; keep it as the closed line it is.
        lo = hi = 0.5 * (lo + hi)
    return lo, hi


def frictionless_multipliers(contacts, com):
    """The multipliers ``lambda`` of eq. (1)/(3): ``sum lambda_i n_i = e``, ``sum lambda_i x_i x n_i = c_x``.

    - k = 1: ``n_1 = +-e`` gives ``lambda = (+-1,)``; the torque row then needs ``c_x = x_1``.
    - k = 2, non-parallel normals: the force rows fix ``lambda`` (eq. 21, whatever ``com``);
      the torque row holds iff ``c_x = p_x`` (`normal_intersection`).
    - k = 2, parallel vertical normals: the vertical-force and torque rows (2x2 system).
    - k = 3: the 3x3 system.
    - k > 3: not unique (a least-norm solution has no physical meaning). We return the
      solution carried by one 3-subset (Theorem 1, condition 7): the subset of independent
      c-obstacle normals whose smallest multiplier is largest, zeros elsewhere.

    Raises ModelInputError when no unique solution exists: a single non-vertical normal,
    parallel non-vertical normals, coincident normal lines, three concurrent normal lines
    (or all three parallel), or k > 3 with no independent 3-subset.

    Returns
    -------
    numpy.ndarray, shape (k,)
    """
    contacts = check_contacts(contacts)
    cx, _ = finite_vector(com, "com")
    k = len(contacts)
    if k == 1:
        n = contacts[0].normal
        if not _is_vertical(n):
            raise ModelInputError(
                f"contacts: a single contact with non-vertical normal {n} cannot balance gravity "
                f"(no multiplier solves eq. 1)")
        return np.array([math.copysign(1.0, n[1])])
    cols = _columns(contacts)
    if k == 2:
        n1, n2 = contacts[0].normal, contacts[1].normal
        if abs(cross(n1, n2)) > PARALLEL_TOL:
            return np.array(_force_multipliers(n1, n2))
        if not _is_vertical(n1):
            raise ModelInputError(
                f"contacts: parallel non-vertical normals {n1}, {n2} cannot balance gravity")
        sol = _affine_solve(cols)
        if sol is None:
            raise ModelInputError("contacts: the two normal lines coincide, the multipliers are not unique")
        return sol[0] + cx * sol[1]
    if k == 3:
        sol = _affine_solve(cols)
        if sol is None:
            raise ModelInputError(
                "contacts: the three normal lines are concurrent (or all parallel): the c-obstacle "
                "normals are dependent and the multipliers are not unique (Sec. V-D)")
        return sol[0] + cx * sol[1]
    best, best_min = None, -math.inf
    for subset in itertools.combinations(range(k), 3):
        sol = _affine_solve([cols[i] for i in subset])
        if sol is None:
            continue
        lam = sol[0] + cx * sol[1]
        if lam.min() > best_min:
            best, best_min = (subset, lam), lam.min()
    if best is None:
        raise ModelInputError(f"contacts: no 3 of the {k} contacts have independent c-obstacle normals")
    out = np.zeros(k)
    out[list(best[0])] = best[1]
    return out


def is_stable_normal_cone(contacts, com, tol=LINE_TOL):
    """Theorem 1's first-order test: ``grad U = (e, c_x)`` in the interior of the normal cone (eqs. 7, 8).

    All multipliers strictly positive, with the equations solved exactly: for k = 1, 2 the COM
    must also be on the equilibrium line (within ``tol`` [m]). k = 1, 2 still need the curvature
    test (9) (`stable_region`); k >= 3 is stable with this test alone (generic stances).
    k > 3: True on the hull of the open intervals where condition (7) holds for some
    independent 3-subset; the hull lies in the interior of N (convexity), where U is Morse.
    Degenerate stances (dependent c-obstacle normals) give False.
    """
    contacts = check_contacts(contacts)
    x, _ = finite_vector(com, "com")
    k = len(contacts)
    if k == 1:
        c = contacts[0]
        return _is_up(c.normal) and abs(x - c.point[0]) <= tol
    if k == 2:
        n1, n2 = contacts[0].normal, contacts[1].normal
        if abs(cross(n1, n2)) > PARALLEL_TOL:
            lam = _force_multipliers(n1, n2)
            p, _ = normal_intersection(contacts)
            return min(lam) > LAMBDA_TOL and abs(x - p[0]) <= tol
        if not _is_vertical(n1):
            return False
        sol = _affine_solve(_columns(contacts))
        return sol is not None and bool(np.all(sol[0] + x * sol[1] > LAMBDA_TOL))
    lo, hi = _stable_interval_3plus(contacts)
    return lo < x < hi


# ----------------------------------------------------------------------------- regions

def _pair_interval(contacts, cols):
    """Closed c_x interval of E for an independent pair, or None when the pair is dependent."""
    n1, n2 = contacts[0].normal, contacts[1].normal
    if abs(cross(n1, n2)) > PARALLEL_TOL:
        lam = _force_multipliers(n1, n2)
        if min(lam) < -LAMBDA_TOL:
            return math.inf, -math.inf
        p, _ = normal_intersection(contacts)
        return p[0], p[0]
    if not _is_vertical(n1):
        return math.inf, -math.inf
    sol = _affine_solve(cols)
    return None if sol is None else _interval(sol[0], sol[1], strict=False)


def _subset_interval(contacts, cols, subset):
    """Closed c_x interval of E for one subset, or None when its c-obstacle normals are dependent."""
    cs, cl = [contacts[i] for i in subset], [cols[i] for i in subset]
    if len(subset) == 1:
        c = cs[0]
        return (c.point[0], c.point[0]) if _is_up(c.normal) else (math.inf, -math.inf)
    if len(subset) == 2:
        return _pair_interval(cs, cl)
    sol = _affine_solve(cl)
    return None if sol is None else _interval(sol[0], sol[1], strict=False)


def equilibrium_region(contacts):
    """Equilibrium region E of the COM (Prop. 5.1, Sec. V-B to V-D), a closed `Region`.

    Empty unless the normals positively span ``e``. Generically a vertical line for k = 1
    (l_1, needs ``n_1 = e``) and k = 2 (l' through ``p``); a strip or half-plane for
    parallel vertical normals (k = 2) and for k = 3; for k >= 4 the union over the
    subsets of independent c-obstacle normals (Caratheodory: 3-subsets and the smaller
    ones they reduce to), which is convex (Sec. V-D), hence a strip, half-plane or plane.
    """
    contacts = check_contacts(contacts)
    cols = _columns(contacts)
    k = len(contacts)
    if k <= 3:
        iv = _subset_interval(contacts, cols, tuple(range(k)))
        if iv is not None:
            return _from_interval(*iv, closed=True, note="" if iv[0] <= iv[1] else _NOT_SPANNING)
    lo, hi = math.inf, -math.inf
    for size in range(1, min(3, k) + 1):
        for subset in itertools.combinations(range(k), size):
            iv = _subset_interval(contacts, cols, subset)
            if iv is not None and iv[0] <= iv[1]:
                lo, hi = min(lo, iv[0]), max(hi, iv[1])
    return _from_interval(lo, hi, closed=True, note="" if lo <= hi else _NOT_SPANNING)


def _single_contact_region(c):
    """Table I from eq. (19): the lower half-line ``s_cm < 1 / kB`` on l_1, or empty.

    With ``K = kA + kB`` and the rotation centre at ``rho`` on l_1, (19) with
    ``rho_cm . e = s_cm - rho`` is ``kappa_G(rho) = s_cm - 1/K - 2 kA rho / K + kA kB rho^2 / K``
    (rho = +-inf: translation, eq. 15, coefficient ``kA kB / K``). Negative for every rho iff
    ``kA kB < 0`` and the discriminant is negative: ``s_cm < 1 / kB``. ``kA = 0``: the form is
    ``s_cm - rB`` for every finite rho and 0 for the translation (neutral). ``kA kB > 0`` or
    ``kB = 0 < kA``: indefinite, always unstable.
    """
    n, (x1, y1) = c.normal, c.point
    if not _is_up(c.normal):
        return _empty(f"a single contact needs its normal vertical up for equilibrium, got {n} (Sec. V-B)")
    kb, ka = c.pad_curvature, c.terrain_curvature
    if ka * kb >= 0.0 and ka != 0.0:
        return _empty("convex support under a convex or flat pad: always unstable (Table I)")
    top = y1 + c.pad_radius          # 1 / kB above the contact (pad_radius = 0 for a point pad)
    if ka == 0.0:
        return Region("half_line", (x1, x1), top, neutral_translation=True,
                      note="flat support: neutral under pure horizontal translation (Table I)")
    return Region("half_line", (x1, x1), top)


def _parallel_region(contacts, cols):
    """Two parallel vertical normals: E^S from eq. (24), including the mixed-sign sub-strip.

    The stratum's tangent is a horizontal translation; ``kappa_G(c_x) = sum lambda_i(c_x) a_i``
    with ``a_i = kA_i kB_i / (kA_i + kB_i)`` and ``lambda(c_x)`` affine in ``c_x`` (the vertical
    force and torque rows), so ``kappa_G`` is affine in ``c_x``: the stable set is E's open
    interval cut by one threshold ``c_x* = -A / B`` where ``kappa_G = A + B c_x``.
    """
    n1 = contacts[0].normal
    if not _is_vertical(n1):
        return _empty("parallel non-vertical normals: no equilibrium (Sec. V-C)")
    sol = _affine_solve(cols)
    if sol is None:
        return _empty("the two normal lines coincide: not generic (multipliers not unique)")
    u, w = sol
    lo, hi = _interval(u, w, strict=True)
    if not lo < hi:
        return _empty(_NOT_SPANNING)
    a = np.array([translation_curvature(c.pad_curvature, c.terrain_curvature) for c in contacts])
    coef_a, coef_b = float(u @ a), float(w @ a)
    if np.all(a == 0.0):
        return _from_interval(lo, hi, closed=False, neutral=True,
                              note="flat contacts: neutral under pure horizontal translation (eq. 24)")
    if abs(coef_b) <= 1e-15:
        if coef_a < 0.0:
            return _from_interval(lo, hi, closed=False)
        return _empty("kappa_G >= 0 across the equilibrium strip (eq. 24)")
    bound = -coef_a / coef_b
    if coef_b > 0.0:
        hi = min(hi, bound)
    else:
        lo = max(lo, bound)
    return _from_interval(lo, hi, closed=False, note="" if lo < hi else "kappa_G >= 0 across the strip (eq. 24)")


def _stable_interval_3plus(contacts):
    """Hull of the open c_x intervals where some independent 3-subset has all lambda > 0 (Theorem 1, (7))."""
    cols = _columns(contacts)
    lo, hi = math.inf, -math.inf
    for subset in itertools.combinations(range(len(contacts)), 3):
        sol = _affine_solve([cols[i] for i in subset])
        if sol is None:
            continue
        a, b = _interval(sol[0], sol[1], strict=True)
        if a < b:
            lo, hi = min(lo, a), max(hi, b)
    return lo, hi


def stable_region(contacts):
    """Stable region E^S of the COM (Sec. V, eqs. 19-24, Table I), an open `Region`.

    - k = 1: Table I, the lower half-line ``y < y_1 + 1 / kB`` on l_1 (``s_cm < 1 / kB``) when
      the support and pad curvatures have opposite signs; flat support: the same half-line,
      flagged ``neutral_translation``; empty otherwise.
    - k = 2, non-parallel normals: the lower half-line ``kappa_G < 0`` (eq. 20) on the
      vertical through ``p``: ``y_max = p_y - sum lambda_i kappa_i(rho_i)``. When e lies on an
      edge of the cone (one ``lambda = 0``) the active contact alone decides (Sec. IV-C, last
      paragraph; a sufficient test).
    - k = 2, parallel vertical normals: eq. (24): all of E's interior, a sub-strip (mixed
      signs), or empty; all-flat contacts give E's interior flagged ``neutral_translation``.
    - k >= 3: where Theorem 1's condition (7) holds, i.e. the interior of E when every
      contact can be loaded (for k = 3 exactly the open interval of all lambda > 0). Concurrent
      (or all parallel) normal lines are not generic: the stratum is not a point and the
      curvature would matter; we return an empty region with a note (conservative).
    """
    contacts = check_contacts(contacts)
    k = len(contacts)
    if k == 1:
        return _single_contact_region(contacts[0])
    if k == 2:
        n1, n2 = contacts[0].normal, contacts[1].normal
        if abs(cross(n1, n2)) <= PARALLEL_TOL:
            return _parallel_region(contacts, _columns(contacts))
        p, _, lam, _, y_max = _two_contact_curvatures(contacts)
        if min(lam) < -LAMBDA_TOL:
            return _empty(_NOT_SPANNING)
        if min(lam) <= LAMBDA_TOL:
            active = contacts[0] if lam[0] > lam[1] else contacts[1]
            inner = _single_contact_region(active)
            return Region(inner.kind, inner.x_interval, inner.y_max, False, inner.neutral_translation,
                          "e is along one normal: the other contact is inactive; tested on the active one")
        return Region("half_line", (p[0], p[0]), y_max)
    lo, hi = _stable_interval_3plus(contacts)
    if lo < hi:
        return _from_interval(lo, hi, closed=False)
    cols = np.array(_columns(contacts), dtype=float)
    if np.linalg.matrix_rank(cols, tol=1e-9 * max(1.0, np.abs(cols).max())) < 3:
        return _empty("the normal lines are concurrent or all parallel: not generic (Sec. V-D)")
    return _empty("no center-of-mass position loads three independent contacts (Theorem 1, (7))")


# ----------------------------------------------------------------------------- symbolic twins

def _sx_unit(v):
    return v / ca.sqrt(v[0] ** 2 + v[1] ** 2)


def _sx_cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def _sx_pair(points, normals):
    """Symbolic p, rho, lambda of two contacts (eq. 21); normals are normalised here."""
    n1, n2 = _sx_unit(normals[:, 0]), _sx_unit(normals[:, 1])
    x1, x2 = points[:, 0], points[:, 1]
    det = _sx_cross(n1, n2)
    gap = x2 - x1
    rho1, rho2 = _sx_cross(gap, n2) / det, _sx_cross(gap, n1) / det
    p = x1 + rho1 * n1
    lam = ca.vertcat(-n2[0] / det, n1[0] / det)
    return p, (rho1, rho2), lam


def _sx_rotation_curvature(rho, pad_curvature, terrain_curvature):
    """eq. (14) in the radius form ``(rho - rB)(rho kA + 1) / (1 + kA rB)``, ``rB = 1 / kB``.

    A point pad is ``kB = inf`` (IEEE ``1 / inf = 0``); a flat pad (``kB = 0``) is not
    representable: pass a tiny curvature instead.
    """
    rb = 1.0 / pad_curvature
    return (rho - rb) * (rho * terrain_curvature + 1.0) / (1.0 + terrain_curvature * rb)


def _sx_two_contact(points, normals, kb, ka):
    """Symbolic p, lambda and ``sum_i lambda_i kappa_i`` (eqs. 14, 20, 21): ``y_max = p_y - sum``."""
    p, rho, lam = _sx_pair(points, normals)
    curv = lam[0] * _sx_rotation_curvature(rho[0], kb[0], ka[0]) + lam[1] * _sx_rotation_curvature(rho[1], kb[1], ka[1])
    return p, lam, curv


@functools.lru_cache(maxsize=None)
def multipliers_function(k):
    """CasADi twin of `frictionless_multipliers` for k = 2 or 3.

    Inputs ``points`` (2 x k), ``normals`` (2 x k, normalised inside), ``com`` (2 x 1).
    Outputs ``lambda`` (k x 1); for k = 2 also ``line_x``, the abscissa of ``p`` (the COM is in
    equilibrium iff ``com_x == line_x``). k = 3 uses Cramer's rule on eq. (3).
    """
    if k not in (2, 3):
        raise ModelInputError(f"k must be 2 or 3 for multipliers_function, got {k!r}")
    points, normals, com = ca.SX.sym("points", 2, k), ca.SX.sym("normals", 2, k), ca.SX.sym("com", 2)
    if k == 2:
        p, _, lam = _sx_pair(points, normals)
        return ca.Function("frictionless_multipliers_2", [points, normals, com], [lam, p[0]],
                           ["points", "normals", "com"], ["lambda", "line_x"])
    cols = []
    for i in range(3):
        n = _sx_unit(normals[:, i])
        cols.append(ca.vertcat(n[0], n[1], _sx_cross(points[:, i], n)))
    rhs = ca.vertcat(0.0, 1.0, com[0])

    def det3(a, b, c):
        return (a[0] * (b[1] * c[2] - b[2] * c[1]) - b[0] * (a[1] * c[2] - a[2] * c[1])
                + c[0] * (a[1] * b[2] - a[2] * b[1]))

    den = det3(*cols)
    lam = ca.vertcat(det3(rhs, cols[1], cols[2]), det3(cols[0], rhs, cols[2]),
                     det3(cols[0], cols[1], rhs)) / den
    return ca.Function("frictionless_multipliers_3", [points, normals, com], [lam],
                       ["points", "normals", "com"], ["lambda"])


@functools.lru_cache(maxsize=None)
def kappa_G_function():
    """CasADi twin of `relative_curvature` (eq. 20, general curvatures).

    Inputs ``points`` (2 x 2), ``normals`` (2 x 2), ``pad_curvature`` (1 x 2, inf allowed for a
    point pad, not 0), ``terrain_curvature`` (1 x 2), ``com`` (2 x 1). Outputs ``kappa_G``,
    ``p`` (2 x 1), ``lambda`` (2 x 1) and ``y_max``, the top of the stable half-line.
    """
    points, normals = ca.SX.sym("points", 2, 2), ca.SX.sym("normals", 2, 2)
    kb, ka, com = ca.SX.sym("pad_curvature", 1, 2), ca.SX.sym("terrain_curvature", 1, 2), ca.SX.sym("com", 2)
    p, lam, curv = _sx_two_contact(points, normals, kb, ka)
    kappa_g = (com[1] - p[1]) + curv
    return ca.Function("kappa_G", [points, normals, kb, ka, com], [kappa_g, p, lam, p[1] - curv],
                       ["points", "normals", "pad_curvature", "terrain_curvature", "com"],
                       ["kappa_G", "p", "lambda", "y_max"])


def contact_arrays(contacts):
    """Numeric inputs of the twins: (points 2xk, normals 2xk, pad_curvature 1xk, terrain_curvature 1xk)."""
    contacts = check_contacts(contacts)
    points = np.array([c.point for c in contacts], dtype=float).T
    normals = np.array([c.normal for c in contacts], dtype=float).T
    pads = np.array([[c.pad_curvature for c in contacts]], dtype=float)
    terrain = np.array([[c.terrain_curvature for c in contacts]], dtype=float)
    return points, normals, pads, terrain


__all__ = [
    "Region", "KINDS", "rotation_curvature", "translation_curvature", "normal_intersection",
    "relative_curvature", "stability_points_z", "frictionless_multipliers", "is_stable_normal_cone",
    "equilibrium_region", "stable_region", "multipliers_function", "kappa_G_function", "contact_arrays",
]
