"""A plan whose motion takes half the inertial budget (the last solve attempt, issue 31): planned where the whole
budget leaves no plan, stored in the plan's timing, and held by `climb verify` to what it stores and to what the
scenario file allows: without the stored budget, with one larger than the file's or smaller than the motion took,
the plan is rejected."""

import dataclasses
import json

import jsonschema
import pytest

from models import WrenchBox
from planner.base.errors import ScenarioError
from planner.plan.document import schema_path
from planner.plan.reader import read_plan, scenario_from_dict
from planner.plan.timing.summary import motion_text
from planner.strategy.attempt_order import ATTEMPTS, applicable_attempts
from planner.strategy.attempts import plan_scenario
from planner.verify.knots import verify_plan
from tests.random_scenarios import load_text, random_scenario

HALF = next(a for a in ATTEMPTS if a.budget_share < 1.0)
SEED = 9     # zigzag, strong, 3 swings, a box without external part: no attempt at the whole budget plans it


@pytest.fixture(scope="module")
def scenario():
    return load_text(random_scenario(SEED))


@pytest.fixture(scope="module")
def plan(scenario):
    outcome = plan_scenario(scenario, attempts=[HALF])
    assert outcome.plan is not None, outcome.failure()[1]
    return outcome.plan


def conditions(report):
    return {v.condition for v in report.violations}


def with_budget(plan, budget):
    """``plan`` with ``timing.inertial_budget`` set to ``budget`` ({"p", "q"}), or removed (None)."""
    timing = {k: v for k, v in plan.timing.items() if k != "inertial_budget"}
    return dataclasses.replace(plan, timing=timing if budget is None else {**timing, "inertial_budget": budget})


def test_the_budget_is_half_the_box_beside_its_external_part(scenario, plan):
    """The stored budget is half of disturbance.p/q minus external_p/q (zero here) on every side; the embedded
    scenario is the file's, without the attempt's choice."""
    box = scenario.disturbance
    assert scenario.external == WrenchBox() and box.p[0] < 0 < box.p[1]
    assert plan.timing["inertial_budget"] == {"p": [0.5 * box.p[0], 0.5 * box.p[1]],
                                              "q": [0.5 * box.q[0], 0.5 * box.q[1]]}
    assert scenario_from_dict(plan.scenario) == scenario
    assert "(timing.inertial_budget)" in motion_text(plan.timing)     # the summary and the viewer say so
    assert "inertial_budget" not in motion_text(with_budget(plan, None).timing)


def test_the_plan_verifies_against_the_file_and_survives_its_file(scenario, plan, tmp_path):
    """Accepted by `climb verify --scenario`'s check, written to a file valid under the plan schema, read back
    with its budget; its least reserve for outside pushes is at least the half of the box the motion left."""
    assert verify_plan(plan, scenario=scenario).ok
    path = tmp_path / "half.plan.json"
    plan.write(path)
    jsonschema.validate(json.loads(path.read_text()), json.loads(schema_path().read_text()))
    again = read_plan(path)
    assert again.timing["inertial_budget"] == plan.timing["inertial_budget"]
    assert verify_plan(again, scenario=scenario).ok
    box = scenario.disturbance
    assert plan.timing["reserve"]["p"] >= 0.5 * min(-box.p[0], box.p[1]) - 1e-9
    assert plan.timing["reserve"]["q"] >= 0.5 * min(-box.q[0], box.q[1]) - 1e-9


def test_without_its_stored_budget_the_plan_is_held_to_the_whole_box(scenario, plan):
    """With timing.inertial_budget removed, verify tilts the sliding cones by the whole budget: the plan, solved
    for half of it, fails there (the whole-budget problem has no plan from any attempt)."""
    report = verify_plan(with_budget(plan, None), scenario=scenario)
    assert not report.ok and "bounded_sliding" in conditions(report)


def test_a_stored_budget_beyond_the_files_is_refused(scenario, plan):
    box = scenario.disturbance
    forged = {"p": [1.5 * box.p[0], 1.5 * box.p[1]], "q": list(box.q)}
    report = verify_plan(with_budget(plan, forged), scenario=scenario)
    failure = next(v for v in report.violations if v.condition == "inertial_budget" and v.phase is None)
    assert "timing.inertial_budget" in failure.detail and "must hold 0 and lie inside" in failure.detail
    # the embedded scenario is held to the same rule: a forged budget is not a plan without --scenario either
    assert "inertial_budget" in conditions(verify_plan(with_budget(plan, forged)))
    # a pair with lo > hi is a violation like any other, not an error of the check
    upside_down = {"p": [0.5 * box.p[1], 0.5 * box.p[0]], "q": list(box.q)}
    report = verify_plan(with_budget(plan, upside_down), scenario=scenario)
    assert any(v.condition == "inertial_budget" and v.phase is None for v in report.violations)


def test_a_stored_budget_smaller_than_the_motion_took_fails_at_the_samples(scenario, plan):
    """A quarter of the box stored for a motion timed at half: the samples' inertial wrenches leave it."""
    box = scenario.disturbance
    quarter = {"p": [0.25 * box.p[0], 0.25 * box.p[1]], "q": [0.25 * box.q[0], 0.25 * box.q[1]]}
    report = verify_plan(with_budget(plan, quarter), scenario=scenario)
    assert any(v.condition == "inertial_budget" and v.phase is not None for v in report.violations)


def test_the_attempt_applies_only_where_the_box_leaves_a_budget(scenario):
    """A box that is all external leaves nothing to halve: the attempt is not tried there."""
    assert HALF in applicable_attempts(scenario)
    external = dataclasses.replace(scenario, external=scenario.disturbance)
    assert HALF not in applicable_attempts(external) and len(applicable_attempts(external)) == len(ATTEMPTS) - 1


def test_a_motion_budget_outside_the_scenarios_is_refused_with_its_key(scenario):
    with pytest.raises(ScenarioError, match="timing.inertial_budget"):
        scenario.with_motion_budget(WrenchBox(p=(-1.0, 1.0), q=scenario.disturbance.q))
    with pytest.raises(ScenarioError, match="must hold 0"):
        scenario.with_motion_budget(WrenchBox(p=(0.001, 0.002), q=(0.0, 0.0)))
