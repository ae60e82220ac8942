"""Timed plans: how long every knot interval takes, and the dense trajectory a robot controller runs.

Owns the velocity profile (`profile`), the minimum duration of every interval from the inertial-wrench
budget and the speed and acceleration limits (`durations`), and the samples of the plan file's
``trajectory`` (`trajectory`). It reads a `planner.plan.document.Plan`'s knots and the scenario; it never touches
the NLP or CasADi, and the NLP never sees time: the path is planned quasi-statically, then timed.

The model (docs/timing.md): the robot rests where the model needs it (liftoff, touchdown, the ends) and flies
through the other knots on blended corners at the fastest speed the constraints allow (`optimal`,
``timing.profile = "fly-through"``), or stops at every knot on minimum-jerk intervals (``"stop-and-go"``). The
inertial wrench of the moving masses plus the external part of the box (``[disturbance] external_p,
external_q``) must stay, in Or & Rimon's homogeneous coordinates, inside the box the plan is robust for
(`models.inertial`); so the part of the box that is not external is the inertial budget.
"""

from planner.plan.motion import intervals
from planner.plan.timing.durations import interval_timings, phase_durations
from planner.plan.timing.optimal import FLY_THROUGH, STOP_AND_GO, optimal_timing
from planner.plan.timing.profile import PROFILE
from planner.plan.timing.summary import motion_summary
from planner.plan.timing.trajectory import Samples, encode_samples, trajectory_samples

__all__ = ["FLY_THROUGH", "PROFILE", "STOP_AND_GO", "Samples", "encode_samples", "interval_timings", "optimal_timing",
           "motion_summary", "phase_durations", "trajectory_samples", "time_plan"]

MAX_SAMPLES = 1_000_000   # trajectory samples of one plan


def time_plan(plan, scenario):
    """``(timing, trajectory)`` dicts of the plan file for ``plan`` under ``scenario.timing.profile`` (untimed:
    ``(timing, None)`` with a reason): the time-optimal fly-through (`optimal_timing`), or stop-and-go on
    minimum-jerk intervals (`interval_timings`)."""
    if scenario.timing.profile == FLY_THROUGH:
        timing, motion = optimal_timing(plan, scenario)
    else:
        timing, motion = _stop_and_go(plan, scenario)
    if motion is not None and len(motion[0]) > MAX_SAMPLES:
        timing.update(total=None, untimed=(f"the climb takes {timing['total']:.4g} s: {len(motion[0]):.3g} samples "
                                           f"at timing.rate = {scenario.timing.rate:g} Hz exceed {MAX_SAMPLES:g}; "
                                           f"lower timing.rate"))
        motion = None
    if scenario.motion_budget is not None:
        budget = scenario.motion_budget
        timing["inertial_budget"] = {"p": list(budget.p), "q": list(budget.q)}
    if motion is None:
        return timing, None
    samples, velocity, acceleration = motion
    timing.update(motion_summary(scenario, samples.t, samples.positions, velocity, acceleration))
    return timing, {"rate": scenario.timing.rate, "samples": samples}


def _stop_and_go(plan, scenario):
    motions = intervals(plan)
    timings = interval_timings(motions, scenario)
    timing = {
        "profile": STOP_AND_GO, "description": PROFILE,
        "intervals": [{"start": list(m.start), "end": list(m.end), "duration": t.duration,
                       "limited_by": t.limited_by} for m, t in zip(motions, timings)],
        "phases": phase_durations(plan, motions, timings),
        "total": sum(t.duration for t in timings),
        "untimed": None,
        "blends": [0.0] * (len(motions) + 1),
    }
    untimed = next((t.untimed for t in timings if t.untimed), None)
    samples_needed = timing["total"] * scenario.timing.rate + len(motions) + 1
    if untimed is None and samples_needed > MAX_SAMPLES:
        untimed = (f"the climb takes {timing['total']:.4g} s: {samples_needed:.3g} samples at timing.rate = "
                   f"{scenario.timing.rate:g} Hz exceed {MAX_SAMPLES:g}; lower timing.rate")
    if untimed is not None:
        timing.update(total=None, untimed=untimed)
        return timing, None
    return timing, trajectory_samples(motions, timings, scenario)
