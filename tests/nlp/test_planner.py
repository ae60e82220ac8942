"""The planner end to end: convergence, determinism, solver cache, iteration hook, plan files, CLI, diagnosis."""

import json
import re

import numpy as np
import pytest

from planner import cli
from planner.base.errors import InfeasibleError
from planner.inputs.scenario import load_scenario
from planner.nlp import solve as solve_module
from planner.nlp.diagnosis import diagnose
from planner.nlp.solve import solve
from planner.plan.document import SCHEMA, plan_from_solution
from planner.plan.reader import read_plan as load_plan
from tests.planning import FAST, FEASIBLE, INFEASIBLE, scenario_path, solved

PARAMS = [pytest.param(name, marks=() if name in FAST else pytest.mark.slow) for name in FEASIBLE]


@pytest.fixture
def climb():
    """`climb` as a function of argv -> exit code."""
    return cli.main


@pytest.mark.parametrize("name", PARAMS)
def test_every_feasible_scenario_converges_from_the_default_guess(name):
    solution, plan = solved(name)
    assert solution.success, solution.return_status
    assert solution.return_status == "Solve_Succeeded"
    assert plan.worst_margin()["value"] > -1e-6


def test_same_scenario_same_cost_and_the_solver_is_built_once():
    scenario = load_scenario(scenario_path("zigzag_30"))
    first = solve(scenario)
    built = dict(solve_module._SOLVERS)
    second = solve(scenario)
    assert first.transcription is second.transcription
    # structural, not timed: the re-solve reuses the very same Ipopt solver object
    assert solve_module._SOLVERS.keys() == built.keys()
    assert all(solve_module._SOLVERS[key][0] is built[key][0] for key in built)
    assert first.objective == second.objective
    assert first.iterations == second.iterations
    assert np.array_equal(first.x, second.x)


def test_iteration_hook_receives_every_iterate_as_plain_arrays():
    seen = []
    solution = solve(load_scenario(scenario_path("zigzag_30")), listener=seen.append)
    assert [it.iteration for it in seen] == list(range(len(seen)))
    assert len(seen) == solution.iterations + solution.selection_rounds   # each solve reports its start too
    knots = len(solution.transcription.knots)
    for it in seen:
        assert isinstance(it.x, np.ndarray) and it.x.shape == (solution.transcription.x_layout.size,)
        assert it.com.shape == (knots, 2) and it.base.shape == (knots, 2) and it.pads.shape == (knots, 3, 2)
        assert isinstance(it.objective, float) and it.infeasibility >= 0
    assert seen[-1].objective == pytest.approx(solution.objective)
    assert seen[-1].infeasibility < 1e-6 < seen[0].infeasibility


def test_streamed_positions_equal_the_transcription_and_the_plan():
    """The hook's sparse affine map gives what the CasADi positions function and the plan say."""
    seen = []
    solution = solve(load_scenario(scenario_path("zigzag_30")), listener=seen.append)
    positions = solution.transcription.positions_function
    for it in seen[::4] + seen[-1:]:
        com, base, pads = (np.array(v) for v in positions(it.x, solution.p))
        np.testing.assert_allclose(it.com, com.T, atol=1e-12)
        np.testing.assert_allclose(it.base, base.T, atol=1e-12)
        np.testing.assert_allclose(it.pads, pads.T.reshape(len(base.T), -1, 2), atol=1e-12)
    plan = plan_from_solution(solution)
    np.testing.assert_allclose(seen[-1].com, [knot.com for _, _, knot in plan.knots], atol=1e-9)


def test_plan_structure_follows_the_3_2_3_gait():
    _, plan = solved("zigzag_30")
    kinds = [(p.kind, p.swing_leg) for p in plan.phases]
    assert kinds == [("stance", None), ("swing", 0), ("stance", None), ("swing", 1), ("stance", None)]
    for phase in plan.phases:
        first = phase.knots[0]
        assert first.liftoff == (phase.kind == "swing")
        expected = 2 if phase.kind == "swing" else 3
        assert all(len(k.contacts) == expected for k in phase.knots)
        assert all(len(k.forces) == 4 and all(len(v) == expected for v in k.forces) for k in phase.knots)
    knot = plan.phases[1].knots[0]
    assert [c.leg for c in knot.contacts] == [1, 2]
    assert knot.contacts[0].pad_curvature == pytest.approx(0.4)
    # the weight is carried: at the (0, 0) ... vertices the contact forces sum to M g upwards
    weight = 13 * 9.81
    for k in (plan.phases[0].knots[0], knot):
        for vertex, box in zip(k.forces, [(-0.05, -0.02), (-0.05, 0.02), (0.05, -0.02), (0.05, 0.02)]):
            total = np.sum(vertex, axis=0)
            assert total == pytest.approx([-box[0] * weight, weight], abs=1e-5 * weight)


def test_plan_file_round_trip_and_content(tmp_path):
    _, plan = solved("zigzag_30")
    path = tmp_path / "plan.json"
    plan.write(path)
    assert [p.name for p in tmp_path.iterdir()] == ["plan.json"]      # no temporary left behind
    data = json.loads(path.read_text())
    assert data["schema"] == SCHEMA == "climb.plan/4"
    for key in ("status", "cost", "cost_terms", "disturbance", "solver", "scenario", "phases"):
        assert key in data
    assert set(data["solver"]) >= {"return_status", "iterations", "solve_time_s", "build_time_s"}
    assert data["disturbance"] == {"p": [-0.05, 0.05], "q": [-0.02, 0.02]}
    assert set(data["cost_terms"]) == {"robustness", "sliding", "smoothness"}
    assert data["cost"] == pytest.approx(sum(t["weighted"] for t in data["cost_terms"].values()), rel=1e-9)
    knot = data["phases"][1]["knots"][1]
    assert set(knot) >= {"com", "base", "pads", "liftoff", "contacts", "forces", "lambdas", "margins",
                         "predicted_sliding"}
    assert set(knot["contacts"][0]) == {"leg", "point", "normal", "mu", "pad_curvature"}
    again = load_plan(path)
    assert again == plan


def test_cli_plan_writes_the_plan_and_a_summary(climb, tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert climb(["plan", str(scenario_path("zigzag_30")), "-o", str(out)]) == 0
    captured = capsys.readouterr()
    assert "zigzag_30: optimal, cost" in captured.out and "Ipopt iterations" in captured.out
    assert "objective" in captured.err and "infeasibility" in captured.err     # the progress line
    assert f"plan written to {out}" in captured.err.splitlines() and "written" not in captured.out   # a notice
    assert load_plan(out).status == "optimal"


def test_cli_steps_overrides_the_number_of_swings(climb, tmp_path):
    out = tmp_path / "plan.json"
    assert climb(["plan", str(scenario_path("zigzag_30")), "-o", str(out), "--steps", "1"]) == 0
    assert [p.kind for p in load_plan(out).phases] == ["stance", "swing", "stance"]


def test_cli_bad_scenario_exits_2(climb, tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(scenario_path("zigzag_30").read_text().replace("base_mass = 10.0", "base_mass = 0"))
    assert climb(["plan", str(bad), "-o", str(tmp_path / "p.json")]) == 2
    assert "bad.toml: key 'robot.base_mass': must be a number > 0, got 0" in capsys.readouterr().err
    assert climb(["plan", str(scenario_path("zigzag_30")), "--steps", "9", "-o", str(tmp_path / "p.json")]) == 2
    assert not (tmp_path / "p.json").exists()


def test_infeasible_scenario_is_diagnosed(climb, tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert climb(["plan", str(scenario_path(INFEASIBLE)), "-o", str(out)]) == 3
    err = capsys.readouterr().err
    assert "no plan" in err and "touchdown_equilibrium" in err and re.search(r"phase \d+ \((stance|swing)\), knot \d+", err)
    assert not out.exists()
    solution = solve(load_scenario(scenario_path(INFEASIBLE)))
    diagnosis = diagnose(solution)
    assert not solution.success and diagnosis.infeasible
    assert diagnosis.family == "touchdown_equilibrium"
    error = diagnosis.error()
    assert isinstance(error, InfeasibleError) and error.family == "touchdown_equilibrium"
    assert (error.phase, error.knot) == (diagnosis.phase, diagnosis.knot)


def test_keep_failed_writes_a_failed_plan(climb, tmp_path):
    # one solve attempt of five: the failed plan is the first attempt's either way (planner.strategy.attempts)
    icy = scenario_path(INFEASIBLE).read_text()
    assert "\n[solver]\n" in icy
    scenario = tmp_path / f"{INFEASIBLE}.toml"
    scenario.write_text(icy.replace("\n[solver]\n", "\n[solver]\nattempts = 1\n"))
    out = tmp_path / "plan.json"
    assert climb(["plan", str(scenario), "-o", str(out), "--keep-failed"]) == 3
    failed = load_plan(out)
    assert failed.status == "failed"
    assert failed.diagnosis["family"] == "touchdown_equilibrium"


def test_impossible_normals_are_refused_in_plain_words(tmp_path):
    """Targets that leave two legs on parallel segments at a liftoff: no Ipopt, a sentence instead."""
    text = scenario_path("zigzag_30").read_text().replace("order = [0, 1, 2]", "order = [0, 1, 2]\ntargets = [4, 5]")
    path = tmp_path / "parallel.toml"
    path.write_text(text)
    with pytest.raises(InfeasibleError, match=r"swing 1 \(leg 1 lifts\): the legs on segments \[4, 2\] have "
                                              r"contact normals that do not positively span the vertical") as caught:
        solve(load_scenario(path))
    assert caught.value.family == "contact_normals" and caught.value.phase == 3


def test_clearance_planes_follow_the_terrain_shape():
    """Valley: both segments' lines (they run below the terrain there); peak: the side the point is in front of."""
    from planner.nlp.constraints.clearance import planes_under
    terrain = load_scenario(scenario_path("zigzag_30")).terrain_model   # peak at x = 0.866, valley at 1.732
    assert planes_under(terrain, (1.70, 0.4)) == (1, 2)              # above the valley, left of it
    assert planes_under(terrain, (1.80, 0.4)) == (1, 2)
    assert planes_under(terrain, (0.80, 0.9)) == (0,)                # above the peak, on its left
    assert planes_under(terrain, (0.95, 0.9)) == (1, 2)              # ... on its right (valley ahead)
    assert planes_under(terrain, (0.3, 0.5)) == (0,)                 # over the first segment
