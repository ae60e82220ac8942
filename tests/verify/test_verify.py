"""`climb verify`: accepts every shipped scenario's plan, rejects tampered ones, naming phase, knot and condition.

The tampered plans are real plans with one number edited in their JSON, so the
rejection is known to come from that edit: a COM moved outside its robust
region, a foothold moved off its segment, a three-leg stance knot's COM moved
out of the frictionless strip (lambda < margin) while it stays in the
frictional region, and the liftoff, sliding, reach and clearance conditions.
"""

import copy
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from models import Contact
from models.stability import equilibrium_region
from planner import cli
from planner.base.errors import EXIT_NO_PLAN
from planner.plan.reader import plan_from_dict, read_plan
from planner.verify.knots import CONDITIONS, TOL, VerificationError, verify_plan
from planner.verify.motion import MOTION_CONDITIONS
from planner.verify.timing import TIMING_CONDITIONS
from tests.planning import FAST, FEASIBLE, solved

ROOT = Path(__file__).resolve().parents[2]
PARAMS = [pytest.param(name, marks=() if name in FAST else pytest.mark.slow) for name in FEASIBLE]


@pytest.fixture(scope="module")
def zigzag():
    """The default scenario's plan as JSON data (edit a deep copy)."""
    return solved("zigzag_30")[1].to_dict()


def verify_data(data):
    return verify_plan(plan_from_dict(copy.deepcopy(data), "tampered.json"))


def conditions_at(report, phase, knot):
    return {v.condition for v in report.violations if (v.phase, v.knot) == (phase, knot)}


def knot_of(data, phase, knot):
    return data["phases"][phase]["knots"][knot]


def move_base(data, phase, knot, dx, dy=0.0):
    """Shift the base so that the COM moves by (dx, dy), keeping the COM consistent with base and pads."""
    robot = data["scenario"]["robot"]
    total = robot["base_mass"] + robot["legs"] * robot["pad_mass"]
    k = knot_of(data, phase, knot)
    k["base"] = [k["base"][0] + dx * total / robot["base_mass"], k["base"][1] + dy * total / robot["base_mass"]]
    k["com"] = [k["com"][0] + dx, k["com"][1] + dy]


# --- accepts ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", PARAMS)
def test_accepts_every_shipped_scenarios_plan(tmp_path, capsys, name):
    _, plan = solved(name)
    assert verify_plan(plan).ok, verify_plan(plan).format()          # in memory, as `climb plan` calls it
    path = tmp_path / f"{name}.json"
    plan.write(path)
    report = verify_plan(read_plan(path))                              # and through the file
    assert report.ok and report.knots == len(plan.knots)
    unchecked = {"status", "schedule", "disturbance", "evaluation", "timing_limits"}   # no [timing] limits
    if plan.scenario["goal"] is None:
        unchecked.add("goal")
    if plan.scenario["stability"]["equilibrium"] == "weak":
        unchecked.add("strong_equilibrium")
    assert set(report.worst) >= set(CONDITIONS) - unchecked
    assert cli.main(["verify", str(path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"{path} ({name}): all ") and "checks hold" in out


def test_json_report_of_a_good_plan(tmp_path, capsys):
    path = tmp_path / "plan.json"
    solved("zigzag_30")[1].write(path)
    assert cli.main(["verify", str(path), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["ok"] is True and report["violations"] == [] and report["tolerance"] == TOL
    assert report["worst"]["robust_equilibrium"]["slack"] > 0.01


# --- rejects ----------------------------------------------------------------------------------------------

def test_rejects_a_com_moved_outside_its_robust_region(zigzag, tmp_path, capsys):
    data = copy.deepcopy(zigzag)
    move_base(data, 0, 1, 1.0)
    report = verify_data(data)
    assert not report.ok
    assert "robust_equilibrium" in conditions_at(report, 0, 1)
    # the knot conditions fail at that knot only (the motion conditions see the intervals on either side)
    assert {(v.phase, v.knot) for v in report.violations
            if v.condition not in MOTION_CONDITIONS + TIMING_CONDITIONS + ("cost",)} == {(0, 1)}
    worst = max(v.amount for v in report.violations if v.condition == "robust_equilibrium")
    assert 0.1 < worst < 1.0
    # through the CLI: exit 1, one line per violation with phase, knot, condition and amount
    path = tmp_path / "tampered.json"
    path.write_text(json.dumps(data))
    assert cli.main(["verify", str(path)]) == 1
    out = capsys.readouterr().out
    assert "phase 0 (stance), knot 1: robust_equilibrium by " in out
    assert cli.main(["verify", str(path), "--json"]) == 1
    violations = json.loads(capsys.readouterr().out)["violations"]
    assert {"phase", "phase_kind", "knot", "condition", "amount", "detail"} <= set(violations[0])
    assert any(v["condition"] == "robust_equilibrium" and v["phase"] == 0 and v["knot"] == 1 for v in violations)


def test_rejects_a_com_edited_alone(zigzag):
    data = copy.deepcopy(zigzag)
    knot_of(data, 0, 1)["com"][0] += 1.0
    report = verify_data(data)
    assert {"com", "robust_equilibrium"} <= conditions_at(report, 0, 1)


def test_rejects_a_foothold_moved_off_its_segment(zigzag):
    data = copy.deepcopy(zigzag)
    foothold = data["footholds"][1]
    normal = np.array(knot_of(data, 0, 0)["contacts"][1]["normal"])
    old = list(foothold["point"])
    new = list(np.array(old) + 0.05 * normal)
    foothold["point"] = new
    for phase in data["phases"]:                      # every copy of that point moves with it
        for knot in phase["knots"]:
            for contact in knot["contacts"]:
                if contact["point"] == old:
                    contact["point"] = new
            knot["pads"] = [new if pad == old else pad for pad in knot["pads"]]
    report = verify_data(data)
    off = [v for v in report.violations if v.condition == "foothold_on_segment"]
    assert off and off[0].amount == pytest.approx(0.05, rel=1e-6) and "foothold 1" in off[0].detail
    assert "contact" in conditions_at(report, 0, 0)


def test_rejects_a_foothold_slid_past_its_margin(zigzag):
    data = copy.deepcopy(zigzag)
    data["footholds"][4]["s"] = 0.05          # segment 4, foothold_margin 0.2
    report = verify_data(data)
    assert "foothold_margin" in {v.condition for v in report.violations}


def test_rejects_a_three_leg_stance_knot_outside_the_frictionless_strip(zigzag):
    """COM moved just past the frictionless strip (a lambda < margin) yet inside the frictional robust region."""
    data = copy.deepcopy(zigzag)
    knot = knot_of(data, 0, 1)
    contacts = [Contact(c["point"], c["normal"], c["mu"], 1 / 2.5) for c in knot["contacts"]]
    lo, hi = equilibrium_region(contacts).x_interval
    move_base(data, 0, 1, hi + 0.01 - knot["com"][0])
    report = verify_data(data)
    # the knot's stored values (forces, lambdas, margins) were not updated with the COM: stale, rejected too
    assert conditions_at(report, 0, 1) - set(MOTION_CONDITIONS) == {"three_leg_lambda", "stored_values"}, \
        report.format()


def test_rejects_liftoff_off_the_equilibrium_line_and_unstable_kappa(zigzag):
    data = copy.deepcopy(zigzag)
    move_base(data, 1, 0, 0.01)
    assert "equilibrium_line" in conditions_at(verify_data(data), 1, 0)
    data = copy.deepcopy(zigzag)
    move_base(data, 1, 0, 0.0, 3.0)                   # far above the top of the stable half-line
    report = verify_data(data)
    assert "liftoff_curvature" in conditions_at(report, 1, 0)
    # the swing's sliding cone cannot be built on an unstable liftoff: said, not crashed
    assert "bounded_sliding" in conditions_at(report, 1, 1)


def test_rejects_a_swing_com_outside_the_sliding_cone(zigzag):
    data = copy.deepcopy(zigzag)
    move_base(data, 1, 2, 0.2)
    assert "bounded_sliding" in conditions_at(verify_data(data), 1, 2)


def test_rejects_reach_and_clearance(zigzag):
    data = copy.deepcopy(zigzag)
    knot = knot_of(data, 1, 2)
    knot["pads"][0] = [knot["pads"][0][0], knot["pads"][0][1] - 0.5]     # swinging pad into the ground
    knot["com"][1] -= 0.5 / 13
    assert "pad_clearance" in conditions_at(verify_data(data), 1, 2)
    data = copy.deepcopy(zigzag)
    drop = 2 * knot_of(data, 0, 2)["margins"]["base_clearance"] + 0.1    # [m] the base, well below its clearance
    move_base(data, 0, 2, 0.0, -drop * 10 / 13)
    assert "base_clearance" in conditions_at(verify_data(data), 0, 2)
    data = copy.deepcopy(zigzag)
    move_base(data, 0, 2, 0.0, 2.0)
    assert "reach" in conditions_at(verify_data(data), 0, 2)


def test_rejects_tampered_contact_data_and_status(zigzag):
    data = copy.deepcopy(zigzag)
    knot_of(data, 2, 1)["contacts"][0]["mu"] = 5.0
    knot_of(data, 2, 2)["contacts"][1]["normal"] = [0.0, 1.0]
    report = verify_data(data)
    assert "contact" in conditions_at(report, 2, 1) and "contact" in conditions_at(report, 2, 2)
    data = copy.deepcopy(zigzag)
    data["status"] = "failed"
    assert [v.condition for v in verify_data(data).violations] == ["status"]


def test_rejects_a_schedule_that_is_not_the_gait(zigzag):
    data = copy.deepcopy(zigzag)
    data["phases"][1]["swing_leg"] = 2
    assert "schedule" in {v.condition for v in verify_data(data).violations}
    data = copy.deepcopy(zigzag)
    del data["phases"][1]["knots"][3]
    assert "schedule" in {v.condition for v in verify_data(data).violations}


def test_rejects_garbage_stored_values_without_using_them(zigzag):
    """Garbage stored forces, lambdas, margins and kappa_G are rejected at every knot, as stored_values only:
    no physical condition is decided from the NLP's numbers."""
    data = copy.deepcopy(zigzag)
    for phase in data["phases"]:
        for knot in phase["knots"]:
            knot["forces"] = [[[-1e3, 5.0] for _ in knot["contacts"]] for _ in range(4)]
            knot["lambdas"] = [-1.0 for _ in knot["contacts"]]
            knot["margins"] = {name: -1.0 for name in knot["margins"]}
            knot["kappa_G"] = 7.0 if knot["kappa_G"] is not None else None
    report = verify_data(data)
    # and the robustness term of the cost, which the stored forces' margins no longer give
    assert {v.condition for v in report.violations} == {"stored_values", "cost"}
    knots = [(p, i) for p, phase in enumerate(data["phases"]) for i in range(len(phase["knots"]))]
    assert {(v.phase, v.knot) for v in report.violations if v.condition == "stored_values"} == set(knots)
    details = " ".join(v.detail for v in report.violations)
    for field in ("stored forces[0][0] = (-1000, 5) N", "stored lambdas[0] = -1 ",
                  "stored margins.three_leg_lambda = -1 ",
                  "stored margins.reach = -1 ", "stored kappa_G = 7 "):
        assert field in details, field


# --- climb plan refuses to write a plan that fails verification --------------------------------------------

def test_report_error_is_exit_3(zigzag):
    data = copy.deepcopy(zigzag)
    move_base(data, 0, 1, 1.0)
    error = verify_data(data).error()
    assert isinstance(error, VerificationError) and error.exit_code == EXIT_NO_PLAN == 3
    assert str(error).startswith("no plan written: the solution fails independent verification: phase 0 (stance), knot 1")


def test_climb_plan_refuses_to_write_a_plan_failing_verification(zigzag, tmp_path, monkeypatch, capsys):
    from planner.strategy import attempts as strategy
    data = copy.deepcopy(zigzag)
    move_base(data, 0, 1, 1.0)
    monkeypatch.setattr(strategy, "plan_from_solution", lambda solution, *a, **k: plan_from_dict(data, "bad"))
    # every attempt's plan is replaced by the bad one, so its solve does not matter: the default plan's
    # solution stands in for each of the five (which took five real solves, ~20 s)
    solution = solved("zigzag_30")[0]
    monkeypatch.setattr(strategy, "solve", lambda scenario, listener=None, **options: solution)
    output = tmp_path / "plan.json"
    code = cli.main(["plan", str(ROOT / "scenarios" / "zigzag_30.toml"), "-o", str(output)])
    err = capsys.readouterr().err
    assert code == 3 and "fails independent verification" in err and "robust_equilibrium" in err
    assert not output.exists()


def test_verify_through_the_real_entry_point(tmp_path):
    path = tmp_path / "plan.json"
    solved("zigzag_30")[1].write(path)
    climb = Path(sys.executable).with_name("climb")      # the console script of pyproject.toml
    result = subprocess.run([str(climb), "verify", str(path)], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "checks hold" in result.stdout
