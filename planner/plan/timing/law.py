"""A timed plan's motion at any instant: its path (`planner.plan.timing.path`) at the path parameter of its time law.

A timed plan file holds its motion twice over: the path, which the knots and the stored blend fractions
(``timing["blends"]``) define (rest-to-rest runs, straight between knots, quadratic Bezier blends at the corners;
all fractions 0 for stop-and-go), and the time law, which the trajectory samples hold (``t``, the plan's path
parameter ``s`` and its derivatives ``s_dot``, ``s_ddot``). `TimedMotion` composes the two, so a consumer that
needs the motion between samples (a servo fed at every simulator step) gets it for either profile by one route.

Between two samples the law is the cubic Hermite interpolant of ``(s, s_dot)`` at both:

* fly-through (`planner.plan.timing.optimal`): ``s''`` is constant from one sample to the next (`climb verify` checks
  it, `planner.verify.flythrough`); a quadratic is its own cubic Hermite interpolant, so this is the law, exactly;
* stop-and-go: every interval of duration T is minimum jerk (`planner.plan.timing.profile`), a quintic in time with
  ``|s''''| <= 360 / T^4``; the cubic's error is the Hermite remainder ``(u (1 - u) h)^2 / 4! |s''''|``, at most
  ``h^4 / 384 * 360 / T^4`` for a sample step h: 2e-4 of an interval at the fewest samples (h = T / 8,
  `planner.plan.timing.trajectory.MIN_STEPS`), 1.2e-6 at 100 Hz on a 0.3 s interval.

Both pass through every sample's ``s`` and ``s_dot``, so positions and velocities are continuous in time.

The law runs in the *moving* parameter: the plan's ``s`` with the intervals that do not move squeezed out (they take
no time: s jumps across them between two samples), so it is continuous where the plan's ``s`` jumps.
"""

from dataclasses import dataclass

import numpy as np

from planner.base.errors import PlanFileError
from planner.plan.motion import intervals
from planner.plan.timing.durations import moves
from planner.plan.timing.path import moving_index, moving_parameter, runs


@dataclass(frozen=True)
class State:
    """The timed motion at m instants (`TimedMotion.at`)."""

    s: np.ndarray             # (m,) the plan's path parameter (its knot index, fractional between knots)
    s_dot: np.ndarray         # (m,) [1/s] its rate
    interval: np.ndarray      # (m,) int: the plan interval (knot k to k + 1) the motion is on
    moving: np.ndarray        # (m,) int: the same interval counted over the moving intervals only
    positions: np.ndarray     # (m, 1 + legs, 2) [m] base, then pads
    velocities: np.ndarray    # (m, 1 + legs, 2) [m/s]


@dataclass(frozen=True)
class TimedMotion:
    """A timed plan's motion (module docstring); build it with `timed_motion`."""

    runs: tuple               # every `planner.plan.timing.path.Run`, with the plan's stored blends
    offsets: np.ndarray       # (runs + 1,) moving intervals before each run, then their count
    moving: np.ndarray        # (moving intervals,) the plan index of each
    t: np.ndarray             # (n,) [s] the samples' times
    c: np.ndarray             # (n,) the samples' moving parameter (module docstring)
    c_dot: np.ndarray         # (n,) [1/s] its rate (the samples' s_dot)

    @property
    def duration(self):
        """[s] the climb time: the last sample's."""
        return float(self.t[-1])

    def law(self, t):
        """``(c, c_dot)`` (m,) each: the moving parameter and its rate at plan times ``t`` (m,), clipped to the
        climb (cubic Hermite between samples, module docstring)."""
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        i = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 2)
        h = self.t[i + 1] - self.t[i]
        u = (t - self.t[i]) / h
        rise = self.c[i + 1] - self.c[i]
        v0, v1 = self.c_dot[i] * h, self.c_dot[i + 1] * h
        # Hermite basis relative to c_i (h00 + h01 = 1), so a sample time returns its sample's c to the bit
        c = self.c[i] + (u ** 3 - 2 * u ** 2 + u) * v0 + (3 * u ** 2 - 2 * u ** 3) * rise + (u ** 3 - u ** 2) * v1
        c_dot = ((3 * u ** 2 - 4 * u + 1) * v0 + (6 * u - 6 * u ** 2) * rise + (3 * u ** 2 - 2 * u) * v1) / h
        return c, c_dot

    def at(self, t):
        """The `State` at plan times ``t`` (m,) [s], clipped to the climb."""
        c, c_dot = self.law(t)
        r = np.clip(np.searchsorted(self.offsets, c, side="right") - 1, 0, len(self.runs) - 1)
        total = self.offsets[-1]
        moving = np.minimum(np.floor(c).astype(int), total - 1)
        positions = np.zeros((len(c),) + self.runs[0].knots.shape[1:])
        velocities = np.zeros_like(positions)
        for index in np.unique(r):
            mine = np.flatnonzero(r == index)
            local = c[mine] - self.offsets[index]
            points, first, _ = self.runs[index].evaluate(local)
            positions[mine] = points
            velocities[mine] = first * c_dot[mine, None, None]
        interval = self.moving[moving]
        return State(s=interval + (c - moving), s_dot=c_dot, interval=interval, moving=moving, positions=positions,
                     velocities=velocities)


def timed_motion(plan):
    """The `TimedMotion` of a timed ``plan`` (a `planner.plan.document.Plan`). Raises `PlanFileError` when its samples
    carry no path parameter (climb.plan/2 and /3 files) or its blends do not fit its knots."""
    samples = plan.trajectory["samples"]
    if samples.s is None:
        raise PlanFileError("its trajectory samples carry no path parameter s (a file from before the fly-through "
                            "timing); plan the scenario again with climb plan")
    motions = intervals(plan)
    blends = np.asarray(plan.timing.get("blends") or [], dtype=float)
    if len(blends) != len(motions) + 1:
        raise PlanFileError(f"{len(blends)} blend fractions in its timing, but it has {len(motions) + 1} knots")
    timed = [type(run)(intervals=run.intervals, starts=run.starts, knots=run.knots, blends=blends[run.plan_knots()])
             for run in runs(motions)]
    flags = np.array([moves(m) for m in motions], dtype=bool)
    c = moving_parameter(moving_index(motions), samples.s)
    return TimedMotion(runs=tuple(timed), offsets=np.concatenate([[0], np.cumsum([run.length for run in timed])]),
                       moving=np.flatnonzero(flags), t=np.asarray(samples.t, dtype=float), c=c,
                       c_dot=np.asarray(samples.s_dot, dtype=float))
