"""What the servos track: the plan's timed motion as joint references, and which pad rests where.

The motion is the plan's own (README, "Between knots" and "Timing"): between consecutive knots every body
moves on its straight line (`planner.motion.intervals`) at the minimum-jerk path parameter
(`planner.timing.profile`) over the interval's duration (``plan.timing``). The trajectory samples of the
plan file are points of exactly this motion (`climb verify` checks it); the simulator evaluates it at every
MuJoCo step instead of interpolating the samples, because a servo fed piecewise-linear references gets a
velocity jump, and a kick of its damping, at every sample.

With the planned body angle 0 (the plan's base has no orientation), each leg's references are

    hip angle   phi = atan2(pad - base)        leg length  L = |pad - base|
    ankle       alpha = psi - phi              psi: the sole's angle (its tangent's, from +x)

A resting pad's sole lies on its segment: psi is that segment's angle. A swinging pad's sole turns from the
old segment's angle to the new one's (the least way round) in proportion to the pad's path travelled, so it
turns only while the pad moves. Angles are unwrapped, so every reference is continuous, and at every knot
the robot is at rest. ``speed`` plays the plan faster: simulated time t is plan time t * speed.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..motion import intervals
from ..timing import profile


@dataclass(frozen=True)
class Stay:
    """A leg's pad resting on one foothold over the moving intervals ``first`` to ``last`` (both included)."""

    leg: int
    segment: int
    s: float                  # [m] the planned foothold's arc parameter along the segment
    first: int
    last: int


@dataclass(frozen=True)
class Reference:
    """The plan's timed motion (module docstring), over its k moving intervals; times in plan time [s]."""

    starts: np.ndarray        # (k + 1,) [s] each interval's start, then the end of the plan
    origin: np.ndarray        # (k, 1 + legs, 2) [m] base and pads at each interval's start
    delta: np.ndarray         # (k, 1 + legs, 2) [m] their displacements over it
    hip: np.ndarray           # (k, legs) [rad] each leg's angle at each interval's start, unwrapped along the plan
    sole: np.ndarray          # (k, legs, 2) [rad] each sole's angle at the interval's start, and its turn over it
    loaded: np.ndarray        # (k, legs) bool: the pad rests on its foothold over the interval
    phases: np.ndarray        # (k,) the phase of each interval (its end knot's)
    stays: tuple              # every `Stay`, per leg in time order

    @property
    def duration(self):
        """[s] the plan's climb time."""
        return float(self.starts[-1])

    def interval_at(self, plan_t):
        """(m,) the interval holding each plan time of ``plan_t`` (the last one at and after the end)."""
        return np.clip(np.searchsorted(self.starts, plan_t, side="right") - 1, 0, len(self.phases) - 1)

    def bodies(self, t, speed=1.0):
        """The planned bodies at simulated times ``t`` (m,) of the plan played ``speed`` times faster:
        (interval, positions, velocities, soles, sole rates): intervals (m,); base and pads (m, 1 + legs, 2) [m],
        [m/s]; sole angles and their rates (m, legs) [rad], [rad/s] (velocities per simulated second)."""
        plan_t = np.clip(np.asarray(t, dtype=float) * speed, 0.0, self.duration)
        k = self.interval_at(plan_t)
        length = self.starts[k + 1] - self.starts[k]
        tau = (plan_t - self.starts[k]) / length
        s = profile.position(tau)
        rate = profile.velocity(tau) / length * speed
        positions = self.origin[k] + s[:, None, None] * self.delta[k]
        velocities = rate[:, None, None] * self.delta[k]
        soles = self.sole[k, :, 0] + s[:, None] * self.sole[k, :, 1]
        return k, positions, velocities, soles, rate[:, None] * self.sole[k, :, 1]

    def joint_targets(self, t, speed=1.0):
        """(positions, velocities) of every leg joint at simulated times ``t`` (m,): (m, 3 legs) each, per leg
        hip [rad], length [m], ankle [rad] (module docstring), velocities per simulated second."""
        k, positions, velocities, soles, sole_rates = self.bodies(t, speed)
        leg = positions[:, 1:] - positions[:, :1]
        rate = velocities[:, 1:] - velocities[:, :1]
        length = np.hypot(leg[..., 0], leg[..., 1])
        # within an interval a leg turns by less than pi (it never passes through the base), so the branch
        # nearest to the interval's start angle is the continuous one
        angle = np.arctan2(leg[..., 1], leg[..., 0])
        hip = angle + 2.0 * math.pi * np.round((self.hip[k] - angle) / (2.0 * math.pi))
        hip_rate = (leg[..., 0] * rate[..., 1] - leg[..., 1] * rate[..., 0]) / length ** 2
        length_rate = (leg[..., 0] * rate[..., 0] + leg[..., 1] * rate[..., 1]) / length
        q = np.stack([hip, length, soles - hip], axis=2).reshape(len(t), -1)
        dq = np.stack([hip_rate, length_rate, sole_rates - hip_rate], axis=2).reshape(len(t), -1)
        return q, dq


def reference(plan, terrain):
    """The `Reference` of a timed ``plan`` (a `planner.plan.Plan`) on its ``terrain`` (`models.Terrain`)."""
    durations = [interval["duration"] for interval in plan.timing["intervals"]]
    moving = [(m, d) for m, d in zip(intervals(plan), durations) if d > 0.0]
    origin = np.array([np.vstack([m.base[0], m.pads[0]]) for m, _ in moving])
    delta = np.array([np.vstack([m.base[1], m.pads[1]]) for m, _ in moving]) - origin
    legs = origin.shape[1] - 1
    loaded = np.array([[leg in m.loaded for leg in range(legs)] for m, _ in moving], dtype=bool)
    footholds = np.array([f["point"] for f in plan.footholds], dtype=float)
    stays, sole = [], np.zeros((len(moving), legs, 2))
    for leg in range(legs):
        leg_stays = []
        for first, last in _runs(loaded[:, leg]):
            f = int(np.argmin(np.hypot(*(footholds - origin[first, 1 + leg]).T)))
            leg_stays.append(Stay(leg, plan.footholds[f]["segment"], float(plan.footholds[f]["s"]), first, last))
        stays += leg_stays
        sole[:, leg] = _sole_turns(delta[:, 1 + leg], leg_stays, terrain)
    legs_at_start = origin[:, 1:] - origin[:, :1]
    hip = np.unwrap(np.arctan2(legs_at_start[..., 1], legs_at_start[..., 0]), axis=0)
    return Reference(starts=np.concatenate([[0.0], np.cumsum([d for _, d in moving])]), origin=origin, delta=delta,
                     hip=hip, sole=sole, loaded=loaded, phases=np.array([m.end[0] for m, _ in moving]),
                     stays=tuple(stays))


def _runs(flags):
    """[(first, last)] of every run of True in ``flags`` (indices included)."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], flags.astype(int), [0]])))
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2])]


def _sole_turns(delta, stays, terrain):
    """(k, 2) [rad] a leg's sole angle at each interval's start and its turn over the interval: its segment's
    angle on a stay; between stays the turn shared among the intervals in proportion to the pad's travel."""
    out = np.zeros((len(delta), 2))
    angle = terrain.angle(stays[0].segment)
    out[:, 0] = angle
    for before, after in zip(stays, stays[1:]):
        turn = math.remainder(terrain.angle(after.segment) - terrain.angle(before.segment), 2.0 * math.pi)
        swing = slice(before.last + 1, after.first)
        travel = np.hypot(delta[swing, 0], delta[swing, 1])
        out[swing, 0] = angle + turn * (np.cumsum(travel) - travel) / travel.sum()
        out[swing, 1] = turn * travel / travel.sum()
        angle += turn
        out[after.first:, 0] = angle
    return out
