"""The shortest duration of every knot interval: the inertial-wrench budget and the speed and acceleration limits.

On an interval every mass j moves by ``Delta_j`` along its straight line at the common path parameter
of the minimum-jerk profile (`planner.plan.timing.profile`), so its acceleration is ``Delta_j sigma''(tau) / T^2``
and the common path acceleration ``u = sigma'' / T^2`` ranges over ``+-PEAK_ACCELERATION / T^2``. The
inertial wrench stays in the box for every external vertex exactly when u stays in the interval of
`models.inertial.acceleration_interval` (independent of where on the line the bodies are), so

    T >= sqrt(PEAK_ACCELERATION / min(u_max, -u_min))                     the inertial budget
    T >= PEAK_SPEED |Delta| / v_max,   T >= sqrt(PEAK_ACCELERATION |Delta| / a_max)   base, swinging pad

and the interval's duration is the largest of these lower bounds: the minimum for this profile, exact.
"""

import math
from dataclasses import dataclass

import numpy as np

from models.inertial import acceleration_interval

from planner.plan.timing.profile import PEAK_ACCELERATION, PEAK_SPEED

STILL = 1e-12    # [m] a body that moves less than this does not move


@dataclass(frozen=True)
class IntervalTiming:
    """The timing of one knot interval."""

    duration: float           # [s] its minimum duration; 0 when nothing moves, inf when untimed
    limited_by: str           # what sets it: "inertial budget (q_hi)", "timing.max_base_speed", "no motion", ...
    untimed: str | None       # why no finite duration exists (the box leaves no budget), else None


def masses_of(robot):
    """[kg] the point masses of the timed body: the base, then one pad per leg (the COM formula's)."""
    return np.array([robot.base_mass] + [robot.pad_mass] * robot.legs)


def external_vertices(scenario):
    """[(p_e, q_e)] the corners of the box's external part the motion leaves (`Scenario.motion_external`: [disturbance]
    external_p, external_q, or more where the plan's motion takes less than the whole inertial budget)."""
    external = scenario.motion_external
    return [(p, q) for p in external.p for q in external.q]


def displacement(interval):
    """(start positions, displacements) of the masses of `masses_of` over ``interval``: (legs + 1, 2) each [m]."""
    start = np.vstack([interval.base[0], interval.pads[0]])
    return start, np.vstack([interval.base[1], interval.pads[1]]) - start


def moves(interval):
    """Whether any body moves over ``interval`` by STILL or more (an interval that does not takes no time)."""
    return np.abs(displacement(interval)[1]).max() >= STILL


def interval_timings(motions, scenario):
    """The `IntervalTiming` of every `planner.plan.motion.Interval` of ``motions``."""
    masses = masses_of(scenario.robot)
    vertices = external_vertices(scenario)
    return [_timing(interval, masses, vertices, scenario) for interval in motions]


def _timing(interval, masses, vertices, scenario):
    if not moves(interval):
        return IntervalTiming(0.0, "no motion", None)
    start, delta = displacement(interval)
    total = masses.sum()
    com = masses @ start / total
    arms = start - com
    eta = float(masses @ (arms[:, 0] * delta[:, 1] - arms[:, 1] * delta[:, 0])) / total
    box = scenario.disturbance
    allowed = acceleration_interval(masses @ delta / total, eta, box.p, box.q, vertices, scenario.gravity)
    budget = min(allowed.upper, -allowed.lower)
    side = allowed.binding_upper if allowed.upper <= -allowed.lower else allowed.binding_lower
    if budget <= 0:
        return IntervalTiming(math.inf, f"inertial budget ({side})", (
            f"phase {interval.end[0]} knot {interval.end[1]}: the box leaves no inertial budget on its {side} side "
            f"(disturbance.{side[0]} reaches disturbance.external_{side[0]}), so this motion cannot accelerate at "
            f"all; widen disturbance.{side[0]} beyond the external part"))
    bounds = [(math.sqrt(PEAK_ACCELERATION / budget) if math.isfinite(budget) else 0.0, f"inertial budget ({side})")]
    timing = scenario.timing
    for name, distance in (("base", float(np.hypot(*delta[0]))), ("pad", float(np.hypot(*delta[1:].T).max()))):
        speed, acceleration = getattr(timing, f"max_{name}_speed"), getattr(timing, f"max_{name}_acceleration")
        bounds.append((PEAK_SPEED * distance / speed, f"timing.max_{name}_speed"))
        bounds.append((math.sqrt(PEAK_ACCELERATION * distance / acceleration), f"timing.max_{name}_acceleration"))
    duration, limited_by = max(bounds)
    return IntervalTiming(duration, limited_by, None)


def phase_durations(plan, motions, timings):
    """``[{"kind", "swing_leg", "duration"}]`` per phase: the intervals that end at one of its knots."""
    durations = [0.0] * len(plan.phases)
    for interval, timing in zip(motions, timings):
        durations[interval.end[0]] += timing.duration
    return [{"kind": phase.kind, "swing_leg": phase.swing_leg, "duration": d}
            for phase, d in zip(plan.phases, durations)]
