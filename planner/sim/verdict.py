"""The verdict of a simulated run: stated thresholds on the measured quantities (`planner.sim.measure`).

A run has *executed* the plan when no check fails; otherwise the first failure (in time) names its phase,
time, pad and what failed. Falls end the evaluation: nothing after the first one counts (MuJoCo does not
stop a robot from tumbling on, but what it does then says nothing about the plan).

============  ====  ==========================================================================================
check         fall  fails when, and why that threshold
============  ====  ==========================================================================================
base_error          |base - planned| > `BASE_TOLERANCE` (2 cm): the robot is no longer where the plan has it
base_angle          |base angle| > `ANGLE_TOLERANCE` outside swings: 2 cm at a 1 m leg, the base tolerance
rotation            during a swing, |base angle - its value at liftoff| > theta_max, the Lemma 6.2 bound of
                    the scenario's sliding tolerance for the measured footprints at liftoff
travel              a resting footprint moved along its segment by more than stability.sliding_tolerance:
                    the bounded-sliding promise (Lemmas 6.1-6.2) broken
slip                a resting sole slid on its segment by more than `SLIP_TOLERANCE` (1 cm). The plan's
                    equilibrium is frictional (Or & Rimon), so a sliding pad is a friction cone left. A
                    sticking pad creeps in MuJoCo (its friction has no position reference), measured at
                    0.6-1.8 mm over each shipped plan; a pad out of its cone slides centimetres. 1 cm is
                    half the base tolerance, so the slide is named before the base error it drags along
separation          a resting sole more than `SEPARATION_GAP` (1 mm) off its segment: the stance the plan
                    counts on lost a pad (a tipping body lifts one). Not checked on the interval into the
                    pad's own liftoff nor on the one out of its touchdown, where the plan takes its load to
                    nothing or from nothing (lambda = 0 at liftoff; the touchdown instant): a compliant robot
                    may lift it a little early, or, its body rocked by a swing, set it down a little late (the
                    gap at touchdown is reported, `planner.sim.report.swing_summaries`)
strike              a swinging pad touching the terrain between its lift and its landing interval
base_contact    x   the base touching the terrain (a MuJoCo contact)
base_low        x   the base's terrain distance below robot.base_clearance less the base tolerance
off_segment     x   a resting footprint past an end of its segment
sole_edge       x   a resting sole on the ground turned past the end of its arc: the pad stands on its edge
leg_depth       x   a leg's line more than `LEG_DEPTH` (5 mm) into the ground at a terrain corner. The plans'
                    legs are lines that may graze corners (distance 0), so the simulated ones pass corners at
                    the tracking error (at most 0.3 mm into a corner on the shipped plans)
============  ====  ==========================================================================================
"""

from dataclasses import dataclass

import numpy as np

BASE_TOLERANCE = 0.02     # [m]
ANGLE_TOLERANCE = 0.02    # [rad]
SLIP_TOLERANCE = 0.01     # [m]
SEPARATION_GAP = 1e-3     # [m]
LEG_DEPTH = 5e-3          # [m]

CHECKS = {   # name: (what fails, unit, ends the evaluation)
    "base_error": ("base error", "m", False),
    "base_angle": ("base angle", "rad", False),
    "rotation": ("rotation during the swing", "rad", False),
    "travel": ("footprint travel along its segment", "m", False),
    "slip": ("slip along its segment", "m", False),
    "separation": ("separation from its segment", "m", False),
    "strike": ("swinging pad touching the terrain", "", False),
    "base_contact": ("fall: the base touching the terrain", "", True),
    "base_low": ("fall: the base below its clearance", "m", True),
    "off_segment": ("fall: footprint off its segment", "m", True),
    "sole_edge": ("fall: pad on its sole's edge", "rad", True),
    "leg_depth": ("fall: leg into the terrain", "m", True),
}


@dataclass(frozen=True)
class Failure:
    """The first violation of one check (and pad)."""

    check: str                # a key of `CHECKS`
    index: int                # the record
    time: float               # [s] simulated, since the plan's clock started
    phase: int
    leg: int | None           # the pad, for the checks of a pad
    value: float              # the measured value there (its unit: CHECKS)
    limit: float

    @property
    def fall(self):
        return CHECKS[self.check][2]

    def describe(self):
        """One line: what failed, where and by how much."""
        what, unit, _ = CHECKS[self.check]
        pad = "" if self.leg is None else f" of leg {self.leg}'s pad"
        if self.check in ("strike", "base_contact"):
            return f"{what}{pad}"
        if self.check == "base_low":
            return f"{what}: {_amount(self.value, unit)} under robot.base_clearance (limit {_amount(self.limit, unit)})"
        return f"{what}{pad}: {_amount(self.value, unit)} (limit {_amount(self.limit, unit)})"


def _amount(value, unit):
    if unit == "m":
        return f"{value * 1e3:.3g} mm"
    return f"{value:.3g} {unit}".strip()


@dataclass(frozen=True)
class Verdict:
    """Every first failure in time order (the checks after the first fall left out), and the records evaluated."""

    failures: tuple
    evaluated: int            # records up to and including the first fall (all when none)

    @property
    def executed(self):
        return not self.failures

    @property
    def first(self):
        return self.failures[0] if self.failures else None


def check_series(m, scenario):
    """``{check: (values (m, k), limits (m, k), applies (m, k))}`` for every check of `CHECKS` on the `Measures`
    ``m`` (k = 1 for the checks of the robot, the legs for those of a pad); the check fails where it applies and
    ``values > limits``."""
    n, legs = m.loaded.shape
    swing = np.isfinite(m.rotation)
    resting = np.isfinite(m.travel)
    column = lambda a: np.asarray(a, dtype=float).reshape(n, 1)   # noqa: E731
    everywhere = np.ones((n, 1), dtype=bool)
    return {
        "base_error": (column(m.base_error), np.full((n, 1), BASE_TOLERANCE), everywhere),
        "base_angle": (column(np.abs(m.angle)), np.full((n, 1), ANGLE_TOLERANCE), column(~swing).astype(bool)),
        "rotation": (column(np.abs(np.nan_to_num(m.rotation))), column(np.nan_to_num(m.rotation_bound)),
                     column(swing).astype(bool)),
        "travel": (np.abs(np.nan_to_num(m.travel)), np.full((n, legs), scenario.stability.sliding_tolerance), resting),
        "slip": (np.abs(np.nan_to_num(m.slip)), np.full((n, legs), SLIP_TOLERANCE), resting),
        "separation": (np.nan_to_num(m.gap, nan=-np.inf), np.full((n, legs), SEPARATION_GAP), resting & ~m.handover),
        "strike": (m.strike.astype(float), np.full((n, legs), 0.5), np.ones((n, legs), dtype=bool)),
        "base_contact": (column(m.base_contact), np.full((n, 1), 0.5), everywhere),
        "base_low": (column(scenario.robot.base_clearance - m.base_height), np.full((n, 1), BASE_TOLERANCE),
                     everywhere),
        "off_segment": (np.nan_to_num(m.off_segment, nan=-np.inf), np.zeros((n, legs)), resting),
        "sole_edge": (np.abs(np.nan_to_num(m.sole_turn)), np.full((n, legs), m.sole_half_angle), resting & m.touching),
        "leg_depth": (m.leg_depth, np.full((n, legs), LEG_DEPTH), np.ones((n, legs), dtype=bool)),
    }


def verdict(m, scenario):
    """The `Verdict` of the `Measures` ``m``."""
    series = check_series(m, scenario)
    firsts = []
    for name, (values, limits, applies) in series.items():
        bad = applies & (values > limits)
        for k in range(bad.shape[1]):
            rows = np.flatnonzero(bad[:, k])
            if len(rows):
                i = int(rows[0])
                leg = None if bad.shape[1] == 1 else k
                firsts.append(Failure(name, i, float(m.time[i]), int(m.phase[i]), leg, float(values[i, k]),
                                      float(limits[i, k])))
    falls = [f.index for f in firsts if f.fall]
    end = min(falls) if falls else len(m.time) - 1
    kept = sorted((f for f in firsts if f.index <= end), key=lambda f: (f.index, list(CHECKS).index(f.check)))
    return Verdict(tuple(kept), end + 1)
