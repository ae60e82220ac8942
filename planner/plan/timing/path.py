"""The path a fly-through timing follows: rest-to-rest runs of knot intervals with blended corners.

The robot must be at rest where the model needs it: at the first and the last knot, at every liftoff knot
(Lemma 6.2 releases the two-leg stance from rest) and at every touchdown knot (the pad arrives carrying
nothing, with no impact). Between two such rests a *run* of knot intervals is flown through: its interior knots
are passed without stopping, on a quadratic Bezier blend of each corner (`models.blend.bezier`). A run of n
intervals has the path parameter s in [0, n], interval i being s in [i, i + 1] (every body on its straight line,
`planner.plan.motion`); the blend of interior knot k with fraction ``beta`` (<= 1/2) replaces s in [k - beta, k + beta]
by the curve from ``A = K + beta (K_prev - K)`` through control point K to ``B = K + beta (K_next - K)``, at
``tau = (s - k + beta) / (2 beta)``: its derivative in s at both ends is that of the straight intervals, so every
body's velocity is continuous and only its acceleration changes at the blend's ends. ``beta = 0`` keeps the
corner (the robot stops there: `planner.plan.timing.blends` chooses it when no blend is provably safe).

Bodies are the point masses of `planner.plan.timing.durations.masses_of`: the base, then the pads (legs order).
"""

from dataclasses import dataclass

import numpy as np

from models.blend import bezier

from planner.plan.timing.durations import moves


@dataclass(frozen=True)
class Run:
    """A rest-to-rest run of moving knot intervals.

    intervals : list of `planner.plan.motion.Interval`, in plan order, each moving (the ones between that do not move
                are left out: they take no time)
    starts : (n,) the plan index of each interval (interval k runs from plan knot k to k + 1)
    knots : (n + 1, bodies, 2) [m] the configurations at its knots
    blends : (n + 1,) the blend fraction of every knot (0 at both ends: rests)
    """

    intervals: list
    starts: np.ndarray
    knots: np.ndarray
    blends: np.ndarray

    @property
    def length(self):
        """The path parameter's range [0, n]: one per interval."""
        return len(self.intervals)

    def breakpoints(self):
        """Every s where the path changes piece (interval ends and blend ends), increasing, with [0, n]."""
        points = {0.0, float(self.length)}
        for k in range(1, self.length):
            beta = float(self.blends[k])
            points.update((k - beta, k + beta) if beta > 0 else (float(k),))
        return np.array(sorted(points))

    def evaluate(self, s, side=1):
        """``(X, X', X'')`` at path parameters ``s`` (m,): each (m, bodies, 2), derivatives in s.

        At a breakpoint the derivatives are those of the piece after it (``side`` = 1) or before it (-1).
        """
        s = np.asarray(s, dtype=float)
        points = np.zeros((len(s),) + self.knots.shape[1:])
        first, second = np.zeros_like(points), np.zeros_like(points)
        nudged = np.clip(s + side * 1e-12 * max(1.0, self.length), 0.0, self.length)
        interval = np.minimum(np.floor(nudged).astype(int), self.length - 1)
        k = np.rint(nudged).astype(int)                               # nearest knot
        beta = self.blends[k]
        on_blend = (beta > 0) & (np.abs(nudged - k) < beta)
        straight = ~on_blend
        i = interval[straight]
        delta = self.knots[i + 1] - self.knots[i]
        points[straight] = self.knots[i] + (s[straight] - i)[:, None, None] * delta
        first[straight] = delta
        for knot in np.unique(k[on_blend]):
            mine = np.flatnonzero(on_blend & (k == knot))
            b = float(self.blends[knot])
            here, before, after = self.knots[knot], self.knots[knot - 1], self.knots[knot + 1]
            tau = (s[mine] - knot + b) / (2 * b)
            x, dx, ddx = bezier(here + b * (before - here), here, here + b * (after - here), tau)
            points[mine], first[mine], second[mine] = x, dx / (2 * b), ddx / (2 * b) ** 2
        return points, first, second

    def plan_knots(self):
        """(n + 1,) the plan index of every knot of the run."""
        return np.append(self.starts, self.starts[-1] + 1)

    def plan_s(self, s):
        """The plan's path parameter (its knot index, fractional between knots) at run parameters ``s``."""
        s = np.asarray(s, dtype=float)
        i = np.minimum(np.floor(s).astype(int), self.length - 1)
        return self.starts[i] + (s - i)

    def corner(self, k):
        """The control triangles ``(A, K, B)`` of knot k's blend, every body: (3, bodies, 2)."""
        b = float(self.blends[k])
        here = self.knots[k]
        return np.stack([here + b * (self.knots[k - 1] - here), here, here + b * (self.knots[k + 1] - here)])


def moving_index(motions):
    """(intervals + 1,) the path parameter of every plan knot counted over the moving intervals only (an interval
    that does not move takes no time: s crosses it at once)."""
    return np.concatenate([[0.0], np.cumsum([1.0 if moves(m) else 0.0 for m in motions])])


def moving_parameter(index, s):
    """The plan's path parameters ``s`` (knot index, fractional between knots) on the moving intervals' parameter
    (`moving_index` ``index``): what the runs' parameters are laid end to end on."""
    k = np.minimum(np.floor(s).astype(int), len(index) - 2)
    return index[k] + (s - k) * (index[k + 1] - index[k])


def runs(motions):
    """The `Run` of every stretch of moving intervals of ``motions`` (`planner.plan.motion.intervals`) between knots
    where the robot rests (``Interval.rests``, and the plan's ends). Intervals that do not move are left out (they
    take no time); a run's interior knots get blend fraction 0 here (`planner.plan.timing.blends` sets them)."""
    out, current = [], []
    for index, interval in enumerate(motions):
        if not moves(interval):
            continue
        at_start, at_end = interval.rests
        if at_start and current:
            out.append(current)
            current = []
        current.append((index, interval))
        if at_end:
            out.append(current)
            current = []
    if current:
        out.append(current)
    return [_run(group) for group in out]


def _run(group):
    intervals = [interval for _, interval in group]
    configurations = [np.vstack([interval.base[0], interval.pads[0]]) for interval in intervals]
    last = intervals[-1]
    configurations.append(np.vstack([last.base[1], last.pads[1]]))
    return Run(intervals=intervals, starts=np.array([index for index, _ in group]), knots=np.array(configurations),
               blends=np.zeros(len(intervals) + 1))
