"""Closed-form contact-mode motions from rest: a fast, exact strong-equilibrium test and its NLP twin.

`models.strong_equilibrium` decides strong equilibrium (Pang & Trinkle 1996;
Trinkle, Pang, Sudarsky & Lo 1997) by enumerating all 4^k contact modes with LPs.
This module decides the same question from the structure of those modes, in
closed form, so that it is fast enough for every knot of a plan and smooth
enough to be an NLP constraint.

Which modes can move. In the scaled coordinates of `models.strong_equilibrium`
(accelerations in units of g, ``alpha`` times the radius of gyration ``rho``,
moment arms ``r / rho``, forces in units of M g) the body's mass matrix is the
identity, so Newton-Euler from rest reads ``a = w + sum_i J_i^T f_i`` with the
contact Jacobian rows ``Jn_i = (n_x, n_y, cross(r_i, n_i))`` and ``Jt_i = (t_x,
t_y, cross(r_i, t_i))``. A sticking contact pins two rows of ``a`` (``J_i a =
0``), a sliding contact one (``Jn_i a = 0``), a separating contact none. Two
distinct sticking contacts, a sticking and a sliding one, or three sliding ones
pin all of ``a``, unless the geometry is degenerate (a 3 x 3 determinant below
vanishes: coincident contacts, a normal line through the sticking contact,
three concurrent normal lines). So for non-degenerate geometry only these modes
can have ``a != 0``, every other contact separating:

    free fall          no contact force:                  a = w
    pivot about j      j sticks:   f_j = -(J_j J_j^T)^-1 J_j w,   det = 1 + |r_j|^2
    slide i (+ or -)   i slides:   f_n,i = -Jn_i w / d_i,        d_i = Jn_i . E_i
    slide i and l      both slide: (f_n,i, f_n,l) = -G^-1 (Jn_i w, Jn_l w)

with the sliding force direction ``E_i = Jn_i - s mu Jt_i`` (``s = +1`` for
``slide+``, whose tangential acceleration is ``>= 0``: friction opposes it) and
``G`` the 2 x 2 matrix of ``Jn . E``. Each has a *unique* solution, so it is
dynamically consistent exactly when all its sign conditions hold:

    free fall        Jn_m a >= 0 for every contact
    pivot about j    f_n,j >= 0, mu f_n,j -+ f_t,j >= 0; Jn_m a >= 0, m != j
    slide            f_n >= 0;  s Jt a >= 0 per slider; Jn_m a >= 0 for the rest

and strong equilibrium holds iff weak equilibrium holds and every such mode is
inconsistent or has ``a = 0``. The *strong margin* is the smallest, over the
modes, of the largest violation of a mode's conditions (``min over modes of
-min(conditions)``, dimensionless): positive means every mode is excluded with
that margin. The test is exact when the geometry is non-degenerate and the
sliding denominators ``d_i``, ``det G`` are non-zero; `strongly_balanced` falls back
to the LP enumeration otherwise, and when the margin is within its tolerance of 0.

A point mass (radius of gyration 0: the plan's robot without pad masses and
without base inertia) has no rotational inertia, so the scaled coordinates above
do not exist. Lengths are then measured in units of ``L``, the RMS distance of the
contacts from the COM, and the mass matrix is ``diag(1, 1, eps)`` with ``eps = I /
(M L^2) = 0`` (`mode_candidates` takes ``eps``; 1 is the scaled body above). A point
mass is the limit of a body whose inertia tends to 0, and every mode keeps a finite
limit but free fall: a pivot turns about its pad at ``alpha = (torque about the
pad) / |r_j|^2``, a slide or two slides balance the torque with their normal forces.
Free fall from rest with a torque ``w_tau != 0`` becomes a *spin*, infinitely fast in
the limit, consistent exactly when it separates every contact, ``sign(w_tau)
cross(r_m, n_m) >= 0``; without a torque the body falls without turning (``n_m . w
>= 0``). The spin's conditions are dimensionless signs of the lever arms, whatever
``|w_tau|``: a point mass spins off under any torque its contacts do not resist.
Only this dynamic test sees the inertia: weak equilibrium (Or & Rimon, Thm. 1: an LP
in the COM and the wrench) and the stance stability test of Rimon, Mason, Burdick & Or
(Thm. 1, eqs. 7-9: COM height, lambda and curvatures) involve neither ``I`` nor ``M``,
so a point mass keeps the same feasible and stable COM regions, and its strong
equilibrium is their subset where no mode of the limit above is consistent. Checked
against the 4^k-mode LPs at a small inertia, a brute-force enumeration and MuJoCo
(tests/models/test_point_mass.py, tests/models/test_mujoco_strong_equilibrium.py).

The same arithmetic builds floats, CasADi SX (`strong_mode_function`) and numpy
arrays (`strong_margins`, `mode_exclusions_of`: many stances and wrenches in one
evaluation, bit for bit the floats of one call each), so the NLP constrains exactly
what the verifier checks.
"""

import itertools
import math
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from .contact import Wrench, check_contacts
from .equilibrium import in_equilibrium, pairwise_region
from .errors import ModelInputError
from .geometry import finite_scalar, finite_vector
from .interval import Interval
from .strong_equilibrium import body_units, rms_arm, strong_equilibrium

__all__ = ["ModeCandidate", "StrongMargin", "mode_candidates", "mode_exclusions", "mode_exclusions_of", "strong_margin",
           "strong_margins", "strongly_balanced", "strong_decisions", "strong_mode_function", "mode_count"]

SOFTMIN_SHARPNESS = 10.0   # beta of the soft-min weights, per unit of (dimensionless) condition


@dataclass(frozen=True)
class ModeCandidate:
    """One mode that can move from rest, with its unique solution's sign conditions (all >= 0: consistent)."""

    mode: tuple            # per contact: 'stick', 'slide+', 'slide-' or 'separate'
    conditions: tuple      # dimensionless, see the module docstring
    acceleration: tuple    # scaled (a_x / g, a_y / g, alpha rho / g) of the unique solution
    denominator: object    # d_i or det G of a sliding mode (None otherwise): 0 makes it non-unique


def _jacobian_rows(normal, arm):
    (nx, ny), (rx, ry) = normal, arm
    tx, ty = -ny, nx
    return (nx, ny, rx * ny - ry * nx), (tx, ty, rx * ty - ry * tx)


def _dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _add(a, *terms):
    """a + sum of coefficient * vector over ``terms`` = ((coefficient, vector), ...)."""
    return tuple(a[j] + sum(c * v[j] for c, v in terms) for j in range(3))


def _det3(u, v, w):
    return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
            + u[2] * (v[0] * w[1] - v[1] * w[0]))


def mode_candidates(normals, arms, mus, wrench, eps=1):
    """The modes that can move from rest and the sign conditions of their unique solutions.

    Pang & Trinkle's acceleration-level contact problem from rest, solved per mode in
    closed form (module docstring). Plain arithmetic only: the inputs may be floats,
    CasADi SX scalars or numpy arrays (one element per stance, broadcast together).

    The conditions are scaled so that their values compare across modes and stay
    smooth where a sliding denominator ``d`` (``det G``) crosses 0: each is the
    condition times ``d^2 / (1 + d^2)`` (same sign; it tends to 0, not to infinity,
    as the mode loses its unique solution). A mode with one degree of freedom (pivot,
    two slides) moves as ``a = s v`` with ``v`` fixed by the kinematics; its
    acceleration conditions are ``s g_m``, and the products ``g_m g_n`` of their
    geometric factors are conditions too. They hold whenever the others do with
    ``s != 0``, so they change no answer, but when two factors disagree in sign the
    mode is impossible whatever the wrench, and they say so with a margin that does
    not shrink with ``|s|``.

    With the mass matrix ``M = diag(1, 1, eps)`` the formulas stay finite at ``eps =
    0`` (the point mass): they use ``M v`` and ``eps M^-1 = diag(eps, eps, 1)``, never
    ``M^-1``. At ``eps = 1`` every added term is an exact 0 or a product by 1, so the
    numbers are bit for bit those of the identity mass matrix.

    Parameters
    ----------
    normals : sequence of (nx, ny)   # unit, terrain into body
    arms : sequence of (rx, ry)      # (contact - com) / L, L = rho (or, for a point mass, the RMS arm)
    mus : sequence of float
    wrench : (w_x, w_y, w_tau / L)   # weight-relative external wrench, scaled
    eps : float                      # I / (M L^2) >= 0: 1 for a body with inertia, 0 for a point mass

    Returns
    -------
    list of ModeCandidate, in the order free fall, pivots, single slides, pairs of slides.
    """
    k = len(normals)
    rows = [_jacobian_rows(n, r) for n, r in zip(normals, arms)]
    w = tuple(wrench)

    def others(moving):
        return [rows[m][0] for m in range(k) if m not in moving]

    def name(**modes):
        return tuple(modes.get(str(m), "separate") for m in range(k))

    def one_freedom(factors, amplitude, scale):
        """A motion a = s v: its acceleration conditions ``scale s g`` and the products ``g h`` of the factors."""
        return (*[scale * amplitude * g for g in factors],
                *[g * h for g, h in itertools.combinations(factors, 2)])

    def sliding_edge(i, s):
        return _add(rows[i][0], (-s * mus[i], rows[i][1]))

    def inertial(u):
        """``M u``."""
        return (u[0], u[1], eps * u[2])

    def weighted(u):
        """``eps M^-1 u``: finite at eps = 0."""
        return (eps * u[0], eps * u[1], u[2])

    candidates = [_free_fall(others(()), w, eps, name())]
    for j in range(k):
        jn, jt = rows[j]
        v = _cross3(jn, jt)
        det = _dot(v, v)                       # 1 + |r_j|^2 >= 1: no scaling needed
        s = _det3(w, jn, jt) / _dot(v, inertial(v))      # w . v / (v^T M v); v^T M v = eps + |r_j|^2
        # f_j = (J_j J_j^T)^-1 J_j (s M v - w), and J_j v = 0: only the part (M - 1) v of M v counts
        lever = s * (1 - eps) * v[2]
        fn = -(_det3(v, w, jt) + lever * _cross3(jt, v)[2]) / det
        ft = -(_det3(v, jn, w) + lever * _cross3(v, jn)[2]) / det
        candidates.append(ModeCandidate(
            name(**{str(j): "stick"}),
            (fn, mus[j] * fn - ft, mus[j] * fn + ft, *one_freedom([_dot(g, v) for g in others((j,))], s, 1)),
            tuple(s * c for c in v), None))
    for i in range(k):
        for s, label in ((1, "slide+"), (-1, "slide-")):
            jn, jt = rows[i]
            E = sliding_edge(i, s)
            d = _dot(jn, weighted(E))                  # Jn M^-1 E, times eps
            force = -_dot(jn, weighted(w))             # the normal force times d
            # the acceleration times d: the force rows give its linear part; its rotation (d w_tau + force E_tau)
            # / eps equals w_tau (n . E) - E_tau (n . w), written so that it is exact at eps = 1 and finite at 0
            turn = (1 - eps) * (w[2] * (jn[0] * E[0] + jn[1] * E[1]) - E[2] * (jn[0] * w[0] + jn[1] * w[1]))
            a = _add(tuple(d * c for c in w), (force, E), (turn, (0, 0, 1)))
            scale = d / (1 + d * d)
            conditions = (force + _next_order(eps, w, -(jn[0] * w[0] + jn[1] * w[1])), s * _dot(jt, a),
                          *[_dot(g, a) for g in others((i,))])
            candidates.append(ModeCandidate(name(**{str(i): label}), tuple(scale * c for c in conditions),
                                            _quotient(a, d), d))
    for i, l in itertools.combinations(range(k), 2):
        for (si, li), (sl, ll) in itertools.product(((1, "slide+"), (-1, "slide-")), repeat=2):
            Ei, El = sliding_edge(i, si), sliding_edge(l, sl)
            v = _cross3(rows[i][0], rows[l][0])
            Mv = inertial(v)
            det = _det3(Mv, Ei, El)                    # = det G (Binet-Cauchy) at eps = 1
            amplitude, fi, fl = _det3(w, Ei, El), -_det3(Mv, w, El), -_det3(Mv, Ei, w)   # s, f_i, f_l times det
            factors = [si * _dot(rows[i][1], v), sl * _dot(rows[l][1], v), *[_dot(g, v) for g in others((i, l))]]
            scale = det / (1 + det * det)
            candidates.append(ModeCandidate(
                name(**{str(i): li, str(l): ll}), (scale * fi, scale * fl, *one_freedom(factors, amplitude, scale)),
                _quotient([amplitude * c for c in v], det), det))
    return candidates


def _free_fall(rows, w, eps, mode):
    """Free fall from rest on the contacts of normal rows ``rows``: ``M a = w``, consistent when every ``Jn_m a >= 0``.

    With inertia its conditions are ``Jn_m (eps M^-1 w)`` (``eps`` times ``Jn_m a``). A point mass (eps = 0)
    spins under a torque: the conditions are the signs ``sign(w_tau) cross(r_m, n_m)`` of the spin's normal
    accelerations (module docstring); without a torque it falls without turning, ``n_m . w``.
    """
    if not _is_zero(eps):
        weighted = (eps * w[0], eps * w[1], w[2])
        return ModeCandidate(mode, tuple(_dot(jn, weighted) for jn in rows), (w[0], w[1], w[2] / eps), None)
    spin = _sign(w[2])
    return ModeCandidate(mode, tuple(spin * jn[2] + _next_order(eps, w, jn[0] * w[0] + jn[1] * w[1]) for jn in rows),
                         (w[0], w[1], _spin_rate(w[2])), None)


def _next_order(eps, w, term):
    """``term`` where a point mass (eps = 0) meets a box vertex without a torque, else 0.

    There the torque terms of free fall and of a slide's normal force vanish, and the next order of the
    limit eps -> 0 decides their sign: free fall ``n . w`` (no turning), a slide's force ``-(n . w) / d``
    times eps (``eps nw + rn w_tau`` over ``d``), whose scaled condition has the sign of ``-(n . w)``.
    """
    if not _is_zero(eps):
        return 0
    spin = _sign(w[2])
    return (1 - spin * spin) * term


def _is_zero(eps):
    """Whether the (plain number) inertia ``eps`` is 0: a point mass."""
    return eps == 0


def _sign(x):
    """sign(x) in {-1, 0, 1}, of a float, a numpy array, a CasADi symbol or an `Interval` (NaN: unknown)."""
    if isinstance(x, (ca.SX, ca.MX, ca.DM)):
        return ca.sign(x)
    if isinstance(x, Interval):
        return x.sign()
    return np.sign(x) if isinstance(x, np.ndarray) else float((x > 0) - (x < 0))


def _spin_rate(torque):
    """The scaled angular acceleration of a spinning point mass: +-inf with the torque's sign, 0 without one."""
    if isinstance(torque, np.ndarray):
        return np.where(torque == 0, 0.0, np.copysign(math.inf, torque))
    if isinstance(torque, (int, float)):
        return 0.0 if torque == 0 else math.copysign(math.inf, torque)
    return torque * math.inf          # symbols and intervals: only the conditions are read


def _quotient(values, d):
    """``values / d``: NaNs where ``d`` is 0 (no unique solution); a symbolic ``d`` (SX) divides (the acceleration
    is not used there)."""
    if isinstance(d, np.ndarray):
        with np.errstate(divide="ignore", invalid="ignore"):
            return tuple(np.where(d != 0, c / d, math.nan) for c in values)
    if isinstance(d, (int, float)) and d == 0:
        return (math.nan,) * 3
    return tuple(c / d for c in values)


def _minimum(values):
    """``min(values)``, elementwise when some are numpy arrays, choosing as the builtin does: the first
    smallest, where a NaN met first stays (so a batch gives the floats of one call each)."""
    if not any(isinstance(v, np.ndarray) for v in values):
        return min(values)
    smallest = np.asarray(values[0])
    for value in values[1:]:
        smallest = np.where(value < smallest, value, smallest)
    return smallest


def _cross3(u, v):
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def mode_count(k):
    """Number of `mode_candidates` for k contacts: 1 + k + 2k + 4 k (k - 1) / 2."""
    return 1 + 3 * k + 2 * k * (k - 1)


def _degenerate_determinants(normals, arms):
    """The 3 x 3 determinants whose zero lets a mode outside `mode_candidates` move (module docstring)."""
    rows = [_jacobian_rows(n, r) for n, r in zip(normals, arms)]
    dets = [_det3(rows[j][0], rows[j][1], rows[i][0]) for j in range(len(rows)) for i in range(len(rows)) if i != j]
    if len(rows) == 3:
        dets.append(_det3(rows[0][0], rows[1][0], rows[2][0]))
    return dets


@dataclass(frozen=True)
class StrongMargin:
    """Result of `strong_margin`.

    Attributes
    ----------
    margin : float          # min over modes of -min(conditions); > 0: every mode excluded
    mode : tuple            # the least excluded mode (the one attaining `margin`)
    acceleration : tuple    # (a_x, a_y) [m/s^2], alpha [rad/s^2] of that mode's unique solution
    degenerate : float      # smallest |3x3 determinant| or |sliding denominator|: near 0, the closed form
                            # may miss a mode (`strongly_balanced` then asks the LP enumeration)
    """

    margin: float
    mode: tuple
    acceleration: tuple
    degenerate: float


def _scaled_body(contacts, com, radius_of_gyration):
    """(contacts, normals, arms, mus, L, eps) of a body at rest, inputs checked: arms ``(contact - com) / L`` in the
    length unit and inertia of `models.strong_equilibrium.body_units` (rho and 1, or a point mass's)."""
    contacts = check_contacts(contacts)
    if not 1 <= len(contacts) <= 3:
        raise ModelInputError(f"contacts must hold 1..3 Contact, got {len(contacts)}")
    cx, cy = finite_vector(com, "com")
    rho = finite_scalar(radius_of_gyration, "radius_of_gyration")
    if not rho >= 0.0:
        raise ModelInputError(f"radius_of_gyration must be >= 0 m (0: a point mass), got {radius_of_gyration!r}")
    length, eps = body_units(contacts, (cx, cy), rho)
    arms = [((c.point[0] - cx) / length, (c.point[1] - cy) / length) for c in contacts]
    return contacts, [c.normal for c in contacts], arms, [c.mu for c in contacts], length, eps


def _scaled_wrench(wrench, length):
    """The wrench in the units of `mode_candidates`: ``(w_x, w_y, w_tau / L)``."""
    if not isinstance(wrench, Wrench):
        raise ModelInputError(f"wrench must be a Wrench, got {type(wrench).__name__}: {wrench!r}")
    return (wrench.force[0], wrench.force[1], wrench.torque / length)


def _scaled(contacts, com, wrench, radius_of_gyration):
    contacts, normals, arms, mus, length, eps = _scaled_body(contacts, com, radius_of_gyration)
    return contacts, normals, arms, mus, _scaled_wrench(wrench, length), length, eps


def _exclusion(candidate):
    """How far a mode is excluded: the largest failure of its conditions, -min (> 0: excluded)."""
    return -_minimum(candidate.conditions)


def mode_exclusions(contacts, com, wrench, radius_of_gyration):
    """Per mode of `mode_candidates` (in its order), how far it is excluded: -min of its conditions.

    Same arguments as `strong_margin`, whose margin is the smallest of these.
    """
    _, normals, arms, mus, w, _, eps = _scaled(contacts, com, wrench, radius_of_gyration)
    return [float(_exclusion(c)) for c in mode_candidates(normals, arms, mus, w, eps)]


def strong_margin(contacts, com, wrench, radius_of_gyration, gravity=9.81):
    """The closed-form strong margin of a body at rest on 1..3 contacts (module docstring).

    Parameters
    ----------
    contacts : sequence of 1..3 Contact
    com : (float, float)         # [m]
    wrench : Wrench              # weight-relative, at the COM (``Wrench.from_box_point(p, q)``)
    radius_of_gyration : float   # [m] rho >= 0, I = M rho^2; 0 is a point mass (module docstring)
    gravity : float              # [m/s^2] scales the reported acceleration only (a point mass's spin: +-inf)

    Returns
    -------
    StrongMargin. It does not check weak equilibrium (`models.equilibrium`).
    """
    contacts, normals, arms, mus, w, length, eps = _scaled(contacts, com, wrench, radius_of_gyration)
    candidates = mode_candidates(normals, arms, mus, w, eps)
    worst = min(candidates, key=_exclusion)
    sizes = [abs(d) for d in _degenerate_determinants(normals, arms)]
    sizes += [abs(c.denominator) for c in candidates if c.denominator is not None]
    a = worst.acceleration
    return StrongMargin(margin=float(_exclusion(worst)), mode=worst.mode,
                        acceleration=(gravity * a[0], gravity * a[1], gravity * a[2] / length),
                        degenerate=float(min(sizes, default=math.inf)))


# --- many stances at once: the same arithmetic on numpy arrays ---------------------------------------------

def _batches(stances, wrenches):
    """`mode_candidates` of every stance x wrench, one numpy evaluation per contact count k and inertia.

    Yields ``(positions, length, normals, arms, candidates)``: the indices into ``stances`` of the group, its
    length units L (group, 1), and the scaled normals, arms and candidates, whose numbers are arrays
    broadcasting to (group, len(wrenches)), bit for bit those of one `mode_candidates` call per pair.
    """
    groups = {}
    for position, (contacts, com, radius) in enumerate(stances):
        contacts, normals, arms, mus, length, eps = _scaled_body(contacts, com, radius)
        w = [_scaled_wrench(wrench, length) for wrench in wrenches]
        groups.setdefault((len(contacts), eps), []).append((position, normals, arms, mus, w, length))
    for (k, eps), group in groups.items():
        def column(values):
            return np.array(values, dtype=float)[:, None]

        normals = [(column([g[1][i][0] for g in group]), column([g[1][i][1] for g in group])) for i in range(k)]
        arms = [(column([g[2][i][0] for g in group]), column([g[2][i][1] for g in group])) for i in range(k)]
        mus = [column([g[3][i] for g in group]) for i in range(k)]
        w = tuple(np.array([[v[j] for v in g[4]] for g in group], dtype=float) for j in range(3))
        yield ([g[0] for g in group], column([g[5] for g in group]), normals, arms,
               mode_candidates(normals, arms, mus, w, eps))


def _first_smallest(values):
    """Index of the first smallest of ``values`` (arrays of one shape), elementwise, as ``min(..., key=)`` picks."""
    smallest, index = values[0], np.zeros(values[0].shape, dtype=int)
    for m, value in enumerate(values[1:], start=1):
        better = value < smallest
        smallest, index = np.where(better, value, smallest), np.where(better, m, index)
    return index


def mode_exclusions_of(stances, wrenches):
    """`mode_exclusions` of every stance at every wrench: ``[[[exclusion per mode] per wrench] per stance]``.

    ``stances``: sequence of (contacts, com, radius_of_gyration); ``wrenches``: sequence of Wrench. One numpy
    evaluation of `mode_candidates` per contact count, the same numbers as one call per pair.
    """
    out = [None] * len(stances)
    for positions, _, _, _, candidates in _batches(stances, wrenches):
        shape = (len(positions), len(wrenches))
        table = np.stack([np.broadcast_to(_exclusion(c), shape) for c in candidates], axis=-1).tolist()
        for position, rows in zip(positions, table):
            out[position] = rows
    return out


def strong_margins(stances, wrenches, gravity=9.81):
    """`strong_margin` of every stance at every wrench: ``[[StrongMargin per wrench] per stance]``.

    ``stances``: sequence of (contacts, com, radius_of_gyration); ``wrenches``: sequence of Wrench. One numpy
    evaluation of `mode_candidates` per contact count, the same numbers as one call per pair.
    """
    out = [None] * len(stances)
    for positions, length, normals, arms, candidates in _batches(stances, wrenches):
        shape = (len(positions), len(wrenches))
        exclusions = [np.broadcast_to(_exclusion(c), shape) for c in candidates]
        worst = _first_smallest(exclusions)
        margin = np.take_along_axis(np.stack(exclusions), worst[None], 0)[0]
        a = [np.take_along_axis(np.stack([np.broadcast_to(c.acceleration[j], shape) for c in candidates]),
                                worst[None], 0)[0] for j in range(3)]
        sizes = [abs(d) for d in _degenerate_determinants(normals, arms)]
        sizes += [abs(c.denominator) for c in candidates if c.denominator is not None]
        degenerate = np.broadcast_to(_minimum(sizes) if sizes else math.inf, shape)
        columns = zip(margin.tolist(), worst.tolist(), (gravity * a[0]).tolist(), (gravity * a[1]).tolist(),
                      (gravity * a[2] / length).tolist(), degenerate.tolist())
        for position, rows in zip(positions, columns):
            out[position] = [StrongMargin(margin=m, mode=candidates[i].mode, acceleration=(ax, ay, alpha),
                                          degenerate=d) for m, i, ax, ay, alpha, d in zip(*rows)]
    return out


# --- the exact decision --------------------------------------------------------------------------------------

def strongly_balanced(contacts, com, wrench, radius_of_gyration, tol=1e-7):
    """Strong equilibrium (Pang & Trinkle) of a body at rest on 1..3 contacts, decided exactly.

    The closed form of `strong_margin` when it is conclusive: margin beyond ``tol``
    and non-degenerate geometry (every determinant and sliding denominator above
    ``1e-6``). Otherwise `models.strong_equilibrium.strong_equilibrium` (4^k LPs)
    decides. Weak equilibrium is part of the answer in both cases
    (`models.equilibrium.in_equilibrium`).
    """
    return _decide(strong_margin(contacts, com, wrench, radius_of_gyration), contacts, com, wrench,
                   radius_of_gyration, tol)


def strong_decisions(stances, wrenches, tol=1e-7):
    """`strong_margin` and `strongly_balanced` of every stance at every wrench:
    ``[[(StrongMargin, strong) per wrench] per stance]``, the margins from one `strong_margins` evaluation.

    ``stances``: sequence of (contacts, com, radius_of_gyration); stances on the same contacts share their
    closed-form equilibrium strips (`models.equilibrium.pairwise_region`).
    """
    strips = {}
    return [[(result, _decide(result, contacts, com, wrench, radius, tol, strips))
             for wrench, result in zip(wrenches, margins)]
            for (contacts, com, radius), margins in zip(stances, strong_margins(stances, wrenches))]


def _concluded_by_margin(result, tol):
    """Whether the closed form decides (module docstring): non-degenerate, margin beyond ``tol``, and the least
    excluded mode, if consistent, moves (a consistent mode at rest, a balanced pivot on one pad, is static)."""
    moving = not result.margin < 0 or max(map(abs, result.acceleration)) > tol
    return result.degenerate > 1e-6 and abs(result.margin) > tol and moving


def _decide(result, contacts, com, wrench, radius_of_gyration, tol, strips=None):
    """`strongly_balanced` from the closed-form ``result`` of `strong_margin`; ``strips`` caches the strips
    R(wrench) of `models.equilibrium.pairwise_region` by (contacts, wrench)."""
    if _concluded_by_margin(result, tol):
        if result.margin < 0:
            return False
        strip = None
        if strips is not None:
            key = (tuple(contacts), wrench)
            if key not in strips:
                strips[key] = pairwise_region(contacts, wrench)
            strip = strips[key]
        return in_equilibrium(contacts, com, wrench, strip)
    return strong_equilibrium(contacts, com, wrench, radius_of_gyration=radius_of_gyration).strong


@lru_cache(maxsize=None)
def strong_mode_function(k, mode, point_mass=False):
    """CasADi SX Function "strong_mode_k_m" ("point_mass_mode_k_m"): the NLP twin of one mode of `mode_candidates`.

    Inputs: points (2 x k) [m], normals (2 x k, unit), mu (1 x k), com (2 x 1) [m],
    rho2 (1 x 1) [m^2] squared radius of gyration, wrench (3 x 1) = (p, -1, q) weight-relative.
    Output: bound (1 x 1), the soft-min weighted mean of mode ``mode``'s conditions, an upper
    bound of their minimum (weights exp(-beta c) / sum, beta = SOFTMIN_SHARPNESS):
    ``bound <= -margin`` implies the mode is excluded by ``margin``. With ``point_mass`` the
    body has no inertia (rho2 is not read): the conditions of the point mass, in units of the
    RMS arm (module docstring).
    """
    points, normals, mu = ca.SX.sym("points", 2, k), ca.SX.sym("normals", 2, k), ca.SX.sym("mu", 1, k)
    com, rho2, wrench = ca.SX.sym("com", 2), ca.SX.sym("rho2"), ca.SX.sym("wrench", 3)
    pads = [(points[0, i], points[1, i]) for i in range(k)]
    length, eps = (rms_arm(pads, com), 0) if point_mass else (ca.sqrt(rho2), 1)
    arms = [((x - com[0]) / length, (y - com[1]) / length) for x, y in pads]
    candidate = mode_candidates([(normals[0, i], normals[1, i]) for i in range(k)], arms,
                                [mu[0, i] for i in range(k)], (wrench[0], wrench[1], wrench[2] / length), eps)[mode]
    conditions = ca.vertcat(*candidate.conditions)
    # shifted by the minimum, which the weights' ratio does not depend on, so exp cannot overflow
    weights = ca.exp(-SOFTMIN_SHARPNESS * (conditions - ca.mmin(conditions)))
    prefix = "point_mass_mode" if point_mass else "strong_mode"
    return ca.Function(f"{prefix}_{k}_{mode}", [points, normals, mu, com, rho2, wrench],
                       [ca.dot(weights, conditions) / ca.sum1(weights)],
                       ["points", "normals", "mu", "com", "rho2", "wrench"], ["bound"])
