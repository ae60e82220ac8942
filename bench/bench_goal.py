"""Planning to a goal on the shipped measured profile (issues 15, 28): the time of `climb plan` on
scenarios/rocky_climb.toml as shipped, with its goal moved 10 m beyond the rear start pad, and the whole search
of tests/data/goal_rocky_cut.toml (the suite stops it after 5 candidates), its plan against the least cost of the
exhaustive enumeration stored in tests/goal_oracle.json.

The start footholds are at x = 0.24 - 1.32 m, so the 10 m goal makes every pad climb at least 8.9 m. Each
goal is planned once (a single sample: the longer one takes minutes), in one process, with the scenario's own
options; the 10 m goal with goal.max_swings raised to 30 and goal.evaluations to 12. Reported per goal: the
wall time of the whole search, the NLP solves (every attempt of every candidate, retries and restarts
included), the swings and status of the chosen plan, the candidates solved and certified, why the search
stopped and its gap.
"""

import dataclasses
import json
import time
from pathlib import Path

from bench.harness import Result
from models.errors import ClimbError
from planner.inputs.scenario import load_scenario
from planner.strategy.attempts import plan_scenario

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = ROOT / "scenarios" / "rocky_climb.toml"
CUT = ROOT / "tests" / "data" / "goal_rocky_cut.toml"
ORACLE = ROOT / "tests" / "goal_oracle.json"
FAR = 10.0   # [m] beyond the rear start foothold


def _goals():
    """``(label, scenario)``: rocky_climb as shipped, and its goal FAR beyond the rear start pad."""
    shipped = load_scenario(SCENARIO)
    rear = min(shipped.terrain_model.point(f.segment, f.s)[0] for f in shipped.start)
    far = dataclasses.replace(shipped.goal, x=rear + FAR, max_swings=30, evaluations=12)
    return [(f"rocky_climb to its goal x = {shipped.goal.x:g} m", shipped),
            (f"rocky_climb to a goal {FAR:g} m ahead (x = {far.x:.2f} m)", dataclasses.replace(shipped, goal=far)),
            ("goal_rocky_cut, the whole search", load_scenario(CUT))]


def _oracle_note(scenario, plan):
    """What the exhaustive enumeration says of ``plan`` where it holds ``scenario``'s case, else ''."""
    cases = json.loads(ORACLE.read_text())
    if scenario.name not in cases:
        return ""
    best = min(c for _, c in cases[scenario.name]["sequences"] if c is not None)
    return f"; the enumeration's least cost {best:.6g} (plan {plan.cost - best:+.2g})"


def run():
    rows = []
    for label, scenario in _goals():
        began = time.perf_counter()
        try:
            plan = plan_scenario(scenario).plan
        except ClimbError as error:      # reported with its time: a search that ends without a plan
            search = getattr(error, "search", None)
            done = ("" if search is None else
                    f"{search['solves']} NLP solves; {len(search['candidates'])} candidates solved, "
                    f"{search['certified']} certified infeasible, {len(search['open'])} open; stop {search['stop']}; ")
            rows.append(Result(label, time.perf_counter() - began, "s", note=f"no plan: {done}{str(error)[:300]}"))
            continue
        elapsed = time.perf_counter() - began
        search = plan.search
        chosen = search["candidates"][search["chosen"]]
        rows.append(Result(
            label, elapsed, "s",
            note=f"{search['solves']} NLP solves; {len(chosen['targets'])} swings, {plan.status}, cost "
                 f"{plan.cost:.6g}; {len(search['candidates'])} candidates solved, {search['certified']} certified "
                 f"infeasible, {len(search['open'])} open; stop {search['stop']}, gap {search['gap']:.3g}; graph "
                 f"{search['states']} stances in {search['graph_time_s']:.2f} s{_oracle_note(scenario, plan)}"))
    return rows
