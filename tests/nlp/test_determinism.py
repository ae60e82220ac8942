"""Determinism: the same scenario solved twice gives the same cost (to 1e-12) and the same plan file,
apart from the solver timings, both within one process (cached solver) and across processes."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from planner.inputs.scenario import load_scenario
from planner.nlp.solve import solve
from planner.plan.document import plan_from_solution

ROOT = Path(__file__).resolve().parents[2]
TIMINGS = ("solve_time_s", "build_time_s")


def without_timings(data):
    data = json.loads(json.dumps(data))
    for key in TIMINGS:
        data["solver"].pop(key)
    return data


@pytest.mark.parametrize("name", ["zigzag_30", "rough_slope"])
def test_same_scenario_twice_in_one_process(name):
    scenario = load_scenario(ROOT / "scenarios" / f"{name}.toml")
    first, second = solve(scenario), solve(scenario)
    assert first.success and second.success
    assert abs(first.objective - second.objective) <= 1e-12
    assert first.iterations == second.iterations
    a, b = plan_from_solution(first).to_dict(), plan_from_solution(second).to_dict()
    assert without_timings(a) == without_timings(b)


def test_same_scenario_twice_in_two_processes(tmp_path):
    files = []
    for run in range(2):
        path = tmp_path / f"plan{run}.json"
        result = subprocess.run([sys.executable, "-m", "planner.cli", "plan", "scenarios/zigzag_30.toml",
                                 "-o", str(path)], capture_output=True, text=True, cwd=ROOT, timeout=120)
        assert result.returncode == 0, result.stderr
        files.append(json.loads(path.read_text()))
    assert abs(files[0]["cost"] - files[1]["cost"]) <= 1e-12
    assert without_timings(files[0]) == without_timings(files[1])
    # byte-identical once the two timing values are blanked
    texts = [json.dumps(without_timings(f), indent=1) for f in files]
    assert texts[0] == texts[1]
