"""Plan files of the older formats climb.plan/1 and /2 stay readable and verifiable.

Both stored the margins under their old names (force, strong, lambda, kappa_G, sliding, footprint, reach) and
one combined clearance margin, the smaller of the base's and the swinging pad's. The reader maps the old names
1:1, checks the combined clearance for its shape and drops it (which of the two it was is not in the file):
base_clearance and pad_clearance read as not stored, and `climb verify` says so.
"""

import dataclasses
import json

import pytest

from planner import cli
from planner.base.errors import PlanFileError
from planner.plan.document import MARGINS
from planner.plan.reader import margins_not_stored, plan_from_dict, read_plan
from planner.verify.knots import verify_plan
from tests.legacy_plans import OLD_NAMES, as_old_file, quasi_static
from tests.planning import solved


@pytest.fixture(scope="module")
def current():
    """A current file of the plan the planner before climb.plan/4 would have made (`quasi_static`)."""
    solution, plan = solved("zigzag_30")
    return quasi_static(plan, solution.scenario).to_dict()


@pytest.mark.parametrize("schema", ["climb.plan/1", "climb.plan/2"])
def test_old_margins_read_under_their_names(current, schema):
    plan = plan_from_dict(as_old_file(current, schema))
    assert plan.schema == schema
    assert margins_not_stored(schema) == ("base_clearance", "pad_clearance")
    for (_, _, knot), phase_knots in zip(plan.knots, [k for ph in current["phases"] for k in ph["knots"]]):
        assert tuple(knot.margins) == MARGINS
        for name in OLD_NAMES:
            assert knot.margins[name] == phase_knots["margins"][name]
        assert knot.margins["base_clearance"] is None and knot.margins["pad_clearance"] is None
    assert (plan.timing is None) == (schema == "climb.plan/1")     # a /2 file keeps its timing and trajectory
    assert (plan.trajectory is None) == (schema == "climb.plan/1")


def test_current_files_store_every_margin(current):
    assert margins_not_stored(current["schema"]) == ()
    assert all(set(knot["margins"]) == set(MARGINS) for phase in current["phases"] for knot in phase["knots"])


@pytest.mark.parametrize("schema", ["climb.plan/1", "climb.plan/2"])
def test_verify_recomputes_what_an_old_file_does_not_store_and_says_so(current, schema, tmp_path, capsys):
    path = tmp_path / "old.json"
    path.write_text(json.dumps(as_old_file(current, schema)))
    report = verify_plan(read_plan(path))
    assert report.ok, report.format()
    assert report.margins_not_stored == ("base_clearance", "pad_clearance")
    assert {"base_clearance", "pad_clearance"} <= set(report.worst)     # the conditions were checked all the same
    assert report.to_dict()["margins_not_stored"] == ["base_clearance", "pad_clearance"]
    assert cli.main(["verify", str(path)]) == 0
    out = capsys.readouterr().out
    assert (f"stored margins: base_clearance and pad_clearance are not in this {schema} file (it stores one combined "
            f"clearance margin, which is not compared); their conditions were checked at every knot") in out


def test_a_current_file_reports_no_missing_margins(current):
    report = verify_plan(plan_from_dict(current))
    assert report.margins_not_stored == () and "stored margins:" not in report.format()


def test_an_old_file_still_checks_its_stored_margins(current):
    data = as_old_file(current, "climb.plan/2")
    data["phases"][0]["knots"][1]["margins"]["lambda"] += 0.003
    report = verify_plan(plan_from_dict(data))
    assert [v.detail.split(" = ")[0] for v in report.violations] == ["stored margins.three_leg_lambda"]


@pytest.mark.parametrize("edit, field, message", [
    (lambda m: m.update(clearance="x"), "margins.clearance", "must be a finite number or null, got \"x\""),
    (lambda m: m.pop("clearance"), "margins.clearance", "is missing"),
    (lambda m: m.pop("force"), "margins.force", "is missing"),
])
def test_hostile_old_margins_are_named(current, tmp_path, capsys, edit, field, message):
    data = as_old_file(current, "climb.plan/2")
    edit(data["phases"][0]["knots"][2]["margins"])
    path = tmp_path / "old.json"
    path.write_text(json.dumps(data))
    assert cli.main(["verify", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"climb: {path}: field 'phases[0].knots[2].{field}': {message}"
    with pytest.raises(PlanFileError):
        read_plan(path)


def test_a_current_file_with_old_names_is_refused(current):
    """Old names in a climb.plan/3 file are not guessed at: the first missing margin is named."""
    data = as_old_file(current, "climb.plan/2")
    data["schema"] = current["schema"]
    missing = r"field 'phases\[0\]\.knots\[0\]\.margins\.robust_equilibrium': is missing"
    with pytest.raises(PlanFileError, match=missing):
        plan_from_dict(data)


def test_a_climb_plan_3_file_reads_its_sample_objects_as_the_same_columns(current):
    """climb.plan/3 stored one JSON object per sample; read, they are the columns a climb.plan/4 file encodes, and
    the plan verifies."""
    old, new = plan_from_dict(as_old_file(current, "climb.plan/3")), plan_from_dict(current)
    assert old.schema == "climb.plan/3" and len(old.trajectory["samples"]) > 1000
    assert dataclasses.replace(old.trajectory["samples"], s=None, s_dot=None, s_ddot=None) == dataclasses.replace(
        new.trajectory["samples"], s=None, s_dot=None, s_ddot=None)     # /3 had no path parameter
    assert verify_plan(old).ok


def test_a_climb_plan_3_trajectory_is_refused_for_export_naming_its_missing_time_law(current, tmp_path, capsys):
    path, table = tmp_path / "old.json", tmp_path / "old.csv"
    path.write_text(json.dumps(as_old_file(current, "climb.plan/3")))
    assert cli.main(["export", str(path), "--csv", str(table)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "climb.plan/3" in err and "no time law" in err and not table.exists()
