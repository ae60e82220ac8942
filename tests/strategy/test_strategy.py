"""The solve strategy (`planner.strategy.attempts`): attempts in order until one verifies; a verified iterate is a
plan."""

import dataclasses
import json
from types import SimpleNamespace

import numpy as np
import pytest

from planner import cli

from planner.inputs.scenario import MAX_ATTEMPTS
from planner.inputs.scenario import load_scenario
from planner.nlp.solve import STALL, IterationHook
from planner.plan.reader import read_plan
from planner.strategy import attempts as strategy
from planner.strategy.attempt_order import ATTEMPTS, applicable_attempts
from planner.verify.knots import verify_plan
from tests.planning import scenario_path


def _with_solver(tmp_path, name, **options):
    text = scenario_path(name).read_text() + "\n[solver]\n" + "".join(f"{k} = {v}\n" for k, v in options.items())
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def test_a_later_attempt_plans_what_the_default_cannot_in_its_iterations(tmp_path, capsys):
    path = _with_solver(tmp_path, "stairs", max_iter=30)     # stairs' attempts take 36, 59 and 29 iterations
    out = tmp_path / "plan.json"
    assert cli.main(["plan", str(path), "-o", str(out)]) == 0
    assert "attempt 3 of 7 (high COM guess) verified" in capsys.readouterr().out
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


def test_weak_first_solves_the_weak_problem_then_the_strong_one_from_its_solution(monkeypatch):
    calls, real = [], strategy.solve

    def recorded(scenario, listener=None, **options):
        calls.append((scenario.stability.equilibrium, options.get("start")))
        solution = real(scenario, listener, **options)
        calls[-1] += (solution,)
        return solution

    monkeypatch.setattr(strategy, "solve", recorded)
    scenario = load_scenario(scenario_path("zigzag_30"))
    assert scenario.stability.equilibrium == "strong"
    attempt = next(a for a in ATTEMPTS if a.weak_first)
    solution = strategy._solve_attempt(scenario, attempt, None, scenario.solver.mu_strategy)
    (first, no_start, weak), (second, start, strong) = calls
    assert (first, no_start, second, start) == ("weak", None, "strong", weak) and solution is strong
    assert weak.success and solution.success and solution.iterations > weak.iterations
    assert verify_plan(strategy.plan_from_solution(solution, status="optimal")).ok


def test_a_weak_scenario_skips_the_weak_first_attempt():
    weak, strong = load_scenario(scenario_path("stairs")), load_scenario(scenario_path("zigzag_30"))
    assert weak.stability.equilibrium == "weak" and strong.stability.equilibrium == "strong"
    assert [a.name for a in applicable_attempts(strong)] == [a.name for a in ATTEMPTS]
    assert [a.name for a in applicable_attempts(weak)] == [a.name for a in ATTEMPTS
                                                                    if not a.weak_first]
    assert len(ATTEMPTS) == MAX_ATTEMPTS


def test_an_iterate_that_stops_moving_stops_the_solve_after_stall_repeats():
    hook = IterationHook(SimpleNamespace(x_layout=SimpleNamespace(size=2), lbg=np.zeros(1)))
    moving = [hook.note(np.array([float(i), 0.0])) for i in range(3 * STALL)]
    still = [hook.note(np.array([1.0, 2.0])) for _ in range(STALL + 1)]
    assert not any(moving) and still == [False] * STALL + [True]
    hook.restart()
    assert not hook.stalled and not hook.note(np.array([1.0, 2.0]))


@pytest.mark.parametrize("options, key, allowed", [
    ({"mu_strategy": '"fast"'}, "solver.mu_strategy", "one of 'adaptive', 'monotone'"),
    ({"attempts": 0}, "solver.attempts", "integer in [1, 7], got 0"),
    ({"attempts": 9}, "solver.attempts", "integer in [1, 7], got 9"),
])
def test_bad_solver_options_exit_2_naming_the_key(tmp_path, capsys, options, key, allowed):
    path = _with_solver(tmp_path, "zigzag_30", **options)
    assert cli.main(["plan", str(path), "-o", str(tmp_path / "plan.json")]) == 2
    message = capsys.readouterr().err
    assert key in message and allowed in message and str(path) in message
