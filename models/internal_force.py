"""The internal (squeezing) force a static stance needs: the least "wedging" of its contacts.

Static contact forces (Or & Rimon eq. 1): per contact ``f_i`` in R^2 (world frame)
in the friction cone of contact ``i``, with

    sum_i f_i + M g f_ext = 0,     sum_i cross(x_i - c, f_i) + M g tau_ext = 0,

written ``G f = -M g w`` with the 3 x 2k grasp matrix ``G`` (column pair ``i`` is
``(I_2; cross(x_i - c, .))``) and ``w = (f_ext, tau_ext)`` weight-relative. The
minimum-norm solution ``f* = -M g pinv(G) w`` carries no internal force; every
solution is ``f* + N z`` with ``N`` an orthonormal basis of null(G), the internal
forces of the grasping literature (forces that squeeze the body and cancel, e.g.
equal and opposite along the line joining two contacts). A stance "wedged" between
walls only stands because of them. The internal force a solution needs is
``|f - f*| = |z|`` (Euclidean norm of the stacked 2k vector) [N].

`required_internal_force` is ``min |f - f*|`` over the static solutions, a convex QP
(the Euclidean projection of ``f*`` onto the polyhedron of static solutions) solved
in the null-space coordinates ``z`` with HiGHS through `casadi.conic`; 0 when ``f*``
lies in every cone, None when no static solution exists (not weakly balanced).
`least_internal_forces` returns the minimising forces themselves.

Degenerate G (coincident contacts, a single contact): ``pinv`` is rank revealing
(relative singular-value cut 1e-10, the torque row scaled by the stance's size so
that N and N m compare), and ``w`` outside the range of G means no static solution.
The minimum-norm solution of a consistent system does not depend on that row
scaling, so neither does the answer.
"""

import math
from functools import lru_cache

import casadi
import numpy as np

from .contact import Wrench, check_contacts
from .errors import ClimbError, ModelInputError
from .geometry import finite_scalar, finite_vector

__all__ = ["least_internal_forces", "required_internal_force"]

# Relative singular-value cut of the rank-revealing pinv, and the weight-relative
# residual above which G f = -w has no solution (w not in the range of G).
_RANK_TOL = 1e-10
_RANGE_TOL = 1e-9
# Weight-relative slack under which f* counts as inside a cone (rounding is ~1e-16).
_CONE_TOL = 1e-12
# [-] weight-relative: a cone may be missed by this much, so that a stance on the boundary of its
# equilibrium region (a planned knot meets its cones to ~1e-8) still has its static solution
FEASIBILITY_TOL = 1e-7
_HIGHS_OPTIONS = {"output_flag": False, "primal_feasibility_tolerance": 1e-10,
                  "dual_feasibility_tolerance": 1e-10}


@lru_cache(maxsize=None)
def _qp_solver(rows, columns):
    """HiGHS QP ``min 1/2 z.z s.t. A z >= b`` for a dense ``rows x columns`` A, built once per shape."""
    return casadi.conic(f"internal_force_qp_{rows}x{columns}", "highs",
                        {"h": casadi.Sparsity.diag(columns), "a": casadi.Sparsity.dense(rows, columns)},
                        {"highs": dict(_HIGHS_OPTIONS), "error_on_fail": False})


def _check(contacts, com, wrench, weight):
    contacts = check_contacts(contacts)
    if len(contacts) > 3:
        raise ModelInputError(f"contacts must hold 1..3 Contact (a climbing stance), got {len(contacts)}: "
                              f"pass the contacts of one stance")
    if not isinstance(wrench, Wrench):
        raise ModelInputError(f"wrench must be a Wrench (e.g. Wrench() or Wrench.from_box_point(p, q)), "
                              f"got {type(wrench).__name__}: {wrench!r}")
    weight = finite_scalar(weight, "weight")
    if not weight > 0.0:
        raise ModelInputError(f"weight must be M g > 0 N, got {weight!r}")
    return contacts, np.array(finite_vector(com, "com")), weight


def _least_internal(contacts, com, wrench):
    """Weight-relative ``(f, f*)`` stacked 2k vectors of the QP's minimiser, or None (no static solution)."""
    k = len(contacts)
    arms = np.array([c.point for c in contacts]) - com
    size = float(np.max(np.linalg.norm(arms, axis=1)))
    size = size if size > 0.0 else 1.0
    G = np.zeros((3, 2 * k))
    A = np.zeros((3 * k, 2 * k))
    for i, (contact, (rx, ry)) in enumerate(zip(contacts, arms)):
        G[0:2, 2 * i:2 * i + 2] = np.eye(2)
        G[2, 2 * i:2 * i + 2] = (-ry / size, rx / size)
        n, t, mu = np.array(contact.normal), np.array(contact.tangent), contact.mu
        # The cone {n.f >= 0, |t.f| <= mu n.f}: unit rows; n.f >= 0 is redundant unless mu = 0.
        A[3 * i:3 * i + 3, 2 * i:2 * i + 2] = np.array([mu * n - t, mu * n + t, n]) / np.array(
            [[math.hypot(1.0, mu)], [math.hypot(1.0, mu)], [1.0]])
    b = -np.array([wrench.force[0], wrench.force[1], wrench.torque / size])
    U, s, Vt = np.linalg.svd(G)
    rank = int(np.sum(s > _RANK_TOL * s[0]))
    f_star = Vt[:rank].T @ ((U[:, :rank].T @ b) / s[:rank])
    if np.linalg.norm(G @ f_star - b) > _RANGE_TOL * max(1.0, np.linalg.norm(b)):
        return None
    slack = A @ f_star
    if np.min(slack) >= -_CONE_TOL:
        return f_star, f_star
    N = Vt[rank:].T
    if N.shape[1] == 0:
        return None
    solver = _qp_solver(*(A @ N).shape)
    for missed in (0.0, FEASIBILITY_TOL):     # exact first; a boundary stance only within the tolerance
        solution = solver(h=casadi.DM.eye(N.shape[1]), g=casadi.DM.zeros(N.shape[1]), a=casadi.DM(A @ N),
                          lba=casadi.DM(-slack - missed), uba=math.inf)
        status = solver.stats()["return_status"]
        if status != "Infeasible":
            break
    if status == "Infeasible":
        return None
    if status != "Optimal":
        raise ClimbError(f"HiGHS could not solve the internal-force QP: status {status!r}")
    return f_star + N @ np.array(solution["x"]).ravel(), f_star


def required_internal_force(contacts, com, wrench=Wrench(), weight=1.0):
    """The least internal (squeezing) force [N] any static solution of the stance needs, or None.

    ``min |f - f*|`` over contact forces ``f`` in the friction cones with
    ``G f = -weight * w`` (Or & Rimon eq. 1), ``f* = -weight * pinv(G) w`` the
    minimum-norm solution; see the module docstring. 0 when ``f*`` is in every
    cone; None when no static solution exists.

    Parameters
    ----------
    contacts : sequence of 1..3 Contact
    com : (float, float)   # [m] center of mass
    wrench : Wrench        # weight-relative external wrench at the COM (default gravity alone;
                           # ``Wrench.from_box_point(p, q)`` gravity plus a disturbance)
    weight : float         # [N] M g > 0

    Returns
    -------
    float or None
    """
    contacts, com, weight = _check(contacts, com, wrench, weight)
    result = _least_internal(contacts, com, wrench)
    if result is None:
        return None
    f, f_star = result
    return float(weight * np.linalg.norm(f - f_star))


def least_internal_forces(contacts, com, wrench=Wrench(), weight=1.0):
    """The static contact forces needing the least internal force: per contact (f_x, f_y) [N], or None.

    The minimiser ``f`` of `required_internal_force` (same arguments), world frame,
    forces of the terrain on the body; None when no static solution exists.
    """
    contacts, com, weight = _check(contacts, com, wrench, weight)
    result = _least_internal(contacts, com, wrench)
    if result is None:
        return None
    f = weight * result[0]
    return tuple((float(f[2 * i]), float(f[2 * i + 1])) for i in range(len(contacts)))
