"""The planner on a corpus of seeded random scenarios (issue 10, "converge on terrains nobody tuned for").

`tests/random_scenarios.py` draws zigzags, irregular polylines and stairs with random masses, pads,
reach, box, swings and equilibrium mode; every scenario goes through `planner.strategy.plan_scenario`,
what `climb plan` runs. Each ends in one of:

- *planned*: an attempt gave a plan that `planner.verify` accepts;
- *certified infeasible*: an `InfeasibleError` before any solve (`planner.certificates`, Prop. 5.1);
- *unknown*: no attempt verified, and no certificate says there is no plan;
- *crashed*: anything else raised (a bug; the row says what).

The issue's target is a plan for at least 98 % of the feasible scenarios. Which of the unknown ones
are feasible nobody knows, so the row divides by every scenario not certified infeasible (planned,
unknown and crashed): a lower bound of the share the target speaks of. Times are the whole
``plan_scenario`` call, solver builds included (a new problem structure builds its solver once).
"""

import statistics
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

from bench.harness import Result, at_least, at_most

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))      # tests/random_scenarios.py, shared with tests/test_corpus.py

import random_scenarios  # noqa: E402
from random_scenarios import CERTIFIED, KINDS, PLANNED, UNKNOWN, Case, kind_of, plan_case  # noqa: E402

COUNT = 150          # scenarios: seeds 0 .. COUNT - 1, the kinds in turn
MAX_SWINGS = 6       # gait.swings is drawn in 1 .. MAX_SWINGS
CRASHED = "crashed"
TARGET = 98.0        # [%] planned share of the scenarios not certified infeasible (issue 10)


def run_corpus(count=COUNT, seed=0, max_swings=MAX_SWINGS):
    """The `Case` of every corpus scenario; an unexpected exception becomes a CRASHED case naming it."""
    cases = []
    for name, text in random_scenarios.corpus(count, seed=seed, max_swings=max_swings):
        start = time.perf_counter()
        try:
            cases.append(plan_case(name, text))
        except Exception as error:   # a bug in the planner: record it, the other scenarios still run
            case_seed = int(name.rsplit("_", 1)[1])
            cases.append(Case(name, kind_of(case_seed), case_seed, CRASHED, 0, time.perf_counter() - start, None,
                              (), f"{type(error).__name__}: {error}"))
    return cases


def _p90(values):
    return float(np.percentile(values, 90)) if values else float("nan")


def _median(values):
    return statistics.median(values) if values else float("nan")


def _counts(cases):
    counts = Counter(c.outcome for c in cases)
    return {outcome: counts.get(outcome, 0) for outcome in (PLANNED, CERTIFIED, UNKNOWN, CRASHED)}


def _share(cases):
    """[%] planned among the cases not certified infeasible, and the note of the counts."""
    counts = _counts(cases)
    open_ = counts[PLANNED] + counts[UNKNOWN] + counts[CRASHED]
    share = 100.0 * counts[PLANNED] / open_ if open_ else float("nan")
    note = (f"{counts[PLANNED]} planned / ({counts[PLANNED]} planned + {counts[UNKNOWN]} unknown"
            f"{f' + {counts[CRASHED]} crashed' if counts[CRASHED] else ''}); "
            f"{counts[CERTIFIED]} certified infeasible left out")
    return share, note


def _distribution_rows(label, cases):
    """Median and 90th percentile of Ipopt iterations and wall time of the planned ``cases``."""
    planned = [c for c in cases if c.outcome == PLANNED]
    iterations, times = [c.iterations for c in planned], [c.wall_s for c in planned]
    note = f"{len(planned)} planned scenarios, every attempt counted"
    return [
        Result(f"{label}: Ipopt iterations to a plan, median", _median(iterations), "iterations", note=note),
        Result(f"{label}: Ipopt iterations to a plan, 90th percentile", _p90(iterations), "iterations", note=note),
        Result(f"{label}: time to a plan, median", _median(times), "s", note=f"{note}; builds included"),
        Result(f"{label}: time to a plan, 90th percentile", _p90(times), "s", note=f"{note}; builds included"),
    ]


def _case_rows(cases):
    """One row per unknown or crashed case: its iterations and the first attempt's failure."""
    rows = []
    for c in cases:
        if c.outcome == UNKNOWN:
            rows.append(Result(f"unknown: {c.name}", c.iterations, "iterations",
                               note=f"{c.wall_s:.1f} s, {len(c.attempts)} attempts; first: "
                                    f"{c.message.replace('|', '/')[:240]}"))
        elif c.outcome == CRASHED:
            rows.append(Result(f"crashed: {c.name}", c.wall_s, "s", note=c.message.replace("|", "/")[:240]))
    return rows


def run() -> list[Result]:
    start = time.perf_counter()
    cases = run_corpus()
    elapsed = time.perf_counter() - start
    counts = _counts(cases)
    share, share_note = _share(cases)
    attempts = Counter(c.attempt for c in cases if c.outcome == PLANNED)
    rows = [
        Result("corpus scenarios", len(cases), "scenarios",
               note=f"seeds 0-{len(cases) - 1}, kinds {', '.join(KINDS)} in turn, 1-{MAX_SWINGS} swings; "
                    f"whole corpus {elapsed:.0f} s"),
        Result("planned", counts[PLANNED], "scenarios",
               note=", ".join(f"{n} by attempt '{a}'" for a, n in attempts.most_common())),
        Result("certified infeasible", counts[CERTIFIED], "scenarios",
               note=", ".join(f"{n} {f}" for f, n in Counter(_certificate(c) for c in cases
                                                            if c.outcome == CERTIFIED).most_common())),
        Result("unknown (no plan, no certificate)", counts[UNKNOWN], "scenarios"),
        at_most("crashed (an exception other than InfeasibleError)", counts[CRASHED], "scenarios", 0),
        Result("planned share of all scenarios", 100.0 * counts[PLANNED] / len(cases), "%"),
        at_least("planned share of scenarios not certified infeasible", share, "%", TARGET,
                 f"{share_note}; a lower bound of the share of feasible ones"),
    ]
    rows += _distribution_rows("all kinds", cases)
    unknown = [c.wall_s for c in cases if c.outcome == UNKNOWN]
    rows.append(Result("all kinds: time to give up (unknown), median", _median(unknown), "s",
                       note=f"{len(unknown)} unknown scenarios, every attempt tried"))
    for kind in KINDS:
        mine = [c for c in cases if c.kind == kind]
        kind_share, kind_note = _share(mine)
        rows.append(Result(f"{kind}: planned share of scenarios not certified infeasible", kind_share, "%",
                           note=f"{len(mine)} scenarios: {kind_note}"))
        rows += _distribution_rows(kind, mine)
    return rows + _case_rows(cases)


def _certificate(case):
    """The condition a certificate names (`planner.certificates`, `planner.solve.check_normals`)."""
    message = case.message
    if "positively span" in message:
        return "contact normals"
    if "parallel normals" in message:
        return "parallel normals"
    condition = message.split("; ", 1)[-1]
    for key in ("kappa_G", "robust equilibrium", "strong equilibrium"):
        if condition.startswith(key):
            return key
    return "other"
