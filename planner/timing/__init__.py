"""Timed plans: how long every knot interval takes, and the dense trajectory a robot controller runs.

Owns the velocity profile (`profile`), the minimum duration of every interval from the inertial-wrench
budget and the speed and acceleration limits (`durations`), and the samples of the plan file's
``trajectory`` (`trajectory`). It reads a `planner.plan.Plan`'s knots and the scenario; it never touches
the NLP or CasADi, and the NLP never sees time: the path is planned quasi-statically, then timed.

The model (README, "Timing"): between consecutive knots every body moves on its straight line
(`planner.motion`) with one common minimum-jerk profile, at rest at every knot. The inertial wrench of
the moving masses plus the external part of the box (``[disturbance] external_p, external_q``) must
stay, in Or & Rimon's homogeneous coordinates, inside the box the plan is robust for
(`models.inertial`); so the part of the box that is not external is the inertial budget.
"""

from ..motion import intervals
from .durations import interval_timings, phase_durations
from .profile import PROFILE
from .trajectory import Samples, encode_samples, trajectory_samples

__all__ = ["PROFILE", "Samples", "encode_samples", "interval_timings", "phase_durations", "trajectory_samples",
           "time_plan"]

MAX_SAMPLES = 1_000_000   # trajectory samples of one plan


def time_plan(plan, scenario):
    """``(timing, trajectory)`` dicts of the plan file for ``plan`` (untimed: ``(timing, None)`` with a reason)."""
    motions = intervals(plan)
    timings = interval_timings(motions, scenario)
    total = sum(t.duration for t in timings)
    timing = {
        "profile": PROFILE,
        "intervals": [{"start": list(m.start), "end": list(m.end), "duration": t.duration,
                       "limited_by": t.limited_by} for m, t in zip(motions, timings)],
        "phases": phase_durations(plan, motions, timings),
        "total": total,
        "untimed": None,
    }
    untimed = next((t.untimed for t in timings if t.untimed), None)
    samples_needed = total * scenario.timing.rate + len(motions) + 1
    if untimed is None and samples_needed > MAX_SAMPLES:
        untimed = (f"the climb takes {total:.4g} s: {samples_needed:.3g} samples at timing.rate = "
                   f"{scenario.timing.rate:g} Hz exceed {MAX_SAMPLES:g}; lower timing.rate")
    if untimed is not None:
        timing.update(total=None, untimed=untimed)
        return timing, None
    return timing, {"rate": scenario.timing.rate, "samples": trajectory_samples(motions, timings, scenario)}
