"""Frictional equilibrium regions of the center of mass (Or & Rimon, Sec. II-III).

- `feasible_region`: Theorem 1, eqs. (2)-(4). The region R(w) of center-of-mass
  positions at which k frictional contacts can hold the wrench w is a strip
  parallel to f_ext; its two sides come from two linear programs over the
  cone-edge multipliers, solved with HiGHS through `casadi.conic`.
- `pairwise_region`: the second, independent route, Prop. II.1 (the hull of the
  pairwise strips) in closed form, with the three-contact rays the proposition
  misses (see its docstring).
- `robust_region`: Theorem 2. The robust region R(W) of a disturbance box W is
  the intersection of the four vertex strips, a parallelogram in general.
- `equilibrium_residual_function`: the symbolic (CasADi SX) twin of eq. (1) for
  the planner; `equilibrium_multipliers` solves eq. (1) at a given COM (for
  verification), and `in_equilibrium` says whether it has a solution, from the
  closed-form strip where that is clear.

Sign conventions (DESIGN.md): ``cross(a, b) = a_x b_y - a_y b_x``; torques are
counter-clockwise positive; the paper's ``x^T J^T f`` is our ``cross(x, f)``, so
``tau(x) = cross(x, f_ext) + tau_ext`` (eq. 2) reads the same. The box is in our
weight-relative (p, q), whose signs are opposite to the paper's (Sec. III-A).
"""

import math
from dataclasses import dataclass
from functools import lru_cache

import casadi
import numpy as np

from .contact import Wrench, WrenchBox, check_contacts
from .errors import ClimbError, ModelInputError
from .geometry import finite_scalar

__all__ = ["RobustRegion", "Strip", "UnboundedRegionError", "equilibrium_multipliers",
           "equilibrium_residual_function", "feasible_region", "feasible_regions", "in_equilibrium", "pairwise_region",
           "robust_region"]

# Relative tolerance of the closed form's sign tests (cone membership, alpha >= 0,
# ray slopes). The LP uses 1e-10 feasibility tolerances; this one is tighter so the
# closed form only differs from the LP on stances that are degenerate to ~1e-12.
_EPS = 1e-12
# Relative tolerance under which a recession ray's torque slope counts as zero
# (a pure force with concurrent lines): rounding of the slope is ~1e-16 * scale.
_SLOPE_EPS = 1e-9
# HiGHS options: quiet, feasibility tolerances tight enough that the LP's tau
# bounds agree with the closed form to ~1e-12 on well-conditioned stances; no
# presolve and plain simplex, which is ~1.5x faster on these 2-row problems.
# [m] `in_equilibrium` asks the LP when the COM is within this of a side of its closed-form strip: the LP's
# feasibility tolerance (1e-10, weight-relative, on rows HiGHS may scale by the coordinates) stays far below it,
# and the closed form rounds to ~1e-14 m, so outside the band both say the same. Planned knots keep the COM
# centimetres inside their strips (the force margin), so the LP is rarely asked.
DECISION_BAND = 1e-6
_HIGHS_OPTIONS = {"output_flag": False, "primal_feasibility_tolerance": 1e-10,
                  "dual_feasibility_tolerance": 1e-10, "presolve": "off", "solver": "simplex"}


class UnboundedRegionError(ClimbError, ValueError):
    """A region without a finite polygon was asked for its vertices (use ``clip`` instead)."""


# ---------------------------------------------------------------- input checks

def _check_type(value, kind, name):
    if not isinstance(value, kind):
        raise ModelInputError(f"{name} must be a {kind.__name__}, got {type(value).__name__}: {value!r}")
    return value


def _as_points(points, name="points"):
    """``points`` as a float array of shape (2,) or (N, 2), or raise naming it."""
    try:
        array = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise ModelInputError(f"{name} must be a 2-vector or an (N, 2) array of numbers, got {points!r}") from None
    if array.shape == (2,) or (array.ndim == 2 and array.shape[1] == 2):
        return array
    raise ModelInputError(f"{name} must be a 2-vector or an (N, 2) array, got shape {array.shape}")


# ---------------------------------------------------------------------- Strip

@dataclass(frozen=True)
class Strip:
    """The feasible equilibrium region R(w) of Theorem 1, eq. (3): ``{x : tau_min <= tau(x) <= tau_max}``.

    ``tau(x) = cross(x, f_ext) + tau_ext`` [N m]. A side is ``-inf``/``+inf`` when
    the LP (4) is unbounded; ``tau_min == tau_max`` is a line. The empty region is
    stored as ``tau_min = +inf, tau_max = -inf`` (any ``tau_min > tau_max`` given
    is normalised to it), so every comparison-based test is False for it.

    Attributes
    ----------
    wrench : Wrench     # the external wrench w = (f_ext, tau_ext) at the COM
    tau_min : float     # [N m] lower end of tau(x)
    tau_max : float     # [N m] upper end of tau(x)
    """

    wrench: Wrench
    tau_min: float
    tau_max: float

    def __post_init__(self):
        _check_type(self.wrench, Wrench, "Strip.wrench")
        lo = finite_scalar(self.tau_min, "Strip.tau_min", allow_inf=True)
        hi = finite_scalar(self.tau_max, "Strip.tau_max", allow_inf=True)
        if lo > hi:
            lo, hi = math.inf, -math.inf
        object.__setattr__(self, "tau_min", lo)
        object.__setattr__(self, "tau_max", hi)

    @classmethod
    def empty(cls, wrench):
        """The empty region of ``wrench`` (no contact forces can hold it)."""
        return cls(wrench, math.inf, -math.inf)

    @property
    def is_empty(self):
        return self.tau_min > self.tau_max

    @property
    def is_bounded(self):
        """True when both sides are finite (a strip of finite width, possibly a line; also when empty)."""
        return self.is_empty or (math.isfinite(self.tau_min) and math.isfinite(self.tau_max))

    @property
    def direction(self):
        """Unit vector along f_ext: the strip's sides are parallel to it."""
        fx, fy = self.wrench.force
        norm = math.hypot(fx, fy)
        return (fx / norm, fy / norm)

    @property
    def normal(self):
        """Unit vector ``a`` with ``tau(x) = |f_ext| a.x + tau_ext`` (f_ext turned -90 degrees)."""
        dx, dy = self.direction
        return (dy, -dx)

    @property
    def width(self):
        """[m] distance between the two sides (inf when unbounded, -inf when empty)."""
        return (self.tau_max - self.tau_min) / math.hypot(*self.wrench.force)

    def interval(self):
        """The strip as ``lo <= a.x <= hi`` with ``a = self.normal``: returns (lo, hi) [m]."""
        norm = math.hypot(*self.wrench.force)
        tau_ext = self.wrench.torque
        if self.is_empty:
            return (math.inf, -math.inf)
        return ((self.tau_min - tau_ext) / norm, (self.tau_max - tau_ext) / norm)

    def torque(self, points):
        """tau(x) = cross(x, f_ext) + tau_ext [N m] at a point or at each row of an (N, 2) array."""
        array = _as_points(points)
        fx, fy = self.wrench.force
        value = array @ np.array([fy, -fx]) + self.wrench.torque
        return float(value) if array.ndim == 1 else value

    def contains(self, points, tol=1e-9):
        """Whether a point, or each row of an (N, 2) array, is in the strip (within ``tol`` [m])."""
        array = _as_points(points)
        if self.is_empty:
            return False if array.ndim == 1 else np.zeros(len(array), dtype=bool)
        fx, fy = self.wrench.force
        slack = tol * math.hypot(fx, fy)
        # One mat-vec and at most two comparisons: ~1e8 points/s, no Python loop.
        value = array @ np.array([fy, -fx])
        lo = self.tau_min - self.wrench.torque - slack
        hi = self.tau_max - self.wrench.torque + slack
        if math.isfinite(lo) and math.isfinite(hi):
            inside = (value >= lo) & (value <= hi)
        elif math.isfinite(lo):
            inside = value >= lo
        elif math.isfinite(hi):
            inside = value <= hi
        else:
            inside = np.isfinite(value)
        return bool(inside) if array.ndim == 1 else inside

    def margin(self, points):
        """[m] signed distance to the nearer side, positive inside (inf for the plane, -inf if empty)."""
        array = _as_points(points)
        if self.is_empty:
            value = np.full(array.shape[:-1], -math.inf)
        else:
            lo, hi = self.interval()
            s = array @ np.array(self.normal)
            value = np.minimum(s - lo, hi - s)
        return float(value) if array.ndim == 1 else value

    @property
    def x_interval(self):
        """(lo, hi) [m] of the COM abscissa for a vertical force; ``(inf, -inf)`` when empty.

        Raises `ModelInputError` naming the wrench if f_ext is not vertical.
        """
        fx, fy = self.wrench.force
        if abs(fx) > 1e-12 * abs(fy):
            raise ModelInputError(
                f"Strip.x_interval needs a vertical force, but wrench {self.wrench} has f_x = {fx:g}; "
                f"use Strip.interval() or Strip.clip() for a tilted strip")
        if self.is_empty:
            return (math.inf, -math.inf)
        # tau(x) = x_x f_y + tau_ext: dividing by f_y < 0 swaps the ends.
        ends = sorted(((self.tau_min - self.wrench.torque) / fy, (self.tau_max - self.wrench.torque) / fy))
        return (ends[0], ends[1])

    def halfplanes(self):
        """The finite sides as ``A x <= b`` (unit rows of A); (0, 2) and (0,) for the plane."""
        lo, hi = self.interval()
        a = np.array(self.normal)
        rows, rhs = [], []
        if math.isfinite(hi):
            rows.append(a), rhs.append(hi)
        if math.isfinite(lo):
            rows.append(-a), rhs.append(-lo)
        return np.array(rows, dtype=float).reshape(-1, 2), np.array(rhs, dtype=float)

    def clip(self, xmin, xmax, ymin, ymax):
        """CCW (n, 2) polygon of the strip inside the box (for drawing); (0, 2) when they miss."""
        if self.is_empty:
            return np.zeros((0, 2))
        return clip_halfplanes(*self.halfplanes(), xmin, xmax, ymin, ymax)


def _strip(wrench, tau_min, tau_max):
    """A Strip from trusted values (no re-validation: the closed form's hot path)."""
    strip = object.__new__(Strip)
    object.__setattr__(strip, "wrench", wrench)
    object.__setattr__(strip, "tau_min", float(tau_min))
    object.__setattr__(strip, "tau_max", float(tau_max))
    return strip


# ----------------------------------------------------------------- polygons

def clip_halfplanes(A, b, xmin, xmax, ymin, ymax):
    """The box clipped by the half-planes ``A x <= b`` (Sutherland-Hodgman), a CCW (n, 2) array; for drawing."""
    xmin, xmax, ymin, ymax = (finite_scalar(v, n) for v, n in
                              ((xmin, "xmin"), (xmax, "xmax"), (ymin, "ymin"), (ymax, "ymax")))
    if not (xmin < xmax and ymin < ymax):
        raise ModelInputError(f"clip box must have xmin < xmax and ymin < ymax, got ({xmin}, {xmax}, {ymin}, {ymax})")
    polygon = [(xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax)]
    scale = max(abs(xmin), abs(xmax), abs(ymin), abs(ymax), 1.0)
    for (ax, ay), bound in zip(np.asarray(A, float), np.asarray(b, float)):
        # A tolerance keeps line regions (two opposite half-planes on one line) as segments.
        tol = 1e-12 * (scale + abs(bound))
        result = []
        for i, p in enumerate(polygon):
            q = polygon[(i + 1) % len(polygon)]
            dp = ax * p[0] + ay * p[1] - bound
            dq = ax * q[0] + ay * q[1] - bound
            if dp <= tol:
                result.append(p)
            if (dp < -tol < tol < dq) or (dq < -tol < tol < dp):
                t = dp / (dp - dq)
                result.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
        polygon = result
        if not polygon:
            return np.zeros((0, 2))
    return _dedupe(np.array(polygon, dtype=float), 1e-12 * scale)


def _dedupe(points, tol):
    """Drop consecutive (cyclic) near-duplicates of a polygon's vertex list."""
    kept = []
    for p in points:
        if not kept or np.max(np.abs(p - kept[-1])) > tol:
            kept.append(p)
    while len(kept) > 1 and np.max(np.abs(kept[0] - kept[-1])) <= tol:
        kept.pop()
    return np.array(kept, dtype=float).reshape(-1, 2)


def _ccw(points, tol):
    """Unique points sorted counter-clockwise about their centroid."""
    unique = []
    for p in points:
        if all(np.max(np.abs(p - u)) > tol for u in unique):
            unique.append(p)
    array = np.array(unique, dtype=float).reshape(-1, 2)
    if len(array) > 2:
        centre = array.mean(axis=0)
        array = array[np.argsort(np.arctan2(array[:, 1] - centre[1], array[:, 0] - centre[0]))]
    return array


# ------------------------------------------------------------ LP (Theorem 1)

def _edge_data(contacts):
    """G_f (2 x 2k, cone edges ccw, cw per contact) and t (2k,): tau = t . f, t_j = -cross(x_i, C_j)."""
    columns, torques = [], []
    for contact in contacts:
        px, py = contact.point
        for ex, ey in contact.edges:
            columns.append((ex, ey))
            torques.append(-(px * ey - py * ex))
    return np.array(columns, dtype=float).T, np.array(torques, dtype=float)


@lru_cache(maxsize=None)
def _lp_solver(rows, columns):
    """HiGHS LP for a dense ``rows x columns`` constraint matrix, built once per structure."""
    return casadi.conic(f"equilibrium_lp_{rows}x{columns}", "highs",
                        {"a": casadi.Sparsity.dense(rows, columns)},
                        {"highs": dict(_HIGHS_OPTIONS), "error_on_fail": False})


def _solve_lp(A, b, g):
    """min g.f s.t. A f = b, f >= 0. Returns (kind, cost, f); kind is 'optimal', 'unbounded' or 'infeasible'."""
    solver = _lp_solver(*A.shape)
    # casadi.DM once (callers may pass DMs to share them between the min and max LPs).
    A, b, g = casadi.DM(A), casadi.DM(b), casadi.DM(g)
    solution = solver(g=g, a=A, lba=b, uba=b, lbx=0.0, ubx=math.inf)
    status = solver.stats()["return_status"]
    if status == "Optimal":
        return "optimal", float(solution["cost"]), np.array(solution["x"]).ravel()
    if status == "Infeasible":
        return "infeasible", math.nan, None
    if status != "Unbounded":
        # 'Primal infeasible or unbounded' and the like: a zero objective decides feasibility.
        solver(g=casadi.DM.zeros(g.shape), a=A, lba=b, uba=b, lbx=0.0, ubx=math.inf)
        check = solver.stats()["return_status"]
        if check == "Infeasible":
            return "infeasible", math.nan, None
        if check != "Optimal":
            raise ClimbError(f"HiGHS could not decide the equilibrium LP: status {status!r}, then {check!r}")
    return "unbounded", math.nan, None


def _tau_extreme(contacts, wrench, sense):
    """One LP of eq. (4): ``sense`` +1 for tau_min, -1 for tau_max. Returns (kind, tau, multipliers)."""
    G, t = _edge_data(contacts)
    kind, cost, f = _solve_lp(G, -np.array(wrench.force), sense * t)
    return kind, (sense * cost if kind == "optimal" else math.nan), f


def feasible_region(contacts, wrench=Wrench()):
    """The feasible equilibrium region R(w) by linear programming (Or & Rimon Theorem 1, eqs. 2-4).

    ``tau_min`` / ``tau_max`` are the min / max of ``-sum_i cross(x_i, f_i)`` over
    cone-edge multipliers ``>= 0`` with ``sum_i f_i = -f_ext``; an unbounded LP
    gives an infinite side, an infeasible one the empty strip.

    Parameters
    ----------
    contacts : sequence of Contact
    wrench : Wrench      # external wrench at the COM (default: unit weight, no torque)

    Returns
    -------
    Strip
    """
    contacts = check_contacts(contacts)
    wrench = _check_type(wrench, Wrench, "wrench")
    G, t = _edge_data(contacts)
    G, b = casadi.DM(G), casadi.DM(-np.array(wrench.force))
    kind, low, _ = _solve_lp(G, b, t)
    if kind == "infeasible":
        return Strip.empty(wrench)
    kind_high, high, _ = _solve_lp(G, b, -t)
    if kind_high == "infeasible":   # cannot happen after a feasible min, but never trust it silently
        raise ClimbError("equilibrium LP: the max problem is infeasible although the min problem was not")
    low = -math.inf if kind == "unbounded" else low
    high = math.inf if kind_high == "unbounded" else -high
    return _lp_strip(wrench, low, high)


def _lp_strip(wrench, low, high):
    """The Strip of the LPs' optima ``low = tau_min``, ``high = tau_max`` of a feasible problem."""
    if low > high:
        # Both LPs share one feasible set, so min <= max: a line region (one contact, or
        # frictionless pairs) comes back with its ends swapped by an ulp. Strip would read
        # that as empty; keep it as the line it is.
        if low - high > 1e-9 * (1.0 + abs(low) + abs(high)):
            raise ClimbError(f"equilibrium LP: tau_min = {low!r} > tau_max = {high!r} on a feasible problem")
        low = high = 0.5 * (low + high)
    return Strip(wrench, low, high)


@lru_cache(maxsize=8)
def _block_lp_solver(widths):
    """HiGHS LP whose constraint matrix is block diagonal with dense 2 x w blocks, ``widths`` = (w, ...)."""
    rows = np.repeat(np.arange(2 * len(widths)), np.repeat(widths, 2))
    starts = np.concatenate([[0], np.cumsum(widths)[:-1]])
    cols = np.concatenate([np.tile(np.arange(start, start + w), 2) for start, w in zip(starts, widths)])
    pattern = casadi.Sparsity.triplet(2 * len(widths), int(sum(widths)), rows.tolist(), cols.tolist())
    return casadi.conic(f"equilibrium_lps_{len(widths)}", "highs", {"a": pattern},
                        {"highs": dict(_HIGHS_OPTIONS), "error_on_fail": False})


def feasible_regions(problems):
    """`feasible_region` of every ``(contacts, wrench)`` of ``problems``, the Strips in order, by one HiGHS call.

    The LPs (4) of all of them, min and max, are the blocks of one block-diagonal LP: the blocks share no
    variable and the objective is their sum, so its optimum is every block's own optimum (the tau of each is
    its objective part). When that LP has no optimum (some block infeasible or unbounded), each problem is
    solved alone by `feasible_region`.
    """
    problems = [(check_contacts(contacts), _check_type(wrench, Wrench, "wrench")) for contacts, wrench in problems]
    if not problems:
        return []
    data = [_edge_data(contacts) for contacts, _ in problems]
    widths = tuple(G.shape[1] for G, _ in data for _ in (1, -1))
    # constraint values row by row (each block's two rows), objective and right-hand side block by block
    values = np.concatenate([G.ravel() for G, _ in data for _ in (1, -1)])
    g = np.concatenate([sense * t for _, t in data for sense in (1.0, -1.0)])
    b = np.concatenate([-np.array(wrench.force) for _, wrench in problems for _ in (1, -1)])
    solver = _block_lp_solver(widths)
    a = casadi.DM(solver.sparsity_in("a"), _row_major_nonzeros(values, widths))
    solution = solver(g=casadi.DM(g), a=a, lba=casadi.DM(b), uba=casadi.DM(b), lbx=0.0, ubx=math.inf)
    if solver.stats()["return_status"] != "Optimal":
        return [feasible_region(contacts, wrench) for contacts, wrench in problems]
    parts = np.add.reduceat(g * np.array(solution["x"]).ravel(), np.concatenate([[0], np.cumsum(widths)[:-1]]))
    return [_lp_strip(wrench, float(parts[2 * i]), -float(parts[2 * i + 1])) for i, (_, wrench) in enumerate(problems)]


def _row_major_nonzeros(values, widths):
    """The nonzeros of the block-diagonal matrix of `_block_lp_solver` in CasADi's column-major order, from the
    blocks' values given row by row (block after block)."""
    out, start = [], 0
    for w in widths:
        block = values[start:start + 2 * w].reshape(2, w)
        out.append(block.T.ravel())          # column by column: (row 0, row 1) of each column
        start += 2 * w
    return np.concatenate(out)


def equilibrium_multipliers(contacts, com, wrench=Wrench()):
    """Cone-edge multipliers holding ``wrench`` with the COM at ``com`` (eq. 1), or None if none exist.

    Of all solutions, the one of least total multiplier (a deterministic choice).
    Ordered ccw-edge, cw-edge per contact, as `equilibrium_residual_function` expects.
    """
    contacts = check_contacts(contacts)
    wrench = _check_type(wrench, Wrench, "wrench")
    com = _as_points(com, "com")
    if com.shape != (2,) or not np.all(np.isfinite(com)):
        raise ModelInputError(f"com must be one finite 2-vector [m], got {com.tolist()!r}")
    cx, cy = float(com[0]), float(com[1])
    G, t = _edge_data(contacts)
    fx, fy = wrench.force
    A = np.vstack([G, t])
    b = np.array([-fx, -fy, cx * fy - cy * fx + wrench.torque])
    kind, _, f = _solve_lp(A, b, np.ones(A.shape[1]))
    return f if kind == "optimal" else None


def in_equilibrium(contacts, com, wrench=Wrench(), strip=None):
    """Whether forces in the friction cones hold ``wrench`` with the COM at ``com`` (eq. 1): the answer of
    ``equilibrium_multipliers(contacts, com, wrench) is not None``, without its LP where the closed form is clear.

    Eq. (1) has a solution iff ``tau(com)`` lies in ``[tau_min, tau_max]`` of R(w) (Theorem 1). The closed-form
    strip (`pairwise_region`, or ``strip``, R(wrench) of these contacts, when the caller has it) decides where the
    COM is more than `DECISION_BAND` inside or outside it; the LP decides within the band, and wherever the
    closed form finds the region empty (a degenerate cone may hide a line region within rounding).
    """
    if strip is None:
        strip = pairwise_region(contacts, wrench)
    if not strip.is_empty:
        margin = strip.margin(com)
        if margin > DECISION_BAND:
            return True
        if margin < -DECISION_BAND:
            return False
    return equilibrium_multipliers(contacts, com, wrench) is not None


# ------------------------------------------------ closed form (Prop. II.1)

def _in_cone(gx, gy, contact_data, scale):
    """Whether (gx, gy) lies in the friction cone (edges and normal in ``contact_data``)."""
    (ux, uy, _), (wx, wy, _) = contact_data[2]
    nx, ny = contact_data[3]
    tol = _EPS * scale
    # Between the cw edge and the ccw edge (turning ccw), on the normal's side:
    # the last test rejects -n when mu = 0 (both edges equal n).
    return (wx * gy - wy * gx >= -tol) and (gx * uy - gy * ux >= -tol) and (gx * nx + gy * ny > tol)


def pairwise_region(contacts, wrench=Wrench()):
    """R(w) in closed form: the hull of the pairwise strips (Prop. II.1) plus three-contact rays.

    Derivation. The LP (4) has two equality rows ``G_f f = -f_ext`` over the
    multipliers ``f >= 0``. A bounded optimum is attained at a basic solution,
    which has at most two non-zero multipliers, hence touches at most two
    contacts: for a pair (i, j), ``f_i`` ranges over the polygon
    ``P = C_i cap (-f_ext - C_j)``, tau is affine in ``f_i``
    (``tau = -cross(x_i - x_j, f_i) + cross(x_j, f_ext)``), so its extremes sit at
    vertices of P: the apex ``f_i = 0`` (if ``-f_ext in C_j``), the apex
    ``f_i = -f_ext`` (if ``-f_ext in C_i``; these two are the single-contact lines
    R_jj, R_ii through x_j, x_i), and the edge-ray intersections
    ``a C_i^e + b C_j^e' = -f_ext`` with ``a, b >= 0`` (2x2 Cramer).

    A side is infinite iff the problem is feasible and an extreme ray ``r`` of the
    recession cone ``{r >= 0 : G_f r = 0}`` has a non-zero torque slope
    ``-sum cross(x_i, f_i(r))`` (a pure couple). Such rays have at most 3 non-zero
    multipliers (rank 2 plus one): two contacts pushing against each other
    (an edge of C_i inside -C_j, or vice versa), or three edges of three contacts
    that positively span the plane, with weights ``(cross(b, c), cross(c, a),
    cross(a, b))``. Prop. II.1 as stated misses both kinds whenever the
    contacts carrying the ray are not themselves a feasible pair, e.g. three
    frictionless contacts with positively spanning, non-concurrent normal lines
    (every pair's strip is a line, the region is a half-plane), or two opposed
    contacts plus a third that carries the weight. They are added here, applied
    only when some pair (or single contact) is feasible.

    Scalar Python on purpose (numpy's per-call cost dominates for 2-vectors): ~30 us for k = 3.

    Returns
    -------
    Strip    # equal to `feasible_region` (tested on random stances)
    """
    contacts = check_contacts(contacts)
    wrench = _check_type(wrench, Wrench, "wrench")
    fx, fy = wrench.force
    gx, gy = -fx, -fy
    gnorm = math.hypot(gx, gy)
    data = []
    low, high = math.inf, -math.inf
    feasible = False
    tol = _EPS * gnorm
    sx = sy = 0.0
    for contact in contacts:
        px, py = contact.point
        nx, ny = contact.normal
        mu = contact.mu
        scale = 1.0 / math.sqrt(1.0 + mu * mu)   # Contact.edges, inlined: this loop is the hot path
        ux, uy = (nx - mu * ny) * scale, (ny + mu * nx) * scale
        wx, wy = (nx + mu * ny) * scale, (ny - mu * nx) * scale
        sx, sy = sx + nx, sy + ny
        # Each edge carries its torque coefficient -cross(x_i, C): tau = sum(multiplier * coefficient).
        data.append((px, py, ((ux, uy, py * ux - px * uy), (wx, wy, py * wx - px * wy)), (nx, ny)))
        # R_ii: f_i = -f_ext alone (the test of _in_cone, inlined).
        if wx * gy - wy * gx >= -tol and gx * uy - gy * ux >= -tol and gx * nx + gy * ny > tol:
            feasible = True
            value = px * fy - py * fx
            low, high = min(low, value), max(high, value)
    k = len(data)
    # Recession rays need edges that positively span a line or the plane; when all
    # cone edges lie in an open half-plane (every upright stance) there are none.
    # Cheap test first (all edges on the side of the summed normal), exact one after.
    if all(e[0] * sx + e[1] * sy > 1e-9 for d in data for e in d[2]):
        rays = False
    else:
        angles = sorted(math.atan2(e[1], e[0]) for d in data for e in d[2])
        gap = max([b - a for a, b in zip(angles, angles[1:])] + [angles[0] + 2.0 * math.pi - angles[-1]])
        rays = gap <= math.pi + 1e-9
    down = up = not rays            # a recession ray lowers / raises tau without bound

    for i in range(k):
        di = data[i]
        xi, yi, edges_i = di[0], di[1], di[2]
        for j in range(i + 1, k):
            dj = data[j]
            xj, yj, edges_j = dj[0], dj[1], dj[2]
            for ax, ay, ta in edges_i:       # vertices of P: edge-ray intersections
                for bx, by, tb in edges_j:
                    den = ax * by - ay * bx
                    if abs(den) <= _EPS:
                        continue              # parallel edges: their vertices are the apexes
                    na, nb = gx * by - gy * bx, ax * gy - ay * gx
                    if den < 0:
                        den, na, nb = -den, -na, -nb
                    if na >= -_EPS * gnorm and nb >= -_EPS * gnorm:
                        feasible = True
                        value = (max(na, 0.0) * ta + max(nb, 0.0) * tb) / den
                        low, high = min(low, value), max(high, value)
            if down and up:
                continue
            dxij, dyij = xi - xj, yi - yj
            for ax, ay, ta in edges_i:       # rays of C_i cap -C_j: f_i = +C, f_j = -C
                if _in_cone(-ax, -ay, dj, 1.0):
                    slope = -(dxij * ay - dyij * ax)
                    if abs(slope) > _SLOPE_EPS * (abs(dxij) + abs(dyij)):
                        down, up = down or slope < 0, up or slope > 0
            for bx, by, tb in edges_j:       # rays of C_j cap -C_i: f_j = +C, f_i = -C
                if _in_cone(-bx, -by, di, 1.0):
                    slope = dxij * by - dyij * bx
                    if abs(slope) > _SLOPE_EPS * (abs(dxij) + abs(dyij)):
                        down, up = down or slope < 0, up or slope > 0

    if not feasible:
        return Strip.empty(wrench)
    if not rays:
        return _strip(wrench, low, high)

    if not (down and up) and k >= 3:       # three-contact couples (the gap in Prop. II.1)
        for i in range(k):
            edges_i = data[i][2]
            for j in range(i + 1, k):
                edges_j = data[j][2]
                for l in range(j + 1, k):
                    edges_l = data[l][2]
                    for ax, ay, ta in edges_i:
                        for bx, by, tb in edges_j:
                            wc = ax * by - ay * bx
                            for cx, cy, tc in edges_l:
                                wa = bx * cy - by * cx
                                wb = cx * ay - cy * ax
                                if wa > _EPS and wb > _EPS and wc > _EPS:
                                    sign = 1.0
                                elif wa < -_EPS and wb < -_EPS and wc < -_EPS:
                                    sign = -1.0
                                else:
                                    continue
                                # wa a + wb b + wc c = 0: the multipliers of a pure couple.
                                slope = sign * (wa * ta + wb * tb + wc * tc)
                                if abs(slope) > _SLOPE_EPS * (abs(wa * ta) + abs(wb * tb) + abs(wc * tc)):
                                    down, up = down or slope < 0, up or slope > 0

    return _strip(wrench, -math.inf if down else low, math.inf if up else high)


# -------------------------------------------------------- Theorem 2: robust

class RobustRegion:
    """The robust equilibrium region R(W) of Or & Rimon Theorem 2: the intersection of vertex strips.

    Strips of one force direction intersect into one interval ``lo <= a.x <= hi``
    (``a`` unit); two directions give a parallelogram (possibly unbounded, a
    segment or a point), one direction a strip. Read-only.

    Attributes
    ----------
    box : WrenchBox or None
    strips : tuple of Strip       # the vertex strips, in ``box.vertices()`` order
    A, b : arrays (m, 2), (m,)    # the finite sides as A x <= b, unit rows [m]
    is_empty, is_bounded : bool
    """

    def __init__(self, strips, box=None):
        strips = tuple(strips)
        if not strips:
            raise ModelInputError("strips must hold at least one Strip, got none")
        for i, strip in enumerate(strips):
            _check_type(strip, Strip, f"strips[{i}]")
        if box is not None:
            _check_type(box, WrenchBox, "box")
        self.box, self.strips = box, strips
        groups = []                   # [normal (ax, ay), lo, hi] per force direction
        for strip in strips:
            a = strip.normal
            lo, hi = strip.interval()
            for group in groups:
                (gx, gy) = group[0]
                if abs(gx * a[1] - gy * a[0]) <= 1e-12:
                    if gx * a[0] + gy * a[1] < 0:     # opposite force: a.x in [lo, hi] <=> -a.x in [-hi, -lo]
                        lo, hi = -hi, -lo
                    group[1], group[2] = max(group[1], lo), min(group[2], hi)
                    break
            else:
                groups.append([a, lo, hi])
        if len(groups) > 2:
            raise ModelInputError(
                f"strips must have at most two force directions (Theorem 2's box has two), got {len(groups)}")
        empty = False
        for group in groups:
            lo, hi = group[1], group[2]
            if lo > hi:
                # Rounding can split a line region (lo == hi) by ~1e-15: keep it as a line.
                if math.isfinite(lo) and math.isfinite(hi) and lo - hi <= 1e-12 * (1.0 + abs(lo) + abs(hi)):
                    group[1] = group[2] = 0.5 * (lo + hi)
                else:
                    empty = True
        self._groups = [(np.array(a, dtype=float), lo, hi) for a, lo, hi in groups]
        self.is_empty = empty
        rows, rhs = [], []
        for a, lo, hi in self._groups:
            if math.isfinite(hi):
                rows.append(a), rhs.append(hi)
            if math.isfinite(lo):
                rows.append(-a), rhs.append(-lo)
        self.A = np.array(rows, dtype=float).reshape(-1, 2)
        self.b = np.array(rhs, dtype=float)
        self.A.flags.writeable = self.b.flags.writeable = False
        self.is_bounded = empty or (len(self._groups) == 2 and len(rows) == 4)
        self._corners = np.zeros((0, 2)) if empty else self._feasible_corners()

    def _feasible_corners(self):
        """Intersections of pairs of side lines that satisfy every side (vertices, also when unbounded)."""
        corners = []
        for i in range(len(self.A)):
            for j in range(i + 1, len(self.A)):
                det = self.A[i, 0] * self.A[j, 1] - self.A[i, 1] * self.A[j, 0]
                if abs(det) <= 1e-12:
                    continue
                x = np.linalg.solve(self.A[[i, j]], self.b[[i, j]])
                if np.all(self.A @ x <= self.b + 1e-9 * (1.0 + np.abs(self.b))):
                    corners.append(x)
        scale = 1.0 + (np.abs(self.b).max() if len(self.b) else 0.0)
        return _ccw(corners, 1e-12 * scale)

    @property
    def vertices(self):
        """CCW (n, 2) vertices [m]: 4 for a parallelogram, 2 for a segment, 1 for a point, 0 if empty.

        Raises `UnboundedRegionError` when the region is unbounded (use ``clip``).
        """
        if not self.is_bounded:
            raise UnboundedRegionError(
                "the robust region is unbounded (a vertex strip has an infinite side, or p_lo == p_hi "
                "gives a strip); it has no vertex list: use RobustRegion.clip(xmin, xmax, ymin, ymax)")
        return self._corners.copy()

    def contains(self, points, tol=1e-9):
        """Whether a point, or each row of an (N, 2) array, is in the region (within ``tol`` [m])."""
        array = _as_points(points)
        single = array.ndim == 1
        array = np.atleast_2d(array)
        if self.is_empty:
            inside = np.zeros(len(array), dtype=bool)
        else:
            inside = np.ones(len(array), dtype=bool)
            for a, lo, hi in self._groups:     # one mat-vec per direction, not per side
                s = array @ a
                if math.isfinite(lo):
                    inside &= s >= lo - tol
                if math.isfinite(hi):
                    inside &= s <= hi + tol
        return bool(inside[0]) if single else inside

    def margin(self, points):
        """[m] signed Euclidean distance to the boundary: positive inside, negative outside.

        Inside it is the least slack of the sides (exact for a convex region);
        outside, the distance to the nearest point of the region, which is the
        foot on some side line or a vertex. +inf for the whole plane, -inf if empty.
        """
        array = _as_points(points)
        single = array.ndim == 1
        array = np.atleast_2d(array)
        if self.is_empty:
            value = np.full(len(array), -math.inf)
        elif len(self.A) == 0:
            value = np.full(len(array), math.inf)
        else:
            slack = self.b[None, :] - array @ self.A.T               # (N, m)
            value = slack.min(axis=1)
            outside = value < 0
            if np.any(outside):
                value[outside] = -self._distance(array[outside], slack[outside])
        return float(value[0]) if single else value

    def _distance(self, points, slack):
        best = np.full(len(points), math.inf)
        for i, a in enumerate(self.A):               # feet on each side line, if they are in the region
            feet = points + slack[:, i:i + 1] * a[None, :]
            ok = np.all(feet @ self.A.T <= self.b + 1e-9 * (1.0 + np.abs(self.b)), axis=1)
            best = np.where(ok, np.minimum(best, np.abs(slack[:, i])), best)
        for corner in self._corners:
            best = np.minimum(best, np.hypot(*(points - corner).T))
        return best

    def clip(self, xmin, xmax, ymin, ymax):
        """CCW (n, 2) polygon of the region inside the box (for drawing); (0, 2) when they miss."""
        if self.is_empty:
            return np.zeros((0, 2))
        return clip_halfplanes(self.A, self.b, xmin, xmax, ymin, ymax)

    def __repr__(self):
        kind = "empty" if self.is_empty else ("bounded" if self.is_bounded else "unbounded")
        return f"RobustRegion({kind}, {len(self.A)} sides, box={self.box})"


def robust_region(contacts, box):
    """The robust equilibrium region R(W) of the wrench box W (Or & Rimon Theorem 2).

    The intersection of the strips of the four box vertices. The LP (4) does not
    involve tau_ext, so one LP pair per p value serves both q values: the q_hi
    strip is the q_lo one shifted in tau (Theorem 2's ``tau_i,min - nu_1 <=
    x^T J^T f^i <= tau_i,max - nu_2``, in our signs).

    Parameters
    ----------
    contacts : sequence of Contact
    box : WrenchBox      # p = f_x / (M g), q = tau / (M g) (our signs, opposite to the paper's)

    Returns
    -------
    RobustRegion
    """
    contacts = check_contacts(contacts)
    box = _check_type(box, WrenchBox, "box")
    ranges = {}
    strips = []
    for vertex in box.vertices():
        p = vertex.force[0]
        if p not in ranges:
            base = feasible_region(contacts, Wrench(vertex.force, 0.0))
            ranges[p] = (base.tau_min, base.tau_max)
        strips.append(Strip(vertex, *ranges[p]))
    return RobustRegion(strips, box)


# ------------------------------------------------------- symbolic twin, eq. (1)

@lru_cache(maxsize=None)
def _residual_function(k):
    SX = casadi.SX
    points, normals = SX.sym("points", 2, k), SX.sym("normals", 2, k)
    mu, com = SX.sym("mu", 1, k), SX.sym("com", 2, 1)
    forces, wrench = SX.sym("forces", 2 * k, 1), SX.sym("wrench", 3, 1)
    force_sum = wrench[0:2]
    torque_sum = wrench[2]
    for i in range(k):
        n = normals[:, i]
        t = casadi.vertcat(-n[1], n[0])              # tangent: normal turned +90 degrees
        scale = 1.0 / casadi.sqrt(1.0 + mu[i] ** 2)
        ccw, cw = (n + mu[i] * t) * scale, (n - mu[i] * t) * scale   # as Contact.edges
        f = forces[2 * i] * ccw + forces[2 * i + 1] * cw
        r = points[:, i] - com
        force_sum = force_sum + f
        torque_sum = torque_sum + r[0] * f[1] - r[1] * f[0]
    return casadi.Function("friction_equilibrium", [points, normals, mu, com, forces, wrench],
                           [casadi.vertcat(force_sum, torque_sum)],
                           ["points", "normals", "mu", "com", "forces", "wrench"], ["residual"])


def equilibrium_residual_function(k):
    """CasADi SX Function "friction_equilibrium": the residual of eq. (1) for k contacts.

    Inputs: points (2 x k) [m], normals (2 x k, unit, as Contact.normal), mu (1 x k),
    com (2 x 1) [m], forces (2k x 1) cone-edge multipliers [N] ordered ccw-edge,
    cw-edge per contact (Contact.edges), wrench (3 x 1) = (f_x, f_y, tau) [N, N m].
    Output: residual (3 x 1) = (sum f_i + f_ext, sum cross(x_i - com, f_i) + tau_ext);
    zero exactly at an equilibrium. The normals are not re-normalised: pass unit ones.
    """
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ModelInputError(f"k must be a positive integer (the number of contacts), got {k!r}")
    return _residual_function(int(k))
