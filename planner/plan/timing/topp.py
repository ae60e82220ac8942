"""Time-optimal parameterisation of a path under constraints linear in the path acceleration and the squared speed.

Along a path X(s), s in [0, S], every constraint of `planner.plan.timing.rows` reads ``alpha u + beta x <= gamma`` with
``u = s''`` and ``x = s'^2`` (the body accelerations ``X' u + X'' x`` enter linearly). On a grid
``s_0 < ... < s_N`` the path acceleration is constant on each cell, so ``x`` is linear in s there
(``x_{i+1} = x_i + 2 (s_{i+1} - s_i) u_i``, exact for a constant acceleration); a cell's constraints are imposed
at both of its ends (the geometry of each end seen from inside the cell) with its one ``u_i``. The robot starts
and ends at rest (``x_0 = x_N = 0``).

The greatest speed profile is the bang-bang construction of Bobrow, Shin and McKay on the grid: the largest x each
grid point allows at all (`speed_limits`, a bisection on every point at once), a forward pass accelerating as hard
as each cell allows from rest, a backward pass decelerating as hard as each allows into rest, and the least of the
three. Each pass's step is exact: the admissible u of a cell at a given x is an interval read off its rows
(`u_interval`). `cell_slack` checks the result cell by cell; `planner.plan.timing` samples it, and `climb verify`
recomputes the constraints at every sample of the motion.

Rows come as arrays ``Rows(alpha, beta, gamma)`` of shape (N, 2, R): per cell, its left and right end, R rows
each (padded with ``0 u + 0 x <= inf``).
"""

from dataclasses import dataclass

import numpy as np



class Stuck(ValueError):
    """No profile crosses grid cell ``cell``: the constraints leave no motion there."""

    def __init__(self, cell, message):
        super().__init__(message)
        self.cell = cell


@dataclass(frozen=True)
class Rows:
    """``alpha u + beta x <= gamma`` per cell (N), end (2: left, right) and row (R)."""

    alpha: np.ndarray
    beta: np.ndarray
    gamma: np.ndarray


def u_interval(alpha, beta, gamma, x):
    """``(lo, hi)``: the path accelerations u with ``alpha u + beta x <= gamma`` for every row (last axis); lo > hi
    when none (a row with alpha = 0 fails, or the bounds cross)."""
    rhs = gamma - beta * np.asarray(x)[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = rhs / alpha
    hi = np.min(np.where(alpha > 0, bound, np.inf), axis=-1)
    lo = np.max(np.where(alpha < 0, bound, -np.inf), axis=-1)
    fails = np.any((alpha == 0) & (rhs < 0), axis=-1)
    return np.where(fails, np.inf, lo), np.where(fails, -np.inf, hi)


def speed_limits(rows):
    """(N + 1,) the largest x at which each grid point admits some u, with the rows of both cells that meet there
    (0 where even rest is not admitted).

    Exact: u exists iff every lower bound ``(gamma_k - beta_k x) / alpha_k`` (alpha_k < 0) is at most every upper
    bound (alpha_l > 0), and ``beta_j x <= gamma_j`` where alpha_j = 0. Each pair (k, l) reads ``D x >= E`` with
    ``D = beta_l alpha_k - beta_k alpha_l``, ``E = gamma_l alpha_k - gamma_k alpha_l``: an upper bound on x where
    D < 0, a lower one where D > 0."""
    n, width = rows.alpha.shape[0], rows.alpha.shape[2]
    # where the path is smooth, both cells see the same rows at their common point: one copy decides alone
    twice = np.zeros(n + 1, dtype=bool)
    twice[1:-1] = np.all((rows.alpha[:-1, 1] == rows.alpha[1:, 0]) & (rows.beta[:-1, 1] == rows.beta[1:, 0])
                         & (rows.gamma[:-1, 1] == rows.gamma[1:, 0]), axis=-1)
    limits = np.empty(n + 1)
    for points, columns in ((twice, slice(0, width)), (~twice, slice(None))):
        where = np.flatnonzero(points)
        for chunk in (where[i:i + CHUNK] for i in range(0, len(where), CHUNK)):
            limits[chunk] = _largest_speeds(*(part[:, columns] for part in _rows_at_points(rows, chunk)))
    return limits


def _rows_at_points(rows, points):
    """``(alpha, beta, gamma)`` (len(points), 2 R) of the grid ``points``: the right end's rows of the cell before
    each point, then the left end's rows of the cell after it (none past the grid's ends: 0 u + 0 x <= inf)."""
    n = rows.alpha.shape[0]
    before, after = np.maximum(points - 1, 0), np.minimum(points, n - 1)
    first, last = (points == 0)[:, None], (points == n)[:, None]
    return tuple(np.concatenate([np.where(first, pad, part[before, 1]), np.where(last, pad, part[after, 0])], axis=1)
                 for part, pad in ((rows.alpha, 0.0), (rows.beta, 0.0), (rows.gamma, np.inf)))


CHUNK = 256   # grid points per batch of `speed_limits`: its (points, R, R) pair arrays stay in the cache


def _largest_speeds(alpha, beta, gamma):
    """`speed_limits` of the grid points whose rows (both cells') are ``alpha, beta, gamma`` (points, R)."""
    finite = np.isfinite(gamma)
    gamma = np.where(finite, gamma, 0.0)
    fixed = (alpha == 0) & finite
    a_down, b_down, g_down, down = _rows_where((alpha < 0) & finite, alpha, beta, gamma)
    a_up, b_up, g_up, up = _rows_where((alpha > 0) & finite, alpha, beta, gamma)
    d = b_up[:, None, :] * a_down[:, :, None] - b_down[:, :, None] * a_up[:, None, :]     # (points, k down, l up)
    e = g_up[:, None, :] * a_down[:, :, None] - g_down[:, :, None] * a_up[:, None, :]
    pair = down[:, :, None] & up[:, None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = e / d
        upper = np.min(np.where(pair & (d < 0), ratio, np.inf), axis=(1, 2), initial=np.inf)
        lower = np.max(np.where(pair & (d > 0), ratio, -np.inf), axis=(1, 2), initial=-np.inf)
        upper = np.minimum(upper, np.min(np.where(fixed & (beta > 0), gamma / beta, np.inf), axis=1))
        lower = np.maximum(lower, np.max(np.where(fixed & (beta < 0), gamma / beta, -np.inf), axis=1))
    never = (np.any(pair & (d == 0) & (e > 0), axis=(1, 2)) | np.any(fixed & (beta == 0) & (gamma < 0), axis=1)
             | (lower > upper) | (upper < 0))
    return np.where(never, 0.0, np.minimum(upper, LARGEST))


def _rows_where(chosen, *arrays):
    """``(*arrays', valid)``: per point (first axis), the rows where ``chosen`` holds packed to the front of a
    (points, K) array, K the most any point has; ``valid`` marks the packed rows (the rest is padding). Pairing
    only a lower bound's rows with an upper bound's keeps `_largest_speeds`' pair arrays a quarter of R x R."""
    order = np.argsort(~chosen, axis=1, kind="stable")[:, :max(int(chosen.sum(axis=1).max(initial=0)), 1)]
    return (*(np.take_along_axis(array, order, axis=1) for array in arrays), np.take_along_axis(chosen, order, axis=1))


LARGEST = 1e12   # [1/s^2] a path speed squared beyond any motion


def time_optimal(grid, rows, rests=()):
    """``(x, u)``: the squared path speed at every grid point (N + 1,) and the path acceleration of every cell (N,):
    the fastest profile from rest to rest under ``rows`` (`Rows`), also at rest at the grid points ``rests``
    (indices: a corner of the path, where the velocity cannot turn at a finite acceleration).

    A pass that meets a cell it cannot cross at the speed it reached leaves that stretch to the other pass (its
    speed there is only bounded by `speed_limits`); where the least of the two passes still fails a cell, the
    speed limits at that cell's ends are lowered and the passes run again, REPAIRS times at most. Raises `Stuck`
    naming the cell when no profile is found, or when a cell admits no speed at all."""
    grid = np.asarray(grid, dtype=float)
    steps = np.diff(grid)
    limit = speed_limits(rows)
    limit[list(rests)] = 0.0
    forward, backward = _Cells(rows, steps, FORWARD), _Cells(rows, steps, BACKWARD)
    scale = max((np.max(np.abs(part[np.isfinite(part)]), initial=1.0) for part in rows.gamma), default=1.0)
    for _ in range(REPAIRS):
        x = np.minimum(_forward(forward, steps, limit), _backward(backward, steps, limit))
        x[0] = x[-1] = 0.0
        u = np.diff(x) / (2 * steps)
        bad = np.flatnonzero(cell_slack(rows, x, u) < -SLACK * scale)
        if not len(bad):
            stuck = np.flatnonzero((x[:-1] <= 0.0) & (x[1:] <= 0.0))
            if len(stuck):
                raise Stuck(int(stuck[0]), "the constraints hold only at rest there")
            return x, u
        for i in bad:
            limit[i], limit[i + 1] = 0.5 * x[i], 0.5 * x[i + 1]
    raise Stuck(int(bad[0]), "no path acceleration keeps the constraints there")


REPAIRS = 20
SLACK = 1e-9    # [-] of the rows' largest bound: a cell within this of its rows holds them


def _forward(cells, steps, limit):
    """The fastest profile from rest, accelerating as hard as each cell allows (capped by ``limit``).

    A cell entered at its left end's limit that lets the speed reach its right end's limit (or admits no u there)
    ends at that limit: those cells are found for all at once (`_Cells.intervals`), and the pass steps through
    the others only; the same arithmetic as the step itself, so the profile is the same."""
    lo, hi = cells.intervals(limit[:-1])
    with np.errstate(invalid="ignore"):
        at_limit = (lo > hi) | (limit[:-1] + 2 * steps * hi >= limit[1:])
    x = np.zeros(len(steps) + 1)
    for i, h in enumerate(steps):            # known x_i; the right end's x is x_i + 2 h u
        if at_limit[i] and x[i] == limit[i]:
            x[i + 1] = limit[i + 1]
            continue
        lo, hi = cells.interval(i, x[i])
        x[i + 1] = limit[i + 1] if lo > hi else min(limit[i + 1], max(0.0, x[i] + 2 * h * hi))
    return x


def _backward(cells, steps, limit):
    """The fastest profile into rest, decelerating as hard as each cell allows (capped by ``limit``); cells left at
    their right end's limit are decided for all at once, as in `_forward`."""
    lo, hi = cells.intervals(limit[1:])
    with np.errstate(invalid="ignore"):
        at_limit = (lo > hi) | (limit[1:] - 2 * steps * lo >= limit[:-1])
    x = np.zeros(len(steps) + 1)
    for i in range(len(steps) - 1, -1, -1):   # known x_{i+1}; the left end's x is x_{i+1} - 2 h u
        if at_limit[i] and x[i + 1] == limit[i + 1]:
            x[i] = limit[i]
            continue
        lo, hi = cells.interval(i, x[i + 1])
        x[i] = limit[i] if lo > hi else min(limit[i], max(0.0, x[i + 1] - 2 * steps[i] * lo))
    return x


FORWARD, BACKWARD = "forward", "backward"


class _Cells:
    """Every cell's rows ``alpha u + beta x <= gamma`` in (u, the known end's x), for a pass in ``direction``: going
    forward the right end's x is x_i + 2 h u, going backward the left end's x is x_{i+1} - 2 h u. Built from the
    cells' rows when asked (a few cells at a time), so that a long path's rows are not copied; `interval` splits a
    cell's rows by the sign of alpha on first use, so that a pass's step costs a few small array operations."""

    def __init__(self, rows, steps, direction):
        self._rows, self._steps, self._direction = rows, steps, direction
        self._parts = {}

    def _of(self, cells):
        """``(alpha, beta, gamma)`` (len(cells), 2 R) of ``cells`` (an index array or a slice)."""
        a, b, g = self._rows.alpha[cells], self._rows.beta[cells], self._rows.gamma[cells]
        h = 2 * self._steps[cells][..., None]
        if self._direction == FORWARD:
            alpha = np.concatenate([a[..., 0, :], a[..., 1, :] + h * b[..., 1, :]], axis=-1)
        else:
            alpha = np.concatenate([a[..., 0, :] - h * b[..., 0, :], a[..., 1, :]], axis=-1)
        beta = np.concatenate([b[..., 0, :], b[..., 1, :]], axis=-1)
        return alpha, beta, np.concatenate([g[..., 0, :], g[..., 1, :]], axis=-1)

    def intervals(self, x):
        """``(lo, hi)`` (N,) of every cell at its known end's speed ``x`` (N,) (`u_interval`), CHUNK cells at a time."""
        lo, hi = np.empty(len(x)), np.empty(len(x))
        for i in range(0, len(x), CHUNK):
            part = slice(i, i + CHUNK)
            lo[part], hi[part] = u_interval(*self._of(part), x[part])
        return lo, hi

    def interval(self, i, x):
        """(lo, hi) of u in cell i at the known end's speed ``x`` (lo > hi when none)."""
        parts = self._parts.get(i)
        if parts is None:
            a, b, g = self._of(i)
            up, down, fixed = a > 0, a < 0, a == 0
            parts = self._parts[i] = (a[up], b[up], g[up], a[down], b[down], g[down], b[fixed], g[fixed])
        a_up, b_up, g_up, a_down, b_down, g_down, b_fixed, g_fixed = parts
        # the arrays' own methods: np.min's dispatch would cost more than these few-element reductions
        if len(g_fixed) and (g_fixed - b_fixed * x < 0).any():
            return np.inf, -np.inf
        hi = ((g_up - b_up * x) / a_up).min() if len(a_up) else np.inf
        lo = ((g_down - b_down * x) / a_down).max() if len(a_down) else -np.inf
        return lo, hi


def cell_slack(rows, x, u):
    """(N,) the least slack ``gamma - alpha u - beta x`` of every cell's rows at both of its ends (>= 0 holds),
    CHUNK cells at a time."""
    ends = np.stack([x[:-1], x[1:]], axis=1)[..., None]          # (N, 2, 1)
    slack = np.empty(len(u))
    for i in range(0, len(u), CHUNK):
        part = slice(i, i + CHUNK)
        slack[part] = np.min(rows.gamma[part] - rows.alpha[part] * u[part, None, None] - rows.beta[part] * ends[part],
                             axis=(1, 2))
    return slack
