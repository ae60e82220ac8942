"""`climb verify` recomputes the values a plan stores for its users and rejects stored values that disagree.

Every shipped plan passes, and its stored numbers (written from the NLP's CasADi
report function) agree with the numeric recomputation well inside the
tolerances. Tampered plans are real plans with one stored value edited in their
JSON: the rejection names the field, the stored value and the value the
planner had written (the truth the recomputation must find again).
"""

import copy
import dataclasses
import json

import numpy as np
import pytest

from models import Contact, WrenchBox
from planner import cli
from planner.plan.document import MARGINS, PlanKnot
from planner.plan.reader import plan_from_dict
from planner.verify import stored as verify_stored
from planner.verify.knots import Report, _Checker, verify_plan
from planner.verify.stored import BALANCE_TOL, VALUE_TOL, VALUES, check_forces
from tests.planning import FAST, FEASIBLE, solved

PARAMS = [pytest.param(name, marks=() if name in FAST else pytest.mark.slow) for name in FEASIBLE]
CONFIGURATION = {"com", "base", "pads", "liftoff", "touchdown", "contacts"}   # checked by planner.verify.knots itself
FORCES = {"forces", "touchdown_forces"}      # checked (balance, cones) by verify_stored.check_forces


@pytest.fixture(scope="module")
def zigzag():
    """The default scenario's plan as JSON data (edit a deep copy)."""
    return solved("zigzag_30")[1].to_dict()


def weight_of(data):
    robot = data["scenario"]["robot"]
    return (robot["base_mass"] + robot["legs"] * robot["pad_mass"]) * data["scenario"]["gravity"]


def stored_violations(data):
    """The stored_values violations of a tampered copy, and every condition it violates."""
    report = verify_plan(plan_from_dict(copy.deepcopy(data), "tampered.json"))
    return [v for v in report.violations if v.condition == "stored_values"], {v.condition for v in report.violations}


def knot_of(data, phase, knot):
    return data["phases"][phase]["knots"][knot]


def only_violation(data, phase, knot):
    """The single violation of a plan with one stored value edited: stored_values, at that knot."""
    violations, conditions = stored_violations(data)
    assert conditions == {"stored_values"}
    assert [(v.phase, v.knot) for v in violations] == [(phase, knot)], [v.line() for v in violations]
    return violations[0]


# --- accepts ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", PARAMS)
def test_every_shipped_plan_passes_with_headroom(name, monkeypatch):
    _, plan = solved(name)
    for candidate in (plan, plan_from_dict(json.loads(json.dumps(plan.to_dict())))):   # in memory and as a file
        report = verify_plan(candidate)
        assert report.ok, report.format()
        assert report.worst["stored_values"]["residual"] < VALUE_TOL / 10        # measured 2e-8 (stairs)
    # every stored number is the planner's to rounding (measured 4e-15; forces 1e-9 M g)
    monkeypatch.setattr(verify_stored, "BALANCE_TOL", 1e-7)
    monkeypatch.setattr(verify_stored, "VALUES", tuple((path, recompute, 1e-10, source)
                                                       for path, recompute, limit, source in VALUES))
    report = verify_plan(plan)
    assert report.ok, report.format()


def test_every_stored_field_has_a_row(zigzag):
    """A new stored field or margin must come with its recomputation (a row of VALUES) or verify ignores it."""
    rows = {path for path, *_ in VALUES}
    assert {f"margins.{name}" for name in MARGINS} <= rows
    stored = {f.name for f in dataclasses.fields(PlanKnot)} - CONFIGURATION - FORCES
    assert stored <= {path.split(".")[0] for path in rows}
    keys = {f"{name}.{key}" for phase in zigzag["phases"] for knot in phase["knots"] for name in stored
            if isinstance(knot[name], dict) for key in knot[name]}
    assert keys <= rows
    assert all(limit <= VALUE_TOL for path, _, limit, _ in VALUES if path != "internal_force")
    assert VALUE_TOL == BALANCE_TOL == 1e-6


# --- rejects: forces ------------------------------------------------------------------------------------

def test_rejects_a_tangential_force_outside_every_cone(zigzag, tmp_path, capsys):
    data = copy.deepcopy(zigzag)
    knot = knot_of(data, 0, 1)
    normal = np.array(knot["contacts"][1]["normal"])
    tangent = np.array([-normal[1], normal[0]])
    for vertex in knot["forces"]:                                      # 100 N along the tangent, every box vertex
        vertex[1] = list(np.array(vertex[1]) + 100.0 * tangent)
    violations, conditions = stored_violations(data)
    # the cost too: its robustness term is the mean of the smallest multipliers the stored forces give
    assert conditions == {"stored_values", "cost"} and {(v.phase, v.knot) for v in violations} == {(0, 1)}
    details = [v.detail for v in violations]
    for v in range(4):
        assert any(d.startswith(f"stored forces[{v}][1] = ") and "outside the friction cone" in d for d in details)
        assert any(d.startswith(f"stored forces[{v}] (box vertex") and "unbalanced" in d for d in details)
    unbalanced = [v.amount for v in violations if "unbalanced" in v.detail]
    assert unbalanced == pytest.approx([100.0 / weight_of(data)] * 4, rel=1e-6)    # the 100 N, weight-relative
    path = tmp_path / "tampered.json"
    path.write_text(json.dumps(data))
    assert cli.main(["verify", str(path)]) == 1
    assert "phase 0 (stance), knot 1: stored_values by " in capsys.readouterr().out


def test_rejects_a_force_off_by_one_newton(zigzag):
    """Along the normal: still inside its cone, but the vertex wrench is no longer balanced."""
    data = copy.deepcopy(zigzag)
    knot = knot_of(data, 2, 2)
    normal = np.array(knot["contacts"][0]["normal"])
    knot["forces"][3][0] = list(np.array(knot["forces"][3][0]) + 1.0 * normal)
    violations, _ = stored_violations(data)
    balance = [v for v in violations if "unbalanced" in v.detail]
    assert len(balance) == 1 and balance[0].detail.startswith("stored forces[3] (box vertex p = 0.05, q = 0.02)")
    assert balance[0].amount == pytest.approx(1.0 / weight_of(data), rel=1e-6)
    assert not any("outside the friction cone" in v.detail for v in violations)


def test_frictionless_and_frictional_cones():
    """check_forces on hand-made stances: the normal ray of a frictionless contact, the cone of a frictional one."""
    box = WrenchBox()
    for mu, force, holds in ((0.0, (0.0, 1.0), True), (0.0, (0.01, 1.0), False), (0.5, (0.49, 1.0), True),
                             (0.5, (0.51, 1.0), False)):
        report = Report("hand", 1)
        check = _Checker(report, 1e-6)
        contact = Contact((0.0, 0.0), (0.0, 1.0), mu)
        multipliers = check_forces(check, "forces", [[force]] * 4, [contact], np.array([0.0, 0.0]),
                                   box.vertices(), 1.0)
        cone = [v for v in report.violations if "cone" in v.detail]
        assert (not cone) == holds, (mu, force, [v.detail for v in report.violations])
        if holds:
            assert multipliers.min() == pytest.approx((1.0 - force[0] / mu if mu else 1.0) / 2 * np.hypot(1, mu))
        # the horizontal part of the force is not balanced by the vertex wrench (0, -1, 0)
        assert any("unbalanced" in v.detail for v in report.violations) == (force[0] != 0.0)


# --- rejects: numbers --------------------------------------------------------------------------------------

def test_rejects_a_changed_lambda(zigzag):
    data = copy.deepcopy(zigzag)
    knot = knot_of(data, 0, 2)
    truth = knot["lambdas"][1]
    knot["lambdas"][1] = truth + 0.05
    violation = only_violation(data, 0, 2)
    assert violation.detail == f"stored lambdas[1] = {truth + 0.05:.6g} but the contacts give (Rimon et al. eq. 1) {truth:.6g}"
    assert violation.amount == pytest.approx(0.05, rel=1e-6)


def test_rejects_a_changed_kappa_G(zigzag):
    data = copy.deepcopy(zigzag)
    knot = knot_of(data, 1, 0)
    truth = knot["kappa_G"]
    knot["kappa_G"] = truth - 0.1
    violation = only_violation(data, 1, 0)
    assert violation.detail.startswith(f"stored kappa_G = {truth - 0.1:.6g} but ") and violation.detail.endswith(
        f" {truth:.6g}")
    assert violation.amount == pytest.approx(0.1, rel=1e-6)


@pytest.mark.parametrize("phase, knot, name", [(0, 1, "robust_equilibrium"), (0, 1, "three_leg_lambda"),
                                               (1, 0, "liftoff_curvature"), (1, 2, "bounded_sliding"),
                                               (2, 0, "bounded_sliding"), (1, 3, "reach"), (1, 3, "base_clearance"),
                                               (2, 3, "base_clearance"), (1, 3, "pad_clearance"),
                                               (1, 2, "footprint_on_segment")])
def test_rejects_a_changed_margin(zigzag, phase, knot, name):
    data = copy.deepcopy(zigzag)
    margins = knot_of(data, phase, knot)["margins"]
    truth = margins[name]
    margins[name] = truth + 0.003
    violation = only_violation(data, phase, knot)
    assert violation.detail.startswith(f"stored margins.{name} = {truth + 0.003:.6g} but ")
    assert violation.amount == pytest.approx(0.003, rel=1e-4)


def test_rejects_a_changed_predicted_sliding(zigzag):
    data = copy.deepcopy(zigzag)
    sliding = knot_of(data, 3, 2)["predicted_sliding"]
    truth = sliding["rotation"]
    sliding["rotation"] = truth + 0.01
    violation = only_violation(data, 3, 2)
    assert violation.detail.startswith(f"stored predicted_sliding.rotation = {truth + 0.01:.6g} but eq. 25")
    data = copy.deepcopy(zigzag)
    knot_of(data, 4, 0)["predicted_sliding"]["footprint"][1] *= 2          # at the touchdown knot
    assert only_violation(data, 4, 0).detail.startswith("stored predicted_sliding.footprint[1] = ")


def test_rejects_null_where_a_value_applies_and_a_value_where_none_does(zigzag):
    data = copy.deepcopy(zigzag)
    knot_of(data, 2, 1)["margins"]["three_leg_lambda"] = None
    assert only_violation(data, 2, 1).detail.startswith(
        "stored margins.three_leg_lambda is null but the contacts give ")
    data = copy.deepcopy(zigzag)
    knot_of(data, 1, 2)["predicted_sliding"] = None
    violations, conditions = stored_violations(data)
    assert conditions == {"stored_values"}
    assert {v.detail.split(" is null")[0] for v in violations} == {"stored predicted_sliding.rotation",
                                                                   "stored predicted_sliding.footprint",
                                                                   "stored predicted_sliding.excursion"}
    data = copy.deepcopy(zigzag)
    knot_of(data, 0, 3)["margins"]["liftoff_curvature"] = 0.5          # a stance knot: no liftoff_curvature margin
    assert only_violation(data, 0, 3).detail == ("stored margins.liftoff_curvature = 0.5 but it does not apply at "
                                                 "this knot (null)")
    data = copy.deepcopy(zigzag)
    knot_of(data, 0, 3)["margins"]["pad_clearance"] = 0.5              # no pad in the air at a stance knot
    assert only_violation(data, 0, 3).detail == ("stored margins.pad_clearance = 0.5 but it does not apply at "
                                                 "this knot (null)")
    data = copy.deepcopy(zigzag)
    knot_of(data, 0, 3)["kappa_G"] = -0.5
    assert only_violation(data, 0, 3).detail.startswith("stored kappa_G = -0.5 but it does not apply")
