"""Timed plans (planner/plan/timing): fly-through against stop-and-go, our minimum-jerk durations against the
time-optimal ones, and toppra's cost.

The default plan (zigzag_30, with its reserve and limits) timed both ways in one run: the fly-through profile
(`planner.plan.timing.optimal`, at rest at liftoff and touchdown only) against the stop-and-go profile of the same path
and budget, both its minimum-jerk intervals (``profile = "stop-and-go"``) and the time-optimal rest-to-rest
motion at every knot (`optimal_timing` without blends); issue 26's goal is fly-through <= 0.6 x stop-and-go.

Per moving knot interval of the default plan timed stop-and-go by its box alone (no external part, no limits:
`test_timing_toppra.box_only`), the time-optimal rest-to-rest duration under the
same inertial-wrench box comes two ways: toppra (TOPP-RA) on the straight path of the stacked mass positions,
the box written from the physics as a ``SecondOrderConstraint`` (the model of tests/plan/test_timing_toppra.py,
shared with this module), and the bang-bang closed form ``sqrt(2 (a + d) / (a d))`` on
`models.inertial.acceleration_interval`'s [-d, a]. The quintic is slower by design: its ratio to the optimum
is ``sqrt(P max(a, d) / (2 (a + d)))``, sqrt(10 / sqrt(3)) / 2 = 1.2014 for a = d.

What timing adds to ``climb plan`` on the default scenario: timing the plan (`planner.plan.timing.time_plan`),
checking its trajectory in the verification (`planner.verify.timing`: a verification with and without the
trajectory) and writing the samples
into the plan file, each a median of several runs, against the median wall time of the whole process
(`bench.bench_planner`); the issue's budget is 20 %.
"""

import dataclasses
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bench.bench_planner import _process
from bench.harness import Result, at_least, at_most, median_seconds
from planner.inputs.scenario import load_scenario
from planner.nlp.solve import solve
from planner.plan.document import plan_from_solution
from planner.plan.motion import intervals
from planner.plan.timing import STOP_AND_GO, optimal_timing, time_plan
from planner.plan.timing.durations import moves
from planner.plan.timing.profile import PEAK_ACCELERATION
from planner.verify.knots import verify_plan

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = ROOT / "scenarios" / "zigzag_30.toml"
sys.path.insert(0, str(ROOT / "tests"))      # tests/plan/test_timing_toppra.py: the toppra model, shared with the test

from test_timing_toppra import (GRIDPOINTS, box_constraint, box_only, compare, straight_path,  # noqa: E402
                                time_optimal)


def _spread(values):
    return f"min {min(values):.4f}, max {max(values):.4f}"


def _paired_difference(with_timing, without, rounds=9):
    """[s] median over alternating rounds of the time of ``with_timing`` minus that of ``without`` (a shared,
    noisy machine drifts less within a pair than between two series)."""
    differences = []
    for _ in range(rounds):
        start = time.perf_counter()
        with_timing()
        middle = time.perf_counter()
        without()
        differences.append((middle - start) - (time.perf_counter() - middle))
    return statistics.median(differences)


def _timing_share(plan, scenario):
    """(seconds timing adds to `climb plan`, the process's median wall time, note)."""
    timed = median_seconds(lambda: time_plan(plan, scenario), repeat=5)
    untimed = dataclasses.replace(plan, timing=None, trajectory=None)
    checked = _paired_difference(lambda: verify_plan(plan), lambda: verify_plan(untimed))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "plan.json"
        extra = _paired_difference(lambda: plan.write(path), lambda: untimed.write(path))
    (process, _), _ = _process(repeat=3)
    note = (f"time_plan {timed * 1e3:.0f} ms + trajectory check {checked * 1e3:.0f} ms + writing the samples "
            f"{extra * 1e3:.0f} ms, of the {process:.2f} s process (median of 3)")
    return timed + checked + extra, process, note


def _profiles(plan, scenario):
    """The bench rows of the default plan's climb time, fly-through against stop-and-go (module docstring)."""
    stop = dataclasses.replace(scenario, timing=dataclasses.replace(scenario.timing, profile=STOP_AND_GO))
    fly, quintic = plan.timing["total"], time_plan(plan, stop)[0]["total"]
    optimal = optimal_timing(plan, stop)[0]["total"]
    note = f"fly-through {fly:.2f} s, stop-and-go {quintic:.2f} s (minimum-jerk), {optimal:.2f} s (time-optimal)"
    return [at_most("fly-through / stop-and-go (minimum-jerk), default plan", fly / quintic, "x", 0.6, note=note),
            at_most("fly-through / stop-and-go (time-optimal at every knot), default plan", fly / optimal, "x", 0.6,
                    note="the same path, budget and limits; rests at liftoff and touchdown against rests at every knot")]


def run():
    scenario = load_scenario(DEFAULT)
    plan = plan_from_solution(solve(scenario))
    added, process, share_note = _timing_share(plan, scenario)
    profiles = _profiles(plan, scenario)
    scenario = box_only(scenario, STOP_AND_GO)
    timing, trajectory = time_plan(plan, scenario)
    plan = dataclasses.replace(plan, timing=timing, trajectory=trajectory)
    comparisons = compare(plan, scenario)
    n = len(comparisons)
    toppra_ratio = [c.quintic / c.toppra for c in comparisons]
    closed_ratio = [c.quintic / c.closed_form for c in comparisons]
    toppra_over_closed = [c.toppra / c.closed_form for c in comparisons]
    symmetric = np.sqrt(PEAK_ACCELERATION) / 2

    constraint = box_constraint(scenario)
    paths = [straight_path(m) for m in intervals(plan) if moves(m)]
    one = median_seconds(lambda: time_optimal(paths[0], constraint), repeat=7, number=3)
    whole = median_seconds(lambda: [time_optimal(p, constraint) for p in paths], repeat=3, number=1)
    note = f"{n} moving intervals of zigzag_30, all limited by the inertial budget" if all(
        c.limited_by.startswith("inertial budget") for c in comparisons) else f"{n} moving intervals of zigzag_30"
    return profiles + [
        at_least("quintic / time-optimal (toppra), median", statistics.median(toppra_ratio), "x", 1.0,
                 note=f"{note}; {_spread(toppra_ratio)}; {symmetric:.4f} when a = d"),
        at_least("quintic / time-optimal (closed-form bang-bang), median", statistics.median(closed_ratio), "x", 1.0,
                 note=f"{_spread(closed_ratio)}; expected sqrt(P max(a, d) / (2 (a + d))) on every interval"),
        at_most("toppra / closed form, max", max(toppra_over_closed), "x", 1.001,
                note=f"{GRIDPOINTS} gridpoints; min {min(toppra_over_closed):.7f}, max {max(toppra_over_closed):.7f}"),
        Result("toppra time-optimal parameterisation, one interval", one * 1e3, "ms",
               note=f"{GRIDPOINTS} gridpoints, Seidel LP, dof {paths[0].dof}, box as a SecondOrderConstraint"),
        Result(f"toppra, all {len(paths)} moving intervals of the plan", whole, "s",
               note="about 2/3 of it toppra evaluating the Python inverse dynamics at the gridpoints, 1/4 its LPs"),
        at_most("timing's share of the default `climb plan` process", 100.0 * added / process, "%", 20.0,
                note=share_note),
    ]
