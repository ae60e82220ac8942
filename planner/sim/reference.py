"""What the servos track: the plan's timed motion as joint references, and which pad rests where.

The motion is the plan's own (docs/planning.md, "Between knots" and "Timing"): its path (every body on its straight line
between knots, `planner.plan.motion.intervals`, with the blended corners of a fly-through run,
`planner.plan.timing.path`)
at the path parameter of its time law (the trajectory samples' ``t, s, s_dot``), both evaluated by
`planner.plan.timing.law` at every MuJoCo step, for the fly-through and the stop-and-go profile alike. Not the samples
interpolated: a servo fed piecewise-linear references gets a velocity jump, and a kick of its damping, at every
sample.

With the planned body angle 0 (the plan's base has no orientation), each leg's references are

    hip angle   phi = atan2(pad - base)        leg length  L = |pad - base|
    ankle       alpha = psi - phi              psi: the sole's angle (its tangent's, from +x)

A resting pad's sole lies on its segment: psi is that segment's angle. A swinging pad's sole turns from the
old segment's angle to the new one's (the least way round), shared among the swing's intervals in proportion to
the pad's travel over each and, within an interval, in proportion to the path parameter's progress through it
(its fraction of s), so it turns only while the pad moves. Angles are unwrapped, so every reference is
continuous; the robot rests where the plan rests (every knot stop-and-go; liftoff, touchdown and the ends
fly-through). ``speed`` plays the plan faster: simulated time t is plan time t * speed.
"""

import math
from dataclasses import dataclass

import numpy as np

from planner.plan.motion import intervals
from planner.plan.timing.law import timed_motion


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

    motion: object            # the `planner.plan.timing.law.TimedMotion` of the plan
    starts: np.ndarray        # (k + 1,) [s] each moving interval's start, then the end of the plan
    hip: np.ndarray           # (k, legs) [rad] each leg's angle at each interval's start, unwrapped along the plan
    sole: np.ndarray          # (k, legs, 2) [rad] each sole's angle at the interval's start, and its turn over it
    loaded: np.ndarray        # (k, legs) bool: the pad rests on its foothold over the interval
    phases: np.ndarray        # (k,) the phase of each interval (its end knot's)
    stays: tuple              # every `Stay`, per leg in time order
    forces: np.ndarray        # (knots, legs, 2) [N] the terrain's force on each pad at each plan knot (`nominal_forces`)

    @property
    def duration(self):
        """[s] the plan's climb time."""
        return self.motion.duration

    def interval_at(self, plan_t):
        """(m,) the moving interval the motion is on at each plan time of ``plan_t`` (the last one at and after
        the end)."""
        return self.motion.at(plan_t).moving

    def bodies(self, t, speed=1.0):
        """The planned bodies at simulated times ``t`` (m,) of the plan played ``speed`` times faster:
        (interval, positions, velocities, soles, sole rates): moving intervals (m,); base and pads
        (m, 1 + legs, 2) [m], [m/s]; sole angles and their rates (m, legs) [rad], [rad/s] (velocities per
        simulated second)."""
        state = self.motion.at(np.asarray(t, dtype=float) * speed)
        k = state.moving
        progress = state.s - state.interval           # the fraction of the interval's path parameter covered
        rate = state.s_dot * speed
        soles = self.sole[k, :, 0] + progress[:, None] * self.sole[k, :, 1]
        return k, state.positions, state.velocities * speed, soles, rate[:, None] * self.sole[k, :, 1]

    def contact_forces(self, t, speed=1.0):
        """(m, legs, 2) [N] the terrain's planned force on each pad at simulated times ``t``: `nominal_forces`
        interpolated in the plan's path parameter between its knots."""
        s = np.clip(self.motion.at(np.asarray(t, dtype=float) * speed).s, 0.0, len(self.forces) - 1.0)
        k = np.minimum(np.floor(s).astype(int), len(self.forces) - 2)
        share = (s - k)[:, None, None]
        return (1.0 - share) * self.forces[k] + share * self.forces[k + 1]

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
    """The `Reference` of a timed ``plan`` (a `planner.plan.document.Plan`) on its ``terrain`` (`models.Terrain`).
    Raises `planner.base.errors.PlanFileError` when the plan's samples carry no time law (`planner.plan.timing.law`)."""
    motion, motions = timed_motion(plan), intervals(plan)
    durations = [interval["duration"] for interval in plan.timing["intervals"]]
    moving = [motions[k] for k in motion.moving]
    origin = np.array([np.vstack([m.base[0], m.pads[0]]) for m in moving])
    delta = np.array([np.vstack([m.base[1], m.pads[1]]) for m in moving]) - origin
    legs = origin.shape[1] - 1
    loaded = np.array([[leg in m.loaded for leg in range(legs)] for m in moving], dtype=bool)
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
    return Reference(motion=motion, starts=np.concatenate([[0.0], np.cumsum([durations[k] for k in motion.moving])]),
                     hip=hip, sole=sole, loaded=loaded, phases=np.array([m.end[0] for m in moving]),
                     stays=tuple(stays), forces=nominal_forces(plan, legs))


def nominal_forces(plan, legs):
    """(knots, legs, 2) [N] the terrain's force on each pad at every knot of ``plan`` under gravity alone: the
    mean of the stored forces over the box's vertices (Or & Rimon eq. 1 is linear in the wrench and the friction
    cones are convex, so for the symmetric box the mean balances the weight inside the cones; it keeps the
    plan's internal squeeze). At a touchdown knot, the touchdown instant's (the arriving pad still carries
    nothing: it takes its load over the next interval); an unloaded pad's force is 0."""
    out = np.zeros((len(plan.knots), legs, 2))
    for g, (p, _, knot) in enumerate(plan.knots):
        contacts = [c.leg for c in knot.contacts]
        forces = knot.forces
        if knot.touchdown and knot.touchdown_forces is not None:
            swung = plan.phases[p - 1].swing_leg
            contacts, forces = [leg for leg in contacts if leg != swung], knot.touchdown_forces
        mean = np.mean(np.asarray(forces, dtype=float), axis=0)      # (contacts, 2)
        out[g, contacts] = mean
    return out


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
