"""The planner on a corpus of seeded random scenarios (issue 10, "converge on terrains nobody tuned for").

`tests/random_scenarios.py` draws zigzags, irregular polylines and stairs with random masses, pads,
reach, box, swings and equilibrium mode; every scenario goes through `planner.strategy.attempts.plan_scenario`,
what `climb plan` runs. Each ends in one of:

- *planned*: an attempt gave a plan that `planner.verify.knots` accepts;
- *certified infeasible*: an `InfeasibleError` before any solve (`planner.nlp.certificates`, Prop. 5.1);
- *unknown*: no attempt verified, and no certificate says there is no plan;
- *crashed*: anything else raised (a bug; the row says what).

The issue's target is a plan for at least 98 % of the feasible scenarios. Feasibility of an unknown
scenario is established by the multi-start oracle (`random_scenarios.oracle_start`: starts the planner
does not try, twice its iterations), whose findings live in tests/corpus_oracle.json: the start that
verified for every feasible one (re-solved and re-verified here, one solve each: nothing is taken on
trust) and the unknown ones no start could plan. The target row divides the planned scenarios by the
planned plus the oracle's feasible ones; an unknown scenario the file does not list (the planner
changed since it was written) is counted apart, and ``make corpus-oracle`` searches them again
(`write_oracle`, about 20 minutes). The lower bound over every scenario not certified infeasible is
reported too. Times are the whole ``plan_scenario`` call, solver builds included (a new problem
structure builds its solver once).
"""

import json
import statistics
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

from bench.harness import Result, at_least, at_most

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))      # tests/random_scenarios.py, shared with tests/strategy/test_corpus.py

import random_scenarios  # noqa: E402
from random_scenarios import (CERTIFIED, KINDS, ORACLE_MAX_ITER, ORACLE_STARTS, PLANNED, UNKNOWN, Case,  # noqa: E402
                              kind_of, load_text, oracle_start, plan_case, random_scenario, solves_from)

from planner.base.atomic import write_atomically  # noqa: E402

ORACLE = ROOT / "tests" / "corpus_oracle.json"

COUNT = 150          # scenarios: seeds 0 .. COUNT - 1, the kinds in turn
MAX_SWINGS = 6       # gait.swings is drawn in 1 .. MAX_SWINGS
CRASHED = "crashed"
TARGET = 98.0        # [%] planned share of the scenarios not certified infeasible (issue 10)
GIVE_UP_P90 = 30.0   # [s CPU] 90th percentile of the time to give up (issue 31)


def run_corpus(count=COUNT, seed=0, max_swings=MAX_SWINGS):
    """The `Case` of every corpus scenario; an unexpected exception becomes a CRASHED case naming it."""
    cases = []
    for name, text in random_scenarios.corpus(count, seed=seed, max_swings=max_swings):
        start, cpu = time.perf_counter(), time.process_time()
        try:
            cases.append(plan_case(name, text))
        except Exception as error:   # a bug in the planner: record it, the other scenarios still run
            case_seed = int(name.rsplit("_", 1)[1])
            cases.append(Case(name, kind_of(case_seed), case_seed, CRASHED, 0, time.perf_counter() - start,
                              time.process_time() - cpu, None, (), f"{type(error).__name__}: {error}"))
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
    iterations, times, cpu = [c.iterations for c in planned], [c.wall_s for c in planned], [c.cpu_s for c in planned]
    note = f"{len(planned)} planned scenarios, every attempt counted"
    return [
        Result(f"{label}: Ipopt iterations to a plan, median", _median(iterations), "iterations", note=note),
        Result(f"{label}: Ipopt iterations to a plan, 90th percentile", _p90(iterations), "iterations", note=note),
        Result(f"{label}: time to a plan, median", _median(times), "s", note=f"{note}; builds included"),
        Result(f"{label}: time to a plan, 90th percentile", _p90(times), "s", note=f"{note}; builds included"),
        Result(f"{label}: CPU time to a plan, median", _median(cpu), "s CPU", note=note),
        Result(f"{label}: CPU time to a plan, 90th percentile", _p90(cpu), "s CPU", note=note),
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


def _oracle_rows(cases):
    """The target row: planned among the feasible (planned, or planned by the oracle's recorded start)."""
    oracle = json.loads(ORACLE.read_text())
    unknown = [c for c in cases if c.outcome in (UNKNOWN, CRASHED)]
    missed, infeasible_unknown, unsearched = [], [], []
    for case in unknown:
        start = oracle["feasible"].get(case.name)
        if start is not None and solves_from(load_text(random_scenario(case.seed), case.name), start):
            missed.append(case.name)
        elif case.name in oracle["searched"]:
            infeasible_unknown.append(case.name)
        else:
            unsearched.append(case.name)
    planned = sum(c.outcome == PLANNED for c in cases)
    share = 100.0 * planned / (planned + len(missed)) if planned + len(missed) else float("nan")
    return [
        Result("feasible, missed by the planner (the oracle's start verifies)", len(missed), "scenarios",
               note=", ".join(missed) or "none"),
        Result("unknown, no oracle start plans them either", len(infeasible_unknown), "scenarios",
               note=f"{len(ORACLE_STARTS)} starts at {ORACLE_MAX_ITER} iterations each (tests/corpus_oracle.json)"),
        Result("unknown, not searched by the oracle", len(unsearched), "scenarios",
               note=(", ".join(unsearched) + "; run `make corpus-oracle`") if unsearched else "none"),
        at_least("planned share of the feasible scenarios", share, "%", TARGET,
                 f"{planned} planned / ({planned} planned + {len(missed)} feasible by the oracle only)"),
    ]


def write_oracle(path=ORACLE):
    """Run the corpus and the oracle on its unknown scenarios; write ``path`` atomically when all are done."""
    cases = run_corpus()
    feasible, searched = {}, []
    for case in cases:
        if case.outcome in (UNKNOWN, CRASHED):
            print(f"oracle: {case.name} ...", flush=True)
            start = oracle_start(load_text(random_scenario(case.seed), case.name))
            if start is None:
                searched.append(case.name)
            else:
                feasible[case.name] = start
    data = {"about": json.loads(path.read_text())["about"] if path.exists() else "",
            "corpus": {"count": COUNT, "seed": 0, "max_swings": MAX_SWINGS},
            "starts": [list(s) for s in ORACLE_STARTS], "max_iter": ORACLE_MAX_ITER,
            "feasible": feasible, "searched": searched}
    write_atomically(path, json.dumps(data, indent=1) + "\n")
    print(f"{path}: {len(feasible)} feasible, {len(searched)} searched without a plan")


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
        *_oracle_rows(cases),
        Result("planned share of scenarios not certified infeasible", share, "%",
               note=f"{share_note}; a lower bound of the share of feasible ones"),
    ]
    rows += _distribution_rows("all kinds", cases)
    unknown = [c for c in cases if c.outcome == UNKNOWN]
    note = f"{len(unknown)} unknown scenarios, every attempt tried"
    rows += [Result("all kinds: time to give up (unknown), median", _median([c.wall_s for c in unknown]), "s",
                    note=note),
             Result("all kinds: CPU time to give up (unknown), median", _median([c.cpu_s for c in unknown]), "s CPU",
                    note=note),
             at_most("all kinds: CPU time to give up (unknown), 90th percentile", _p90([c.cpu_s for c in unknown]),
                     "s CPU", GIVE_UP_P90, note)]
    for kind in KINDS:
        mine = [c for c in cases if c.kind == kind]
        kind_share, kind_note = _share(mine)
        rows.append(Result(f"{kind}: planned share of scenarios not certified infeasible", kind_share, "%",
                           note=f"{len(mine)} scenarios: {kind_note}"))
        rows += _distribution_rows(kind, mine)
    return rows + _case_rows(cases)


def _certificate(case):
    """The condition a certificate names (`planner.nlp.certificates`, `planner.nlp.solve.check_normals`)."""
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


if __name__ == "__main__":
    if sys.argv[1:] != ["--oracle"]:
        sys.exit("usage: python -m bench.bench_corpus --oracle   (rewrites tests/corpus_oracle.json)")
    write_oracle()
