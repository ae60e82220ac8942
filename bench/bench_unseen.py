"""The planner on the frozen corpus nobody tuned on (issue 31): `bench/unseen_corpus.py`, seeds 310000-310059.

The generator and its seeds were committed before any change of the planner's attempts was tried, and the
attempts were chosen on `tests/random_scenarios.py` only: this module is the one look at the unseen
scenarios, and its numbers are what the planner does on terrain it was not fitted to. Every scenario goes
through `planner.strategy.attempts.plan_scenario`, what `climb plan` runs, and ends in one of:

- *refused*: `planner.inputs.scenario` refused the file (exit 2) before any solve, naming the key;
- *planned*: an attempt verified; the plan file is written and `climb verify PLAN --scenario FILE` (a
  separate process) must accept it;
- *certified infeasible*: an `InfeasibleError` (exit 3, "no plan exists");
- *unknown*: no attempt verified and no certificate applies;
- *crashed*: anything else (a bug).

Known feasible are the planned ones and the unknown ones that the *oracle* plans: a multi-start the planner
does not run, `ORACLE_STARTS` (new footholds at 30, 50 and 70 % of their segments, COM guesses of 0.35-1.2
m, 1000 iterations), each from the guess and, in strong scenarios, weak first; its plan counts only when
`climb verify --scenario` accepts it. A certificate is *false* when a plan exists: every certified scenario
is solved again by the oracle (whose starts include the planner's first ones) with the first-liftoff
certificate switched off (`planner.nlp.solve.check_first_liftoff`); a plan that `climb verify` accepts there would
prove the certificate false (normals that cannot hold the robot, Prop. 5.1, stay refused). The scenarios are shared over
``BENCH_WORKERS`` processes (default 2), each with its checks; times are CPU seconds of the process that
planned the scenario (a loaded machine stretches the wall time, not the CPU time).
"""

import multiprocessing
import os
import tempfile
import time
from collections import Counter
from dataclasses import replace
from pathlib import Path

import numpy as np

import planner.nlp.solve
from bench.harness import Result, at_least, at_most, climb_process
from bench.unseen_corpus import SEEDS, corpus
from planner.base.errors import InfeasibleError, ScenarioError
from planner.inputs.scenario import load_scenario
from planner.nlp.solve import solve
from planner.plan.document import plan_from_solution
from planner.strategy.attempts import plan_scenario, weak_problem
from planner.verify.knots import verify_plan

ROOT = Path(__file__).resolve().parent.parent
REFUSED, PLANNED, CERTIFIED, UNKNOWN, CRASHED = "refused", "planned", "certified infeasible", "unknown", "crashed"
ORACLE_STARTS = tuple((fraction, height) for fraction in (0.3, 0.5, 0.7) for height in (0.35, 0.6, 0.9, 1.2))
ORACLE_MAX_ITER = 1000
TARGET = 98.0          # [%] planned share of the known-feasible scenarios
GIVE_UP_P90 = 30.0     # [s CPU] 90th percentile of the time to give up
WORKERS = int(os.environ.get("BENCH_WORKERS", "2"))   # processes the scenarios are shared over (2-core machines)


def _p90(values):
    return float(np.percentile(values, 90)) if values else float("nan")


def _median(values):
    return float(np.median(values)) if values else float("nan")


def _case(name, text, folder):
    """``{"name", "outcome", "cpu_s", "message", "attempt", "path", "plan"}`` of one scenario (module docstring)."""
    path = folder / f"{name}.toml"
    path.write_text(text)
    case = {"name": name, "path": path, "message": "", "attempt": None, "plan": None}
    started = time.process_time()
    try:
        scenario = load_scenario(path)
        outcome = plan_scenario(scenario)
        if outcome.plan is None:
            case.update(outcome=UNKNOWN, message=outcome.failure()[1].args[0])
        else:
            case.update(outcome=PLANNED, attempt=outcome.plan.solver["attempts"][-1]["name"], plan=outcome.plan)
    except ScenarioError as error:
        case.update(outcome=REFUSED, message=str(error))
    except InfeasibleError as error:
        case.update(outcome=CERTIFIED, message=str(error))
    except Exception as error:      # a bug: recorded, the other scenarios still run
        case.update(outcome=CRASHED, message=f"{type(error).__name__}: {error}")
    case["cpu_s"] = time.process_time() - started
    return case


def _climb_verify(plan, scenario_path, folder):
    """Whether ``climb verify PLAN --scenario FILE``, in its own process, accepts the plan."""
    plan_path = folder / f"{scenario_path.stem}.plan.json"
    plan.write(plan_path)
    return climb_process(["verify", str(plan_path), "--scenario", str(scenario_path)], ROOT).returncode == 0


def _oracle(scenario):
    """The first verified `Solution` of the oracle's starts (module docstring), or None."""
    limited = replace(scenario, solver=replace(scenario.solver, max_iter=ORACLE_MAX_ITER))
    for fraction, height in ORACLE_STARTS:
        guess = {"guess_height": height, "foothold_fraction": fraction}
        starts = [lambda: solve(limited, **guess)]
        if scenario.stability.equilibrium == "strong":
            starts.append(lambda: solve(limited, start=solve(weak_problem(limited), **guess)))
        for start in starts:
            solution = start()
            if verify_plan(plan_from_solution(solution, status="feasible")).ok:
                return solution
    return None


def _plan_despite_certificate(case, folder):
    """Whether the oracle, with the first-liftoff certificate switched off, plans a certified ``case`` and
    `climb verify --scenario` accepts the plan (module docstring)."""
    saved = planner.nlp.solve.check_first_liftoff
    planner.nlp.solve.check_first_liftoff = lambda *args: None
    try:
        solution = _oracle(load_scenario(case["path"]))
    except InfeasibleError:          # the contact normals (Prop. 5.1): not a certificate this check can doubt
        return False
    finally:
        planner.nlp.solve.check_first_liftoff = saved
    return solution is not None and _climb_verify(plan_from_solution(solution, status="feasible"), case["path"],
                                                  folder)


def _evaluate(named):
    """The record of one scenario ``(name, text)`` (`_case`), with what the checks of the module docstring found:
    ``rejected`` (a plan `climb verify --scenario` refuses), ``oracle`` (an unknown one the oracle plans), ``false``
    (a certified one planned with the certificate off). Runs in a worker process of its own folder."""
    name, text = named
    with tempfile.TemporaryDirectory(prefix="bench-unseen-") as tmp:
        folder = Path(tmp)
        case = _case(name, text, folder)
        case.update(rejected=case["outcome"] == PLANNED and not _climb_verify(case["plan"], case["path"], folder),
                    oracle=case["outcome"] == UNKNOWN and _oracle_verified(case, folder),
                    false=case["outcome"] == CERTIFIED and _plan_despite_certificate(case, folder))
    del case["plan"], case["path"]
    return case


def run() -> list[Result]:
    rows = []
    started = time.perf_counter()
    # one scenario per task, in corpus order; each worker's CPU times are its own (time.process_time)
    with multiprocessing.get_context("spawn").Pool(WORKERS) as pool:
        cases = list(pool.imap(_evaluate, corpus(), chunksize=1))
    elapsed = time.perf_counter() - started
    counts = Counter(c["outcome"] for c in cases)
    planned = [c for c in cases if c["outcome"] == PLANNED]
    rejected = [c["name"] for c in cases if c["rejected"]]
    oracle = [c["name"] for c in cases if c["oracle"]]
    false = [c["name"] for c in cases if c["false"]]
    unkeyed = [c["name"] for c in cases if c["outcome"] == REFUSED and "key '" not in c["message"]]
    share = 100.0 * len(planned) / (len(planned) + len(oracle)) if planned or oracle else float("nan")
    attempts = Counter(c["attempt"] for c in planned)
    plan_cpu = [c["cpu_s"] for c in planned]
    give_up = [c["cpu_s"] for c in cases if c["outcome"] == UNKNOWN]
    rows += [
        Result("unseen corpus scenarios", len(cases), "scenarios",
               note=f"bench/unseen_corpus.py, seeds {SEEDS.start}-{SEEDS.stop - 1}, frozen before tuning and reported "
                    f"here once (never tuned on); whole corpus with its checks {elapsed:.0f} s wall on {WORKERS} "
                    f"worker processes"),
        Result("refused before solving (bad input, exit 2)", counts[REFUSED], "scenarios",
               note="; ".join(c["message"][:160] for c in cases if c["outcome"] == REFUSED) or "none"),
        at_most("refused without naming a key", len(unkeyed), "scenarios", 0, ", ".join(unkeyed) or "none"),
        Result("planned", len(planned), "scenarios",
               note=", ".join(f"{n} by attempt '{a}'" for a, n in attempts.most_common())),
        Result("certified infeasible", counts[CERTIFIED], "scenarios"),
        Result("unknown (no plan, no certificate)", counts[UNKNOWN], "scenarios",
               note=", ".join(c["name"] for c in cases if c["outcome"] == UNKNOWN) or "none"),
        at_most("crashed", counts[CRASHED], "scenarios", 0,
                "; ".join(f"{c['name']}: {c['message'][:160]}" for c in cases if c["outcome"] == CRASHED) or "none"),
        Result("feasible, missed by the planner (the oracle's plan passes climb verify --scenario)", len(oracle),
               "scenarios", note=", ".join(oracle) or "none"),
        at_least("planned share of the known-feasible scenarios", share, "%", TARGET,
                 f"{len(planned)} planned / ({len(planned)} planned + {len(oracle)} planned by the oracle only)"),
        at_most("written plans rejected by climb verify --scenario", len(rejected), "plans", 0,
                ", ".join(rejected) or f"all {len(planned)} accepted"),
        at_most("false certificates (a verified plan exists with the certificates off)", len(false), "scenarios", 0,
                ", ".join(false) or f"none of {counts[CERTIFIED]}"),
        Result("CPU time to a plan, median", _median(plan_cpu), "s CPU", note=f"{len(plan_cpu)} planned"),
        Result("CPU time to a plan, 90th percentile", _p90(plan_cpu), "s CPU", note=f"{len(plan_cpu)} planned"),
        Result("CPU time to give up, median", _median(give_up), "s CPU", note=f"{len(give_up)} unknown"),
        at_most("CPU time to give up, 90th percentile", _p90(give_up), "s CPU", GIVE_UP_P90,
                f"{len(give_up)} unknown, every attempt and the later-liftoff certificate"),
    ]
    return rows + [Result(f"{c['outcome']}: {c['name']}", c["cpu_s"], "s CPU", note=c["message"][:240].replace("|", "/"))
                   for c in cases if c["outcome"] in (UNKNOWN, CERTIFIED, REFUSED)]


def _oracle_verified(case, folder):
    """Whether the oracle plans an unknown ``case`` and `climb verify --scenario` accepts the plan."""
    solution = _oracle(load_scenario(case["path"]))
    return solution is not None and _climb_verify(plan_from_solution(solution, status="feasible"), case["path"],
                                                  folder)
