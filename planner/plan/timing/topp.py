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
    n = rows.alpha.shape[0]
    alpha = np.concatenate([np.concatenate([np.zeros((1,) + rows.alpha.shape[2:]), rows.alpha[:, 1]]),
                            np.concatenate([rows.alpha[:, 0], np.zeros((1,) + rows.alpha.shape[2:])])], axis=1)
    beta = np.concatenate([np.concatenate([np.zeros((1,) + rows.beta.shape[2:]), rows.beta[:, 1]]),
                           np.concatenate([rows.beta[:, 0], np.zeros((1,) + rows.beta.shape[2:])])], axis=1)
    gamma = np.concatenate([np.concatenate([np.full((1,) + rows.gamma.shape[2:], np.inf), rows.gamma[:, 1]]),
                            np.concatenate([rows.gamma[:, 0], np.full((1,) + rows.gamma.shape[2:], np.inf)])], axis=1)
    return np.concatenate([_largest_speeds(alpha[i:i + CHUNK], beta[i:i + CHUNK], gamma[i:i + CHUNK])
                           for i in range(0, n + 1, CHUNK)])


CHUNK = 256   # grid points per batch of `speed_limits`: its (points, R, R) pair arrays stay in the cache


def _largest_speeds(alpha, beta, gamma):
    """`speed_limits` of the grid points whose rows (both cells') are ``alpha, beta, gamma`` (points, R)."""
    finite = np.isfinite(gamma)
    gamma = np.where(finite, gamma, 0.0)
    down = (alpha < 0) & finite
    up = (alpha > 0) & finite
    fixed = (alpha == 0) & finite
    d = beta[:, None, :] * alpha[:, :, None] - beta[:, :, None] * alpha[:, None, :]     # (points, k, l)
    e = gamma[:, None, :] * alpha[:, :, None] - gamma[:, :, None] * alpha[:, None, :]
    pair = down[:, :, None] & up[:, None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = e / d
        upper = np.min(np.where(pair & (d < 0), ratio, np.inf), axis=(1, 2))
        lower = np.max(np.where(pair & (d > 0), ratio, -np.inf), axis=(1, 2))
        upper = np.minimum(upper, np.min(np.where(fixed & (beta > 0), gamma / beta, np.inf), axis=1))
        lower = np.maximum(lower, np.max(np.where(fixed & (beta < 0), gamma / beta, -np.inf), axis=1))
    never = (np.any(pair & (d == 0) & (e > 0), axis=(1, 2)) | np.any(fixed & (beta == 0) & (gamma < 0), axis=1)
             | (lower > upper) | (upper < 0))
    return np.where(never, 0.0, np.minimum(upper, LARGEST))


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
    for _ in range(REPAIRS):
        x = np.minimum(_forward(rows, steps, limit), _backward(rows, steps, limit))
        x[0] = x[-1] = 0.0
        u = np.diff(x) / (2 * steps)
        bad = np.flatnonzero(cell_slack(rows, x, u) < -SLACK * np.max(np.abs(rows.gamma[np.isfinite(rows.gamma)]),
                                                                       initial=1.0))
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


def _forward(rows, steps, limit):
    """The fastest profile from rest, accelerating as hard as each cell allows (capped by ``limit``)."""
    x = np.zeros(len(steps) + 1)
    a, b, g = rows.alpha, rows.beta, rows.gamma
    cells = _Cells(np.concatenate([a[:, 0], a[:, 1] + 2 * steps[:, None] * b[:, 1]], axis=1),
                   np.concatenate([b[:, 0], b[:, 1]], axis=1), np.concatenate([g[:, 0], g[:, 1]], axis=1))
    for i, h in enumerate(steps):            # known x_i; the right end's x is x_i + 2 h u
        lo, hi = cells.interval(i, x[i])
        x[i + 1] = limit[i + 1] if lo > hi else min(limit[i + 1], max(0.0, x[i] + 2 * h * hi))
    return x


def _backward(rows, steps, limit):
    """The fastest profile into rest, decelerating as hard as each cell allows (capped by ``limit``)."""
    x = np.zeros(len(steps) + 1)
    a, b, g = rows.alpha, rows.beta, rows.gamma
    cells = _Cells(np.concatenate([a[:, 0] - 2 * steps[:, None] * b[:, 0], a[:, 1]], axis=1),
                   np.concatenate([b[:, 0], b[:, 1]], axis=1), np.concatenate([g[:, 0], g[:, 1]], axis=1))
    for i in range(len(steps) - 1, -1, -1):   # known x_{i+1}; the left end's x is x_{i+1} - 2 h u
        lo, hi = cells.interval(i, x[i + 1])
        x[i] = limit[i] if lo > hi else min(limit[i], max(0.0, x[i + 1] - 2 * steps[i] * lo))
    return x


class _Cells:
    """Every cell's rows ``alpha u + beta x <= gamma`` in (u, the known end's x), split once by the sign of alpha,
    so that a pass's step (`interval`) costs a few small array operations."""

    def __init__(self, alpha, beta, gamma):
        self._parts = []
        for a, b, g in zip(alpha, beta, gamma):
            up, down, fixed = a > 0, a < 0, a == 0
            self._parts.append((a[up], b[up], g[up], a[down], b[down], g[down], b[fixed], g[fixed]))

    def interval(self, i, x):
        """(lo, hi) of u in cell i at the known end's speed ``x`` (lo > hi when none)."""
        a_up, b_up, g_up, a_down, b_down, g_down, b_fixed, g_fixed = self._parts[i]
        if len(g_fixed) and np.any(g_fixed - b_fixed * x < 0):
            return np.inf, -np.inf
        hi = np.min((g_up - b_up * x) / a_up) if len(a_up) else np.inf
        lo = np.max((g_down - b_down * x) / a_down) if len(a_down) else -np.inf
        return lo, hi


def cell_slack(rows, x, u):
    """(N,) the least slack ``gamma - alpha u - beta x`` of every cell's rows at both of its ends (>= 0 holds)."""
    ends = np.stack([x[:-1], x[1:]], axis=1)[..., None]          # (N, 2, 1)
    return np.min(rows.gamma - rows.alpha * u[:, None, None] - rows.beta * ends, axis=(1, 2))
