"""Strong equilibrium of a planar rigid body at rest on 1..3 frictional point contacts.

Weak equilibrium (Or & Rimon's LP, `equilibrium.equilibrium_multipliers`) says
contact forces *exist* that hold the body. A physics engine may still pick a
different solution of the contact problem from rest: the body can fall out of a
wedge, roll about a sticking pad, or slide, although static forces exist.
*Strong* equilibrium (Pang & Trinkle 1996, "Complementarity formulations and
existence of solutions of dynamic multi-rigid-body contact problems with Coulomb
friction", Math. Programming 73; Trinkle, Pang, Sudarsky & Lo 1997, "On dynamic
multi-rigid-body contact problems with Coulomb friction", ZAMM 77) asks that
*every* solution of the acceleration-level complementarity problem from rest is
static: a = 0.

The condition, as implemented. From rest (all velocities zero, so no
centripetal terms) the body acceleration ``a = (a_x, a_y, alpha)`` gives each
contact point the acceleration ``a_lin + alpha * perp(r_i)``, ``r_i = x_i - com``,
with normal part ``c_n,i`` (along the inward normal ``n_i``) and tangential part
``c_t,i`` (along ``t_i = Contact.tangent``, the normal turned +90 degrees). With
contact forces ``f_i = f_n,i n_i + f_t,i t_i`` Newton-Euler reads

    M a_lin  = sum_i f_i + M g (w_x, w_y)
    I alpha  = sum_i cross(r_i, f_i) + M g w_tau

where ``w`` is the weight-relative `Wrench` (``Wrench.from_box_point(p, q)`` is
gravity plus a box vertex: force ``(p, -1)``, torque ``q`` about the COM). Each
solution of the complementarity problem puts every contact in exactly one mode:

    stick     c_n = 0, c_t = 0,  f_n >= 0, |f_t| <= mu f_n
    slide+    c_n = 0, c_t >= 0, f_n >= 0, f_t = -mu f_n
    slide-    c_n = 0, c_t <= 0, f_n >= 0, f_t = +mu f_n
    separate  c_n >= 0,          f_n = f_t = 0

and conversely every point of a mode's polyhedron solves the complementarity
problem (a slide mode with ``c_t = 0`` has its force on the cone boundary, which
sticking allows too). So the union of the 4^k mode polyhedra is exactly the
solution set, and

    strong  <=>  weak  and  no mode (all-stick included) admits a != 0.

All-stick with a != 0 is impossible when the stick rows pin the body (k >= 2,
non-degenerate), but a single sticking contact leaves the rotation about it free:
the body rolls about the pad. That motion is reported as the mode ``('stick',)``
with ``alpha != 0``: it is not static, so it breaks strong equilibrium. A single
contact is therefore strongly balanced only when the wrench line passes through
the contact (within ``motion_tol``) and lies inside the friction cone, i.e. a
balanced pivot. Strong equilibrium is a first-order (acceleration) notion; that
balance is unstable, which is `models.stability`'s business, not this module's.

Normalisation (why a finite set of LPs decides ``exists a != 0``). The
constraints of one mode are linear in ``z = (a, f)`` but *not* homogeneous: the
external wrench is a fixed right-hand side, so the feasible set is a polyhedron
``P``, not a cone, and a normalisation such as "sum of moving contact
accelerations >= 1" would be wrong (a frictionless block on a slope has one
solution, whose sliding acceleration g sin(theta) may be smaller than any fixed
bound). Instead, with ``Q`` the projection of ``P`` on ``a`` (a convex polyhedron):

1. Solve the feasibility LP of ``P``. Infeasible: the mode is inconsistent.
   If its solution has ``|a|_inf > motion_tol`` (dimensionless, see below), that
   is the mode's example motion.
2. Otherwise ``Q`` holds a point ``a0`` with ``|a0|_inf <= motion_tol < 1``, so it
   meets the box ``B = {|a_j| <= 1}``. For j = 1..3 and both signs solve
   ``max +-a_j over P cap (a in B)``. If some ``a1`` in ``Q`` has
   ``|a1|_inf > motion_tol``, the segment from ``a0`` to ``a1`` lies in ``Q``
   (convex) and either ends inside B or leaves it where ``|a|_inf = 1``; either
   way one of the six optima exceeds ``motion_tol``. Conversely an optimum above
   ``motion_tol`` is a motion. So the mode admits a motion iff an optimum exceeds
   ``motion_tol``: exact up to that tolerance, at most 7 LPs per mode. The box
   only keeps the LPs bounded (internal squeezing forces can make ``a``
   unbounded in sliding modes); it cannot hide a motion.

The LPs are scaled: accelerations in units of g (``alpha`` times the radius of
gyration ``rho``), forces in units of M g, moment arms divided by ``rho``; so
``motion_tol`` is a fraction of g. Only the ratio I / M matters to which modes
are consistent; M and g only scale the example accelerations and forces.

A point mass (I = 0: the lumped body without pad masses and base inertia) has no
``rho`` to scale by: lengths are then in units of ``L``, the RMS distance of the
contacts from the COM (`body_units`). Its strong equilibrium is the limit of a
body whose inertia tends to 0 (`models.contact_modes` takes that limit in closed
form). The massless equations themselves are not that limit: without a torque they
let the body turn freely, which no body with inertia does, and with one they have
no free-fall solution, where the limit spins. So the LPs of a point mass are those
of a body of inertia `POINT_MASS_INERTIA` M L^2: the limit to within the LP
tolerances, except where a mode's limit is itself within about that much of its
boundary.
"""

import itertools
import math
from dataclasses import dataclass
from functools import lru_cache

import casadi
import numpy as np

from .contact import Wrench, check_contacts
from .equilibrium import equilibrium_multipliers
from .errors import ClimbError, ModelInputError
from .geometry import finite_scalar, finite_vector
from .interval import sqrt as interval_sqrt

__all__ = ["MODES", "POINT_MASS_INERTIA", "ModeMotion", "StrongEquilibrium", "body_units", "rms_arm", "strong_equilibrium"]

MODES = ("stick", "slide+", "slide-", "separate")
POINT_MASS_INERTIA = 1e-6   # [M L^2] the inertia the LPs give a point mass (module docstring)

# HiGHS as in models/equilibrium.py (quiet, tight tolerances, plain simplex without
# presolve: fastest on these tiny dense LPs). Nearly coincident contacts make some
# mode LPs ill-conditioned and that simplex can stop with 'Unknown'; the fallbacks
# (presolve on, then interior point) decide those.
_HIGHS_OPTIONS = ({"output_flag": False, "primal_feasibility_tolerance": 1e-10,
                   "dual_feasibility_tolerance": 1e-10, "presolve": "off", "solver": "simplex"},
                  {"output_flag": False, "primal_feasibility_tolerance": 1e-10,
                   "dual_feasibility_tolerance": 1e-10, "presolve": "on", "solver": "simplex"},
                  {"output_flag": False, "primal_feasibility_tolerance": 1e-10,
                   "dual_feasibility_tolerance": 1e-10, "presolve": "on", "solver": "ipm"})


@dataclass(frozen=True)
class ModeMotion:
    """One contact-mode assignment that admits a motion from rest, with an example.

    Attributes
    ----------
    mode : tuple of str        # per contact, one of MODES
    acceleration : (float, float, float)   # (a_x, a_y) [m/s^2] of the COM, alpha [rad/s^2] (CCW +)
    forces : tuple of (float, float)       # per contact (f_n, f_t) [N] along (normal, Contact.tangent)
    """

    mode: tuple
    acceleration: tuple
    forces: tuple


@dataclass(frozen=True)
class StrongEquilibrium:
    """Result of `strong_equilibrium`.

    Attributes
    ----------
    strong : bool         # weak, and no mode admits a non-zero acceleration from rest
    weak : bool           # static contact forces exist (Or & Rimon LP)
    modes : tuple of ModeMotion   # every mode (all-stick included) admitting a != 0, in MODES order
    static_forces : tuple or None # per contact (f_n, f_t) [N] of one static solution, None if not weak
    mass, inertia, gravity : float  # [kg], [kg m^2], [m/s^2] used
    """

    strong: bool
    weak: bool
    modes: tuple
    static_forces: object
    mass: float
    inertia: float
    gravity: float

    @property
    def mode_names(self):
        """The mode tuples of `modes` alone."""
        return tuple(m.mode for m in self.modes)


def rms_arm(points, com):
    """[m] the RMS distance of ``points`` ((x, y) each) from ``com``: plain arithmetic, floats, CasADi SX or
    `models.interval.Interval`."""
    mean = sum((x - com[0]) ** 2 + (y - com[1]) ** 2 for x, y in points) / len(points)
    return casadi.sqrt(mean) if isinstance(mean, casadi.SX) else interval_sqrt(mean)


def body_units(contacts, com, radius_of_gyration):
    """``(L, eps)``: the length unit [m] of the scaled problem and the inertia ``I / (M L^2)`` in it.

    ``(rho, 1)`` for a body with inertia; for a point mass (``radius_of_gyration`` 0), the RMS distance of the
    contacts from the COM (`rms_arm`) and 0. A point mass on a contact at its own COM has no defined pivot
    (it would turn about the contact with no lever): refused.
    """
    if radius_of_gyration > 0.0:
        return radius_of_gyration, 1
    length = rms_arm([c.point for c in contacts], com)
    if not all(math.hypot(c.point[0] - com[0], c.point[1] - com[1]) > 1e-9 * max(length, 1.0) for c in contacts):
        raise ModelInputError(f"a point mass (radius of gyration 0) cannot rest on a contact at its COM {tuple(com)!r}")
    return length, 0


@lru_cache(maxsize=None)
def _solver(rows, columns, variant):
    return casadi.conic(f"strong_equilibrium_lp_{rows}x{columns}_{variant}", "highs",
                        {"a": casadi.Sparsity.dense(rows, columns)},
                        {"highs": dict(_HIGHS_OPTIONS[variant]), "error_on_fail": False})


def _lp(A, lba, uba, lbx, ubx, g):
    """min g.z s.t. lba <= A z <= uba, lbx <= z <= ubx. Returns z or None (infeasible).

    Our LPs are bounded whenever they have a non-zero objective (the acceleration box),
    so any status but Optimal / Infeasible is a numerical failure: try the next variant.
    """
    args = dict(g=casadi.DM(g), a=casadi.DM(A), lba=casadi.DM(lba), uba=casadi.DM(uba),
                lbx=casadi.DM(lbx), ubx=casadi.DM(ubx))
    statuses = []
    for variant in range(len(_HIGHS_OPTIONS)):
        solver = _solver(A.shape[0], A.shape[1], variant)
        solution = solver(**args)
        status = solver.stats()["return_status"]
        if status == "Optimal":
            return np.array(solution["x"]).ravel()
        if status == "Infeasible":
            return None
        statuses.append(status)
    raise ClimbError(f"HiGHS could not decide a strong-equilibrium LP: statuses {statuses!r}")


def _mode_problem(data, wrench, mode, eps):
    """Scaled LP data of one mode: variables z = (ax, ay, alpha*L, fn_1, ft_1, ...) / (g, g, g, Mg, Mg).

    Rows: 3 Newton-Euler equalities (mass matrix diag(1, 1, eps)), then per contact [c_n, c_t, f_t - mu f_n,
    f_t + mu f_n].
    """
    k = len(data)
    n = 3 + 2 * k
    A = np.zeros((3 + 4 * k, n))
    lba = np.full(3 + 4 * k, -math.inf)
    uba = np.full(3 + 4 * k, math.inf)
    lbx = np.full(n, -math.inf)
    ubx = np.full(n, math.inf)
    A[0:3, 0:3] = np.diag([1.0, 1.0, eps])
    lba[0:3] = uba[0:3] = wrench
    for i, ((nx, ny), (tx, ty), (rx, ry), mu) in enumerate(data):
        col = 3 + 2 * i
        # Newton-Euler: a - sum(force) = w (force rows), eps alpha*L - sum cross(r/L, f) = q/L.
        A[0, col], A[0, col + 1] = -nx, -tx
        A[1, col], A[1, col + 1] = -ny, -ty
        A[2, col], A[2, col + 1] = -(rx * ny - ry * nx), -(rx * ty - ry * tx)
        row = 3 + 4 * i
        # Contact acceleration / g: a_lin + (alpha rho) perp(r / rho).
        A[row, 0:3] = (nx, ny, -ry * nx + rx * ny)
        A[row + 1, 0:3] = (tx, ty, -ry * tx + rx * ty)
        A[row + 2, col], A[row + 2, col + 1] = -mu, 1.0
        A[row + 3, col], A[row + 3, col + 1] = mu, 1.0
        kind = mode[i]
        lbx[col] = 0.0
        if kind == "separate":
            ubx[col] = lbx[col + 1] = ubx[col + 1] = 0.0
            lba[row] = 0.0
        else:
            lba[row] = uba[row] = 0.0
            if kind == "stick":
                lba[row + 1] = uba[row + 1] = 0.0
                uba[row + 2] = 0.0
                lba[row + 3] = 0.0
            elif kind == "slide+":
                lba[row + 1] = 0.0
                lba[row + 3] = uba[row + 3] = 0.0
            else:
                uba[row + 1] = 0.0
                lba[row + 2] = uba[row + 2] = 0.0
    return A, lba, uba, lbx, ubx


def _mode_motion(data, wrench, mode, motion_tol, eps):
    """A scaled solution z of the mode with |a|_inf > motion_tol, or None (see the module docstring)."""
    A, lba, uba, lbx, ubx = _mode_problem(data, wrench, mode, eps)
    n = A.shape[1]
    z = _lp(A, lba, uba, lbx, ubx, np.zeros(n))
    if z is None:
        return None
    if np.max(np.abs(z[0:3])) > motion_tol:
        return z
    lbx, ubx = lbx.copy(), ubx.copy()
    lbx[0:3], ubx[0:3] = -1.0, 1.0
    for j in range(3):
        for sign in (1.0, -1.0):
            g = np.zeros(n)
            g[j] = -sign
            z = _lp(A, lba, uba, lbx, ubx, g)
            if z is not None and sign * z[j] > motion_tol:
                return z
    return None


def strong_equilibrium(contacts, com, wrench=Wrench(), mass=1.0, inertia=None, radius_of_gyration=None,
                       gravity=9.81, motion_tol=1e-7):
    """Strong (Pang & Trinkle) and weak (Or & Rimon) equilibrium of a body at rest on 1..3 contacts.

    See the module docstring for the condition, the four contact modes and why the
    LPs decide it exactly.

    Parameters
    ----------
    contacts : sequence of 1..3 Contact
    com : (float, float)          # [m] center of mass
    wrench : Wrench               # weight-relative external wrench at the COM (times M g): the default is
                                  # gravity, ``Wrench.from_box_point(p, q)`` gravity plus a box vertex
    mass : float                  # [kg] M > 0 (the plan's lumped body: base plus pads)
    inertia : float or None       # [kg m^2] I about the COM, >= 0 (0: a point mass, module docstring)
    radius_of_gyration : float or None   # [m] rho >= 0, I = M rho^2 (give at most one of inertia, rho);
                                  # neither: rho = RMS distance of the contacts from the COM (the pads
                                  # of the lumped body sit there)
    gravity : float               # [m/s^2] g > 0; scales the example accelerations only
    motion_tol : float            # |a|_inf / g (alpha times rho) above which a motion counts as non-zero

    Returns
    -------
    StrongEquilibrium
    """
    contacts = check_contacts(contacts)
    if len(contacts) > 3:
        raise ModelInputError(f"contacts must hold 1..3 Contact (4^k modes are enumerated), got {len(contacts)}")
    if not isinstance(wrench, Wrench):
        raise ModelInputError(f"wrench must be a Wrench, got {type(wrench).__name__}: {wrench!r}")
    cx, cy = finite_vector(com, "com")
    mass = finite_scalar(mass, "mass")
    gravity = finite_scalar(gravity, "gravity")
    motion_tol = finite_scalar(motion_tol, "motion_tol")
    for value, name in ((mass, "mass"), (gravity, "gravity"), (motion_tol, "motion_tol")):
        if not value > 0.0:
            raise ModelInputError(f"{name} must be > 0, got {value!r}")
    if inertia is not None and radius_of_gyration is not None:
        raise ModelInputError(f"give at most one of inertia ({inertia!r}) and radius_of_gyration "
                              f"({radius_of_gyration!r})")
    if inertia is not None:
        inertia = finite_scalar(inertia, "inertia")
        if not inertia >= 0.0:
            raise ModelInputError(f"inertia must be >= 0 kg m^2 (0: a point mass), got {inertia!r}")
        rho = math.sqrt(inertia / mass)
    else:
        if radius_of_gyration is not None:
            rho = finite_scalar(radius_of_gyration, "radius_of_gyration")
            if not rho >= 0.0:
                raise ModelInputError(f"radius_of_gyration must be >= 0 m (0: a point mass), got "
                                      f"{radius_of_gyration!r}")
        else:
            rho = rms_arm([c.point for c in contacts], (cx, cy))
            if not rho > 1e-9:
                raise ModelInputError("the contacts sit at the COM, so no default radius of gyration exists: "
                                      "pass inertia or radius_of_gyration")
        inertia = mass * rho * rho
    length, eps = body_units(contacts, (cx, cy), rho)
    eps = eps or POINT_MASS_INERTIA

    data = tuple((c.normal, c.tangent, ((c.point[0] - cx) / length, (c.point[1] - cy) / length), c.mu)
                 for c in contacts)
    w = np.array([wrench.force[0], wrench.force[1], wrench.torque / length])
    weight = mass * gravity

    multipliers = equilibrium_multipliers(contacts, (cx, cy), wrench)
    weak = multipliers is not None
    static = None
    if weak:
        static = []
        for i, c in enumerate(contacts):
            fx = fy = 0.0
            for edge, m in zip(c.edges, multipliers[2 * i:2 * i + 2]):
                fx, fy = fx + m * edge[0], fy + m * edge[1]
            (nx, ny), (tx, ty) = c.normal, c.tangent
            static.append((float(weight * (fx * nx + fy * ny)), float(weight * (fx * tx + fy * ty))))
        static = tuple(static)

    modes = []
    for mode in itertools.product(MODES, repeat=len(contacts)):
        z = _mode_motion(data, w, mode, motion_tol, eps)
        if z is None:
            continue
        acceleration = (gravity * z[0], gravity * z[1], gravity * z[2] / length)
        forces = tuple((weight * z[3 + 2 * i], weight * z[4 + 2 * i]) for i in range(len(contacts)))
        modes.append(ModeMotion(mode, tuple(float(v) for v in acceleration),
                                tuple((float(a), float(b)) for a, b in forces)))
    return StrongEquilibrium(strong=weak and not modes, weak=weak, modes=tuple(modes), static_forces=static,
                             mass=mass, inertia=inertia, gravity=gravity)
