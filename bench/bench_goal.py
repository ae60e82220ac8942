"""Planning to a goal on the shipped measured profile (issue 15): the time of `climb plan` on
scenarios/rocky_climb.toml with the goal moved further and further, up to 10 m from the start.

The start footholds are at x = 0.24 - 1.32 m; the goals are DISTANCES [m] beyond the rear one, so every
pad climbs at least DISTANCE - 1.08 m and the rear one DISTANCE. Each goal is planned once (a single
sample: the longest takes minutes), in one process, with the scenario's own options but goal.max_swings
raised to 30 and goal.evaluations to 12. Reported per goal: the wall time of the whole search,
the swings of the chosen sequence, the candidates solved, dropped by a certificate and skipped, why the
search stopped and its gap. The growth is summarised as seconds per metre between the shortest and the
longest goal.
"""

import dataclasses
import time
from pathlib import Path

from bench.harness import Result
from models.errors import ClimbError
from planner.inputs.scenario import load_scenario
from planner.strategy.attempts import plan_scenario

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = ROOT / "scenarios" / "rocky_climb.toml"
DISTANCES = (2.5, 5.0, 7.5, 10.0)   # [m] beyond the rear start foothold


def _goal_scenario(distance):
    scenario = load_scenario(SCENARIO)
    rear = min(scenario.terrain_model.point(f.segment, f.s)[0] for f in scenario.start)
    goal = dataclasses.replace(scenario.goal, x=rear + distance, max_swings=30, evaluations=12)
    return dataclasses.replace(scenario, goal=goal)


def run():
    rows, times = [], {}
    for distance in DISTANCES:
        scenario = _goal_scenario(distance)
        began = time.perf_counter()
        try:
            plan = plan_scenario(scenario).plan
        except ClimbError as error:      # reported, not timed: the growth is of the plans found
            elapsed = time.perf_counter() - began
            rows.append(Result(f"plan to a goal {distance:g} m ahead (x = {scenario.goal.x:.2f} m)", elapsed, "s",
                               note=f"no plan: {str(error)[:300]}"))
            continue
        times[distance] = elapsed = time.perf_counter() - began
        search = plan.search
        chosen = search["candidates"][search["chosen"]]
        rows.append(Result(
            f"plan to a goal {distance:g} m ahead (x = {scenario.goal.x:.2f} m)", elapsed, "s",
            note=f"{len(chosen['targets'])} swings, cost {plan.cost:.6g}; {len(search['candidates'])} candidates "
                 f"solved, {search['certified']} certified infeasible, {search['suspect']} swings set aside; stop "
                 f"{search['stop']}, gap {search['gap']:.3g}; graph {search['states']} stances in "
                 f"{search['graph_time_s']:.2f} s"))
    first, last = DISTANCES[0], DISTANCES[-1]
    if first not in times or last not in times:
        return rows
    rows.append(Result("growth: seconds per metre of goal distance", (times[last] - times[first]) / (last - first),
                       "s/m", note=f"between the {first:g} m and the {last:g} m goals; single samples"))
    return rows
