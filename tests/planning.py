"""Shared problem factory for the planner tests: shipped scenarios, solved once per test session."""

import functools
from pathlib import Path

from planner.plan import plan_from_solution
from planner.scenario import load_scenario
from planner.solve import solve

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
FEASIBLE = ("zigzag_30", "rough_slope", "stairs", "ledge", "long_zigzag")
FAST = ("zigzag_30", "rough_slope", "stairs")     # the rest are marked slow where they are used
INFEASIBLE = "icy_infeasible"


def scenario_path(name):
    return SCENARIOS / f"{name}.toml"


@functools.lru_cache(maxsize=None)
def solved(name):
    """(Solution, Plan) of a shipped scenario, solved once."""
    solution = solve(load_scenario(scenario_path(name)))
    return solution, plan_from_solution(solution)
