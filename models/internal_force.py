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
(the Euclidean projection of ``f*`` onto the polyhedron of static solutions) in the
null-space coordinates ``z``: ``min |z|`` s.t. ``B z >= c`` with at most 9 rows and
3 columns for a climbing stance. It is solved exactly by enumerating active sets
(`_projections`): the minimiser is the least-norm point of ``{B_S z = c_S}`` for some
set ``S`` of linearly independent rows (the support of its KKT multipliers): the one
that meets every row with multipliers ``>= 0``, and the shortest that meets every row
(every feasible point is at least as long). Where
no candidate is feasible (no static solution, or rounding on a degenerate stance),
HiGHS through `casadi.conic` decides. 0 when ``f*`` lies in every cone, None when no
static solution exists (not weakly balanced). `least_internal_forces` returns the
minimising forces themselves, and `required_internal_forces` the forces of many
stances and wrenches, their projections enumerated together.

Degenerate G (coincident contacts, a single contact): ``pinv`` is rank revealing
(relative singular-value cut 1e-10, the torque row scaled by the stance's size so
that N and N m compare), and ``w`` outside the range of G means no static solution.
The minimum-norm solution of a consistent system does not depend on that row
scaling, so neither does the answer.
"""

import itertools
import math
from functools import lru_cache

import casadi
import numpy as np

from .contact import Wrench, check_contacts
from .errors import ClimbError, ModelInputError
from .geometry import finite_scalar, finite_vector

__all__ = ["least_internal_forces", "required_internal_force", "required_internal_forces"]

# Relative singular-value cut of the rank-revealing pinv, and the weight-relative
# residual above which G f = -w has no solution (w not in the range of G).
_RANK_TOL = 1e-10
_RANGE_TOL = 1e-9
# Weight-relative slack under which f* counts as inside a cone (rounding is ~1e-16).
_CONE_TOL = 1e-12
# [-] weight-relative: a cone may be missed by this much, so that a stance on the boundary of its
# equilibrium region (a planned knot meets its cones to ~1e-8) still has its static solution
FEASIBILITY_TOL = 1e-7
# [-] weight-relative: an active-set candidate counts as feasible when it misses no row by more (rounding ~1e-16)
_CANDIDATE_TOL = 1e-12
# [-] a set of rows whose Gram determinant is below this (rows of norm <= 1) is not independent
_INDEPENDENT_TOL = 1e-12
_HIGHS_OPTIONS = {"output_flag": False, "primal_feasibility_tolerance": 1e-10,
                  "dual_feasibility_tolerance": 1e-10}


@lru_cache(maxsize=None)
def _qp_solver(rows, columns):
    """HiGHS QP ``min 1/2 z.z s.t. A z >= b`` for a dense ``rows x columns`` A, built once per shape."""
    return casadi.conic(f"internal_force_qp_{rows}x{columns}", "highs",
                        {"h": casadi.Sparsity.diag(columns), "a": casadi.Sparsity.dense(rows, columns)},
                        {"highs": dict(_HIGHS_OPTIONS), "error_on_fail": False})


def _check_wrench(wrench):
    if not isinstance(wrench, Wrench):
        raise ModelInputError(f"wrench must be a Wrench (e.g. Wrench() or Wrench.from_box_point(p, q)), "
                              f"got {type(wrench).__name__}: {wrench!r}")


def _check(contacts, com, wrench, weight):
    contacts = check_contacts(contacts)
    if len(contacts) > 3:
        raise ModelInputError(f"contacts must hold 1..3 Contact (a climbing stance), got {len(contacts)}: "
                              f"pass the contacts of one stance")
    _check_wrench(wrench)
    weight = finite_scalar(weight, "weight")
    if not weight > 0.0:
        raise ModelInputError(f"weight must be M g > 0 N, got {weight!r}")
    return contacts, np.array(finite_vector(com, "com")), weight


def _grasps(stances):
    """The grasp data of stances with k contacts each (Or & Rimon eq. 1), stacked along the first axis.

    Returns ``(size (n,), G (n, 3, 2k), A (n, 3k, 2k), U, s, Vt, rank (n,))``: the torque row of G scaled by the
    stance's size, the unit cone rows A (``A f >= 0``: f in every cone) and G's SVD with its rank.
    """
    points = np.array([[c.point for c in contacts] for contacts, _ in stances], dtype=float)     # (n, k, 2)
    normals = np.array([[c.normal for c in contacts] for contacts, _ in stances], dtype=float)
    mus = np.array([[c.mu for c in contacts] for contacts, _ in stances], dtype=float)          # (n, k)
    n, k = mus.shape
    arms = points - np.array([com for _, com in stances], dtype=float)[:, None, :]
    size = np.max(np.linalg.norm(arms, axis=2), axis=1)
    size = np.where(size > 0.0, size, 1.0)
    G = np.zeros((n, 3, 2 * k))
    G[:, 0, 0::2] = G[:, 1, 1::2] = 1.0
    G[:, 2, 0::2], G[:, 2, 1::2] = -arms[:, :, 1] / size[:, None], arms[:, :, 0] / size[:, None]
    tangents = np.stack([-normals[:, :, 1], normals[:, :, 0]], axis=2)        # Contact.tangent
    # The cone {n.f >= 0, |t.f| <= mu n.f}: unit rows; n.f >= 0 is redundant unless mu = 0.
    slant = np.hypot(1.0, mus)[:, :, None]
    A = np.zeros((n, 3 * k, 2 * k))
    for i in range(k):
        mu_n = mus[:, i, None] * normals[:, i]
        A[:, 3 * i, 2 * i:2 * i + 2] = (mu_n - tangents[:, i]) / slant[:, i]
        A[:, 3 * i + 1, 2 * i:2 * i + 2] = (mu_n + tangents[:, i]) / slant[:, i]
        A[:, 3 * i + 2, 2 * i:2 * i + 2] = normals[:, i]
    U, sigma, Vt = np.linalg.svd(G)
    rank = np.sum(sigma > _RANK_TOL * sigma[:, :1], axis=1)
    return size, G, A, U, sigma, Vt, rank


def _minimum_norm(G, U, sigma, Vt, rank, b):
    """``f* = pinv(G) b`` (rank-revealing, stacked) and whether ``b`` is in the range of G (``G f = b`` solvable)."""
    kept = np.arange(sigma.shape[1]) < rank[:, None]
    inverse = np.where(kept, 1.0 / np.where(kept, sigma, 1.0), 0.0)
    coefficients = np.einsum("nij,ni->nj", U[:, :, :sigma.shape[1]], b) * inverse
    f_star = np.einsum("nj,njq->nq", coefficients, Vt[:, :sigma.shape[1]])
    residual = np.linalg.norm(np.einsum("niq,nq->ni", G, f_star) - b, axis=1)
    return f_star, residual <= _RANGE_TOL * np.maximum(1.0, np.linalg.norm(b, axis=1))


@lru_cache(maxsize=None)
def _row_sets(rows, size):
    """Every set of ``size`` of ``rows`` row indices, as an array (sets, size)."""
    return np.array(list(itertools.combinations(range(rows), size)), dtype=int).reshape(-1, size)


def _affine_projections(rows, rhs):
    """The least-norm points ``z = R^T lambda``, ``lambda = (R R^T)^-1 r``, of ``{R z = r}`` for stacks of s rows
    R (..., s, d), r (..., s): ``(z, lambda, det)`` with the determinants of the Gram matrices ``R R^T`` (~0: the
    rows are not independent, z is meaningless).

    Cramer's rule on the Gram matrix, written out for s <= 3 (elementwise over the stack: the hot path), LAPACK
    beyond.
    """
    size = rows.shape[-2]
    if size > 3:
        gram = rows @ rows.swapaxes(-1, -2)
        det = np.linalg.det(gram)
        usable = det > _INDEPENDENT_TOL
        multipliers = np.linalg.solve(np.where(usable[..., None, None], gram, np.eye(size)), rhs[..., None])[..., 0]
        return np.einsum("...id,...i->...d", rows, multipliers), multipliers, det
    r = [rows[..., i, :] for i in range(size)]
    g = [[np.einsum("...d,...d->...", r[i], r[j]) for j in range(size)] for i in range(size)]
    if size == 1:
        det = g[0][0]
        multipliers = [rhs[..., 0] / np.where(det > 0.0, det, 1.0)]
    elif size == 2:
        det = g[0][0] * g[1][1] - g[0][1] * g[1][0]
        safe = np.where(det > 0.0, det, 1.0)
        multipliers = [(g[1][1] * rhs[..., 0] - g[0][1] * rhs[..., 1]) / safe,
                       (g[0][0] * rhs[..., 1] - g[1][0] * rhs[..., 0]) / safe]
    else:
        # the adjugate of the symmetric Gram matrix, row by row
        def cofactor(i, j):
            (a, b), (c, d) = ([g[r][col] for col in range(3) if col != j] for r in range(3) if r != i)
            return (-1) ** (i + j) * (a * d - b * c)

        adj = [[cofactor(j, i) for j in range(3)] for i in range(3)]
        det = g[0][0] * adj[0][0] + g[0][1] * adj[1][0] + g[0][2] * adj[2][0]
        safe = np.where(det > 0.0, det, 1.0)
        multipliers = [(adj[i][0] * rhs[..., 0] + adj[i][1] * rhs[..., 1] + adj[i][2] * rhs[..., 2]) / safe
                       for i in range(3)]
    return sum(m[..., None] * row for m, row in zip(multipliers, r)), np.stack(multipliers, axis=-1), det


def _projections(B, c):
    """The Euclidean projections ``z`` of the origin onto ``{z : B z >= c}``, for stacks B (n, m, d), c (n, m).

    Exact active-set enumeration (module docstring), by growing size of the active set S: the least-norm
    point ``z_S = B_S^T lambda`` of ``{B_S z = c_S}`` (rows of S independent) is the projection when it meets
    every row and ``lambda >= 0`` (KKT; both to `_CANDIDATE_TOL`), which settles most stances with one or two
    rows. Where no such point exists (degenerate stances: rounding on both sides of 0), the shortest candidate
    that meets every row is the projection. Returns ``(z (n, d), found (n,))``, ``found`` False where no
    candidate is feasible.
    """
    n, m, d = B.shape
    best = np.zeros((n, d))
    best_norm = np.where(np.max(c, axis=1) <= _CANDIDATE_TOL, 0.0, math.inf)      # z = 0, no row active
    open_ = np.flatnonzero(~np.isfinite(best_norm))                              # not settled by a KKT point
    for size in range(1, min(d, m) + 1):
        if not len(open_):
            break
        sets = _row_sets(m, size)
        Bo, co = B[open_], c[open_]
        z, multipliers, det = _affine_projections(Bo[:, sets], co[:, sets])         # (o, sets, d), (o, sets, size)
        misses = np.min(z @ Bo.swapaxes(1, 2) - co[:, None, :], axis=2)          # (o, sets)
        feasible = (det > _INDEPENDENT_TOL) & (misses >= -_CANDIDATE_TOL)
        norm = np.where(feasible, np.einsum("osd,osd->os", z, z), math.inf)
        # a KKT point first (the projection itself), else the shortest feasible candidate so far
        kkt = feasible & (np.min(multipliers, axis=2) >= -_CANDIDATE_TOL)
        pick = np.argmin(np.where(kkt, norm, math.inf), axis=1)
        settled = kkt[np.arange(len(open_)), pick]
        shortest = np.where(settled, pick, np.argmin(norm, axis=1))
        candidate = norm[np.arange(len(open_)), shortest]
        better = settled | (candidate < best_norm[open_])
        best[open_[better]] = z[np.arange(len(open_)), shortest][better]
        best_norm[open_[better]] = candidate[better]
        open_ = open_[~settled]
    return best, np.isfinite(best_norm)


def _highs_projection(B, c):
    """The projection of `_projections` by HiGHS (`casadi.conic`), for one problem: z, or None if infeasible."""
    solver = _qp_solver(*B.shape)
    solution = solver(h=casadi.DM.eye(B.shape[1]), g=casadi.DM.zeros(B.shape[1]), a=casadi.DM(B),
                      lba=casadi.DM(c), uba=math.inf)
    status = solver.stats()["return_status"]
    if status == "Infeasible":
        return None
    if status != "Optimal":
        raise ClimbError(f"HiGHS could not solve the internal-force QP: status {status!r}")
    return np.array(solution["x"]).ravel()


def _projection_in_null_space(B, slack):
    """z of ``min |z|`` s.t. ``B z >= -slack`` for stacks, exact first, a boundary stance only within
    FEASIBILITY_TOL; HiGHS where the enumeration finds no feasible candidate. None entries: no static solution."""
    z, found = _projections(B, -slack)
    if not found.all():
        z[~found], found[~found] = _projections(B[~found], -slack[~found] - FEASIBILITY_TOL)
    out = list(z)
    for i in np.flatnonzero(~found):          # no static solution, or a degenerate stance: HiGHS decides
        for missed in (0.0, FEASIBILITY_TOL):
            out[i] = _highs_projection(B[i], -slack[i] - missed)
            if out[i] is not None:
                break
    return out


def _least_internal_all(stances, wrenches):
    """Weight-relative ``(f, f*)`` (stacked 2k vectors) of the QP's minimiser, or None (no static solution), for
    every (contacts, com) of ``stances`` (checked) at every wrench: ``[[(f, f*) or None per wrench] per stance]``."""
    out = [[None] * len(wrenches) for _ in stances]
    groups = {}
    for position, (contacts, _) in enumerate(stances):
        groups.setdefault(len(contacts), []).append(position)
    for positions in groups.values():
        size, G, A, U, sigma, Vt, rank = _grasps([stances[i] for i in positions])
        pending = {}                              # rank of G -> [(stance, wrench, f*, slack)]
        for v, wrench in enumerate(wrenches):
            b = -np.stack([np.full(len(size), wrench.force[0]), np.full(len(size), wrench.force[1]),
                           wrench.torque / size], axis=1)
            f_star, solvable = _minimum_norm(G, U, sigma, Vt, rank, b)
            slack = np.einsum("nij,nj->ni", A, f_star)
            inside = solvable & (np.min(slack, axis=1) >= -_CONE_TOL)      # f* in every cone: no squeeze
            for j in np.flatnonzero(inside):
                out[positions[j]][v] = (f_star[j], f_star[j])
            for j in np.flatnonzero(solvable & ~inside & (rank < G.shape[2])):
                pending.setdefault(int(rank[j]), []).append((j, v, f_star[j], slack[j]))
        for r, group in pending.items():
            N = Vt[[j for j, _, _, _ in group], r:].swapaxes(1, 2)     # (problems, 2k, 2k - r): null(G)
            B = A[[j for j, _, _, _ in group]] @ N                       # the cone rows in the coordinates z
            zs = _projection_in_null_space(B, np.array([slack for _, _, _, slack in group]))
            for (j, v, f_star, _), N_j, z in zip(group, N, zs):
                if z is not None:
                    out[positions[j]][v] = (f_star + N_j @ z, f_star)
    return out


def _least_internal(contacts, com, wrench):
    """Weight-relative ``(f, f*)`` stacked 2k vectors of the QP's minimiser, or None (no static solution)."""
    return _least_internal_all([(contacts, com)], [wrench])[0][0]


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


def required_internal_forces(stances, wrenches, weight=1.0):
    """`required_internal_force` of every stance at every wrench: ``[[force [N] or None per wrench] per stance]``.

    ``stances``: sequence of (contacts, com); ``wrenches``: sequence of Wrench. The grasp matrix is decomposed
    once per stance and the QPs of all pairs are enumerated together (`_projections`).
    """
    for wrench in wrenches:
        _check_wrench(wrench)
    checked = [_check(contacts, com, Wrench(), weight) for contacts, com in stances]
    results = _least_internal_all([(contacts, com) for contacts, com, _ in checked], list(wrenches))
    weight = finite_scalar(weight, "weight")
    return [[None if r is None else float(weight * np.linalg.norm(r[0] - r[1])) for r in row] for row in results]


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
