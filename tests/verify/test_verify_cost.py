"""climb verify recomputes the stored cost and its named terms from the plan's knots (planner.verify.cost): a
forged cost, term, weight or sum is exit 1 naming it; every shipped plan's own cost holds."""

import dataclasses
import json

import numpy as np
import pytest

from planner import cli
from planner.plan.reader import read_plan
from planner.verify.cost import COST_TOL
from planner.verify.knots import verify_plan
from tests.planning import solved

SHIPPED = ("zigzag_30", "stairs", "rough_slope", "ledge", "long_zigzag")


def _plan_file(tmp_path, edit):
    """zigzag_30's plan as a file, its JSON data changed by ``edit(data)``."""
    path = tmp_path / "plan.json"
    solved("zigzag_30")[1].write(path)
    data = json.loads(path.read_text())
    edit(data)
    path.write_text(json.dumps(data))
    return path


def _cost_violations(path):
    return [v for v in verify_plan(read_plan(path)).violations if v.condition == "cost"]


@pytest.mark.parametrize("name", SHIPPED)
def test_every_shipped_plan_holds_its_own_cost(name):
    report = verify_plan(solved(name)[1])
    assert report.ok and report.worst["cost"]["residual"] <= COST_TOL / 10, report.worst.get("cost")


def test_a_forged_cost_is_exit_1_naming_it(tmp_path, capsys):
    """The fault: "all 1407 checks hold" for a plan whose stored cost was set to 0.01."""
    path = _plan_file(tmp_path, lambda data: data.update(cost=0.01))
    assert cli.main(["verify", str(path)]) == 1
    out = capsys.readouterr().out
    cost = solved("zigzag_30")[1].cost
    assert (f"plan: cost by {cost - 0.01:.3g}: stored cost = 0.01 but the sum of the weighted cost_terms is "
            f"{cost:.10g}") in out, out


def _forge(name, delta):
    """Change term ``name``'s value by ``delta`` and keep its weighted value and the cost consistent with it: only
    the recomputation from the knots can tell."""
    def edit(data):
        term = data["cost_terms"][name]
        term["value"] += delta
        term["weighted"] = term["weight"] * term["value"]
        data["cost"] += term["weight"] * delta
    return edit


@pytest.mark.parametrize("name, delta", [("robustness", -1e-4), ("robustness", 1e-4), ("sliding", -1e-4),
                                         ("smoothness", -1e-4)])
def test_a_forged_term_is_caught_by_its_recomputation_from_the_knots(tmp_path, name, delta):
    """The robustness both ways: more robust than the stored forces allow, and less than an optimum leaves."""
    violations = _cost_violations(_plan_file(tmp_path, _forge(name, delta)))
    assert [v.detail.split(" = ")[0] for v in violations] == [f"stored cost_terms.{name}.value"]
    assert violations[0].amount == pytest.approx(1e-4, rel=1e-3)


def test_a_feasible_plan_is_only_bounded_by_its_stored_multipliers(tmp_path):
    """A plan Ipopt did not converge may keep its force margins below the smallest multipliers: a less robust claim
    passes, a more robust one than the forces show fails, and so does a positive robustness."""
    def feasible(delta):
        def edit(data):
            data["status"] = "feasible"
            _forge("robustness", delta)(data)
        return edit

    assert _cost_violations(_plan_file(tmp_path, feasible(+0.01))) == []
    assert "must lie in [" in _cost_violations(_plan_file(tmp_path, feasible(-0.01)))[0].detail
    assert "must lie in [" in _cost_violations(_plan_file(tmp_path, feasible(+1.0)))[0].detail


@pytest.mark.parametrize("edit, named", [
    (lambda data: data["cost_terms"]["sliding"].update(weight=2.0), "stored cost_terms.sliding.weight = 2"),
    (lambda data: data["cost_terms"]["smoothness"].update(weighted=0.0), "stored cost_terms.smoothness.weighted = 0"),
    (lambda data: data["cost_terms"].pop("sliding"), "cost_terms names ['robustness', 'smoothness']"),
])
def test_weights_sums_and_missing_terms_are_checked(tmp_path, edit, named):
    details = [v.detail for v in _cost_violations(_plan_file(tmp_path, edit))]
    assert any(detail.startswith(named) for detail in details), details


def test_an_in_memory_plan_without_numbers_is_a_violation_not_an_exception():
    """The plan file reader refuses null cost numbers (exit 2); a Plan built in Python may hold anything."""
    plan = solved("zigzag_30")[1]
    terms = {**plan.cost_terms, "sliding": {**plan.cost_terms["sliding"], "value": None}}
    details = [v.detail for v in verify_plan(dataclasses.replace(plan, cost_terms=terms, cost=float("nan"))).violations
               if v.condition == "cost"]
    assert details == ["cost_terms.sliding must hold finite numbers weight, value and weighted",
                       "cost = nan is not a finite number"]


def test_the_recomputed_smoothness_is_the_nlp_term_of_its_motion():
    """An independent route: the squared knot-to-knot motion of the base and of every pad, from the NLP's own
    decision vector (the transcription's blocks), equals the stored term."""
    solution, plan = solved("zigzag_30")
    blocks = solution.transcription.x_layout.split(solution.x)
    bases = blocks["base"].T
    pads = np.array([knot.pads for _, _, knot in plan.knots])
    expected = np.sum(np.diff(bases, axis=0) ** 2) + np.sum(np.diff(pads, axis=0) ** 2)
    assert plan.cost_terms["smoothness"]["value"] == pytest.approx(expected, rel=1e-12)
