"""Exhaustive enumeration of the contact sequences of a goal scenario, for tests/strategy/test_goal_search.py.

The oracle of the search, written from the statement of the search space (docs/cli.md, "Planning to a goal")
and independent of `planner.strategy.graph` and `planner.strategy.goal_search`: no necessary condition and no
bound prunes anything. Swing j moves leg ``gait.leg(j)`` onto any segment that holds a foothold (longer than
twice the foothold margin) beyond the one it stands on, in front of the other pads or behind them; a sequence
ends at its first stance where every pad can be at x >= goal.x, after at most goal.max_swings swings. Every
sequence is turned into an explicit-target scenario (``gait.targets``), planned through the public API with
every solve attempt (`planner.strategy.attempts.plan_scenario`, what ``climb plan`` runs), a plan on which
Ipopt did not converge restarted once from its own iterate (the rule of docs/cli.md: the converged plan
replaces it when it verifies), and re-checked by `climb verify --scenario`'s check against that scenario
(`planner.verify.knots.verify_plan` with ``scenario=``).

The enumerations take about 15 minutes, so their results are stored: ``make goal-oracle`` (``python -m
tests.goal_enumeration --update [CASE ...]``) rewrites tests/goal_oracle.json (every sequence of every case with
its cost, or null), which the tests read; a slow test re-plans a sample of it. The file is written once, after
every case asked for finished, and atomically: a run that fails or is interrupted leaves it as it was.
"""

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

from planner.base.atomic import write_atomically
from planner.base.errors import InfeasibleError
from planner.inputs.scenario import MAX_ATTEMPTS, load_scenario
from planner.strategy.attempt_order import started_attempt
from planner.strategy.attempts import plan_scenario
from planner.verify.knots import verify_plan

DATA = Path(__file__).resolve().parent / "data"
ORACLE = Path(__file__).resolve().parent / "goal_oracle.json"
CASES = ("goal_zigzag25", "goal_rough7", "goal_rocky_cut", "goal_front_first")   # tests/data/NAME.toml


def _furthest_x(scenario, leg, segment, fixed):
    """The largest x leg ``leg``'s pad can have on ``segment`` (its start foothold while it never swung)."""
    terrain = scenario.terrain_model
    if leg in fixed:
        return terrain.point(segment, scenario.start[leg].s)[0]
    return terrain.point(segment, terrain.length(segment) - scenario.robot.foothold_margin)[0]


def all_sequences(scenario):
    """Every target sequence of the stated space (module docstring), in lexicographic order."""
    terrain, margin, order = scenario.terrain_model, scenario.robot.foothold_margin, scenario.gait.order
    holds = [s for s in range(terrain.segment_count) if terrain.length(s) > 2 * margin]
    out = []

    def extend(targets, segments, fixed):
        if all(_furthest_x(scenario, leg, s, fixed) >= scenario.goal.x for leg, s in enumerate(segments)):
            out.append(tuple(targets))
            return
        if len(targets) == scenario.goal.max_swings:
            return
        leg = order[len(targets) % len(order)]
        for target in (s for s in holds if s > segments[leg]):
            extend([*targets, target], [target if i == leg else s for i, s in enumerate(segments)], fixed - {leg})

    extend([], [f.segment for f in scenario.start], frozenset(range(len(scenario.start))))
    return out


def plan_sequence(scenario, targets):
    """The verified cost of ``targets`` planned as an explicit-target scenario with every attempt, or None."""
    explicit = scenario.with_sequence(targets)
    explicit = dataclasses.replace(explicit, solver=dataclasses.replace(explicit.solver, attempts=MAX_ATTEMPTS))
    try:
        outcome = plan_scenario(explicit)
    except InfeasibleError:
        return None
    if outcome.plan is None:
        return None
    plan = outcome.plan
    if plan.status == "feasible":
        restart = started_attempt("restart from the verified iterate", outcome.solution)
        restarted = plan_scenario(explicit, attempts=[restart]).plan
        if restarted is not None and restarted.status == "optimal":
            plan = restarted
    if not verify_plan(plan, scenario=explicit).ok:
        raise AssertionError(f"{scenario.name} {list(targets)}: the plan fails climb verify against its scenario")
    return plan.cost


def best_by_enumeration(scenario):
    """(best cost or None, its targets or None, {targets: cost or None}) over `all_sequences`."""
    costs = {targets: plan_sequence(scenario, targets) for targets in all_sequences(scenario)}
    planned = {t: c for t, c in costs.items() if c is not None}
    if not planned:
        return None, None, costs
    best = min(planned, key=lambda t: (planned[t], t))
    return planned[best], best, costs


def stored_oracle():
    """``{case: {"sequences": [[targets, cost or None], ...]}}`` as `main` wrote it."""
    return json.loads(ORACLE.read_text())


def _text(stored):
    """The JSON of ``stored``, one sequence a line."""
    cases = [f'  "{name}": {{"sequences": [\n' + ",\n".join(f"    {json.dumps(row)}" for row in case["sequences"])
             + "]}" for name, case in stored.items()]
    return "{\n" + ",\n".join(cases) + "\n}\n"


def main(argv=None):
    """``--update [CASE ...]``: enumerate the cases (all of `CASES` when none is named) and store them in `ORACLE`,
    merged with the cases not named, after every one finished."""
    parser = argparse.ArgumentParser(prog="python -m tests.goal_enumeration", description=__doc__.split("\n\n")[0])
    parser.add_argument("--update", action="store_true", required=True, help="rewrite tests/goal_oracle.json")
    parser.add_argument("cases", nargs="*", metavar="CASE",
                        help=f"cases to enumerate (default: all of {', '.join(CASES)})")
    args = parser.parse_args(argv)
    unknown = sorted(set(args.cases) - set(CASES))
    if unknown:
        parser.error(f"unknown case(s) {', '.join(unknown)}; the cases are {', '.join(CASES)}")
    stored = stored_oracle() if ORACLE.exists() else {}
    for name in args.cases or CASES:
        began = time.perf_counter()
        best, targets, costs = best_by_enumeration(load_scenario(DATA / f"{name}.toml"))
        stored[name] = {"sequences": [[list(t), c] for t, c in costs.items()]}
        planned = sum(c is not None for c in costs.values())
        print(f"{name}: {len(costs)} sequences, {planned} planned, least {best} on "
              f"{None if targets is None else list(targets)} ({time.perf_counter() - began:.0f} s)", flush=True)
    write_atomically(ORACLE, _text({name: stored[name] for name in CASES if name in stored}))
    print(f"wrote {ORACLE}")


if __name__ == "__main__":
    sys.exit(main())
