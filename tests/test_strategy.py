"""The solve strategy (`planner.strategy`): attempts in order until one verifies; a verified iterate is a plan."""

import dataclasses
import json

import pytest

from planner import cli, strategy
from planner.plan_reader import read_plan
from planner.scenario import load_scenario
from planner.verify import verify_plan
from planning import scenario_path


def _with_solver(tmp_path, name, **options):
    text = scenario_path(name).read_text() + "\n[solver]\n" + "".join(f"{k} = {v}\n" for k, v in options.items())
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def test_a_later_attempt_plans_what_the_default_cannot_in_its_iterations(tmp_path, capsys):
    path = _with_solver(tmp_path, "stairs", max_iter=30)     # stairs' attempts take 36, 59 and 29 iterations
    out = tmp_path / "plan.json"
    assert cli.main(["plan", str(path), "-o", str(out)]) == 0
    assert "attempt 3 of 5 (high COM guess) verified" in capsys.readouterr().out
    attempts = json.loads(out.read_text())["solver"]["attempts"]
    assert [(a["name"], a["return_status"], a["verified"]) for a in attempts] == [
        ("default", "Maximum_Iterations_Exceeded", False), ("low COM guess", "Maximum_Iterations_Exceeded", False),
        ("high COM guess", "Solve_Succeeded", True)]
    plan = read_plan(out)
    assert plan.status == "optimal" and verify_plan(plan).ok        # the third converged within the limit
    again = strategy.plan_scenario(load_scenario(path)).plan       # deterministic: same attempt, same plan
    assert again.cost == plan.cost and again.solver["attempts"][-1]["name"] == "high COM guess"


def test_one_attempt_only_and_an_honest_message(tmp_path, capsys):
    path = _with_solver(tmp_path, "rough_slope", max_iter=34, attempts=1)
    out = tmp_path / "plan.json"
    assert cli.main(["plan", str(path), "-o", str(out)]) == 3
    message = capsys.readouterr().err
    assert "Maximum_Iterations_Exceeded" in message and "Attempts (1)" in message
    assert "may still have a plan" in message and not out.exists()


def test_an_iterate_ipopt_calls_infeasible_is_a_plan_when_it_verifies(tmp_path, capsys, monkeypatch):
    """Ipopt's status is not trusted either way: a converged iterate relabelled as Ipopt's local-infeasibility
    verdict (as the issue saw on a random terrain: violation 1e-15, and `climb verify` passed) is a plan."""
    real = strategy.solve

    def says_infeasible(*args, **kwargs):
        return dataclasses.replace(real(*args, **kwargs), return_status="Infeasible_Problem_Detected", success=False)

    monkeypatch.setattr(strategy, "solve", says_infeasible)
    out = tmp_path / "plan.json"
    assert cli.main(["plan", str(scenario_path("zigzag_30")), "-o", str(out)]) == 0
    plan = read_plan(out)
    assert plan.status == "feasible" and plan.solver["return_status"] == "Infeasible_Problem_Detected"
    assert plan.solver["attempts"] == [dict(plan.solver["attempts"][0], name="default", verified=True)]
    assert verify_plan(plan).ok
    assert "zigzag_30: feasible" in capsys.readouterr().out


@pytest.mark.parametrize("options, key, allowed", [
    ({"mu_strategy": '"fast"'}, "solver.mu_strategy", "one of 'adaptive', 'monotone'"),
    ({"attempts": 0}, "solver.attempts", "integer in [1, 5], got 0"),
    ({"attempts": 9}, "solver.attempts", "integer in [1, 5], got 9"),
])
def test_bad_solver_options_exit_2_naming_the_key(tmp_path, capsys, options, key, allowed):
    path = _with_solver(tmp_path, "zigzag_30", **options)
    assert cli.main(["plan", str(path), "-o", str(tmp_path / "plan.json")]) == 2
    message = capsys.readouterr().err
    assert key in message and allowed in message and str(path) in message
