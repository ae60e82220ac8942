"""The JSON Schema of the plan file (planner/plan/schemas/climb.plan-4.schema.json) against real plan files.

Every plan of every shipped scenario, as `Plan.write` writes it, validates: the feasible ones solved by the
tests (tests/planning.py), an untimed one, and the failed plan `climb plan --keep-failed` writes for the
infeasible scenario. The schema is strict enough to fail: mutated plans (a renamed margin, a missing field,
a wrong type, a negative index, an extra key, ...) are invalid. The schema names the same fields as the
dataclasses of `planner.plan.document`, so a new field cannot be left out of it.
"""

import copy
import dataclasses
import fnmatch
import json
import tomllib
from pathlib import Path

import jsonschema
import pytest

from planner import cli
from planner.inputs.scenario import load_scenario
from planner.plan.document import MARGINS, SCHEMA, Plan, PlanContact, PlanKnot, PlanPhase, schema_path
from planner.plan.timing import time_plan
from tests.planning import FAST, FEASIBLE, INFEASIBLE, SCENARIOS, scenario_path, solved

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def schema():
    return json.loads(schema_path().read_text())


@pytest.fixture(scope="module")
def validator(schema):
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def written(plan, path):
    """The JSON of ``plan`` as its file holds it."""
    plan.write(path)
    return json.loads(path.read_text())


def errors(validator, data):
    return [f"{'/'.join(map(str, e.absolute_path))}: {e.message}" for e in validator.iter_errors(data)]


# --- the schema file -------------------------------------------------------------------------------------------

def test_the_schema_is_draft_2020_12_of_the_current_format(schema):
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert schema["properties"]["schema"] == {"const": SCHEMA, "description": "The file format."}
    assert schema_path().name == "climb.plan-4.schema.json" and schema_path().parent.name == "schemas"


def test_the_schema_ships_with_the_package():
    """pyproject's package data carries the schema into a (non-editable) install."""
    patterns = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["planner.plan"]
    relative = schema_path().relative_to(ROOT / "planner" / "plan").as_posix()
    assert any(fnmatch.fnmatch(relative, pattern) for pattern in patterns), patterns


def _properties(schema, name):
    return set(schema["$defs"][name]["properties"])


def test_the_schema_names_every_field_of_the_plan(schema):
    assert set(schema["properties"]) == {f.name for f in dataclasses.fields(Plan)}
    assert set(schema["required"]) == set(schema["properties"])
    assert _properties(schema, "phase") == {f.name for f in dataclasses.fields(PlanPhase)}
    assert _properties(schema, "knot") == {f.name for f in dataclasses.fields(PlanKnot)}
    assert _properties(schema, "contact") == {f.name for f in dataclasses.fields(PlanContact)}
    assert tuple(schema["$defs"]["margins"]["required"]) == MARGINS
    assert _properties(schema, "margins") == set(MARGINS)
    scenario = load_scenario(scenario_path("zigzag_30")).to_dict()
    assert _properties(schema, "scenario") == set(scenario)
    for key, value in scenario.items():
        spec = schema["$defs"]["scenario"]["properties"][key]
        if isinstance(value, dict) and "properties" in spec:
            assert set(spec["properties"]) == set(value), key


def test_every_field_is_described_with_its_unit(schema):
    """Every field of the knots, the margins and the top level says what it is; every margin its unit."""
    for properties in (schema["properties"], schema["$defs"]["knot"]["properties"],
                       schema["$defs"]["margins"]["properties"], schema["$defs"]["contact"]["properties"]):
        for name, spec in properties.items():
            if name not in ("leg", "margins", "forces", "scenario"):   # described where they are defined
                assert spec.get("description"), name
    for name, spec in schema["$defs"]["margins"]["properties"].items():
        assert spec["description"].split()[0] in ("[-]", "[m]"), name


# --- every shipped plan validates -------------------------------------------------------------------------------

def test_every_shipped_scenario_is_covered():
    # a [goal] scenario's plan is validated by tests/strategy/test_goal_search.py (the search plans it)
    assert {path.stem for path in SCENARIOS.glob("*.toml")} == set(FEASIBLE) | {INFEASIBLE, "rocky_climb"}


@pytest.mark.parametrize("name", [pytest.param(n, marks=() if n in FAST else pytest.mark.slow) for n in FEASIBLE])
def test_every_shipped_plan_validates(validator, name, tmp_path):
    _, plan = solved(name)
    data = written(plan, tmp_path / "plan.json")
    assert data["trajectory"] is not None
    assert errors(validator, data) == []


def test_an_untimed_plan_validates(validator, tmp_path):
    scenario, (_, plan) = load_scenario(scenario_path("zigzag_30")), solved("zigzag_30")
    no_room = dataclasses.replace(scenario, external=scenario.disturbance)    # no inertial budget: untimed
    timing, trajectory = time_plan(plan, no_room)
    data = written(dataclasses.replace(plan, timing=timing, trajectory=trajectory), tmp_path / "plan.json")
    assert data["trajectory"] is None and data["timing"]["untimed"]
    assert errors(validator, data) == []


@pytest.fixture(scope="module")
def failed(tmp_path_factory):
    """The failed plan of the infeasible scenario, written by climb plan --keep-failed (one attempt of five: the
    failed plan is the first attempt's either way)."""
    folder = tmp_path_factory.mktemp("failed")
    text = scenario_path(INFEASIBLE).read_text()
    assert "\n[solver]\n" in text
    scenario = folder / f"{INFEASIBLE}.toml"
    scenario.write_text(text.replace("\n[solver]\n", "\n[solver]\nattempts = 1\n"))
    out = folder / "plan.json"
    assert cli.main(["plan", str(scenario), "-o", str(out), "--keep-failed"]) == 3
    return json.loads(out.read_text())


def test_the_failed_plan_validates(validator, failed):
    assert failed["status"] == "failed" and failed["diagnosis"]["family"]
    assert errors(validator, failed) == []


# --- and the schema fails what is not a plan ---------------------------------------------------------------------

def knot(data, phase, index):
    return data["phases"][phase]["knots"][index]


def rename_margin(data):
    margins = knot(data, 0, 0)["margins"]
    margins["force"] = margins.pop("robust_equilibrium")


def old_clearance(data):
    margins = knot(data, 0, 0)["margins"]
    margins["clearance"] = min(margins.pop("base_clearance"), 1.0)


MUTATIONS = {
    "a margin renamed": rename_margin,
    "the old combined clearance margin": old_clearance,
    "a margin missing": lambda d: knot(d, 1, 2)["margins"].pop("pad_clearance"),
    "a margin as a string": lambda d: knot(d, 1, 2)["margins"].update(bounded_sliding="0.1"),
    "a knot field missing": lambda d: knot(d, 0, 1).pop("com"),
    "a top-level field missing": lambda d: d.pop("timing"),
    "an extra top-level field": lambda d: d.update(comment="hi"),
    "an extra knot field": lambda d: knot(d, 0, 1).update(velocity=[0.0, 0.0]),
    "an older format": lambda d: d.update(schema="climb.plan/2"),
    "a wrong status": lambda d: d.update(status="great"),
    "a COM of three numbers": lambda d: knot(d, 0, 1)["com"].append(0.0),
    "a COM coordinate as a string": lambda d: knot(d, 0, 1)["com"].__setitem__(0, "x"),
    "liftoff as a number": lambda d: knot(d, 1, 0).update(liftoff=1),     # JSON's 1, not true
    "a negative knot index": lambda d: d["timing"]["intervals"][0].update(start=[0, -1]),
    "a sample column that is not base64": lambda d: d["trajectory"]["samples"].update(t="0.0, 0.1"),
    "samples as objects (the older format)": lambda d: d["trajectory"].update(samples=[{"t": 0.0}, {"t": 0.1}]),
    "one sample": lambda d: d["trajectory"]["samples"].update(count=1),
    "a negative segment index": lambda d: d["footholds"][0].update(segment=-1),
    "leg 3": lambda d: knot(d, 0, 0)["contacts"][0].update(leg=3),
    "a stance knot on two contacts": lambda d: knot(d, 0, 1)["contacts"].pop(),
    "a swing knot on three contacts": lambda d: knot(d, 1, 1)["lambdas"].append(0.3),
    "three box vertices": lambda d: knot(d, 0, 1)["forces"].pop(),
    "a swing phase without its leg": lambda d: d["phases"][1].update(swing_leg=None),
    "a stance phase with a swing leg": lambda d: d["phases"][0].update(swing_leg=1),
    "a touchdown knot without its two-leg forces": lambda d: knot(d, 2, 0).update(touchdown_forces=None),
    "two-leg forces away from a touchdown": lambda d: knot(d, 2, 1).update(
        touchdown_forces=knot(d, 2, 0)["touchdown_forces"]),
    "a timed plan without its trajectory": lambda d: d.update(trajectory=None),
    "a negative duration": lambda d: d["timing"]["intervals"][0].update(duration=-0.5),
    "neither a total nor a reason": lambda d: d["timing"].update(total=None),
    "a NaN written as a string": lambda d: d.update(cost="NaN"),
    "a robot with four legs": lambda d: d["scenario"]["robot"].update(legs=4),
    "an unknown scenario key": lambda d: d["scenario"]["stability"].update(margin=0.1),
    "a diagnosis in a feasible plan": lambda d: d.update(diagnosis={"family": "reach"}),
}


@pytest.fixture(scope="module")
def plan_data(tmp_path_factory):
    return written(solved("zigzag_30")[1], tmp_path_factory.mktemp("plan") / "plan.json")


@pytest.mark.parametrize("mutation", MUTATIONS)
def test_a_mutated_plan_fails(validator, plan_data, mutation):
    data = copy.deepcopy(plan_data)
    MUTATIONS[mutation](data)
    assert json.dumps(data) != json.dumps(plan_data)
    assert errors(validator, data), f"{mutation}: still valid"


@pytest.mark.parametrize("edit", [
    lambda d: d["diagnosis"].update(knot=-1),
    lambda d: d["diagnosis"].pop("family"),
    lambda d: d.update(timing={"profile": "x", "intervals": [], "phases": [], "total": 1.0, "untimed": None}),
], ids=["a negative diagnosis knot", "a diagnosis without its family", "a failed plan with timing"])
def test_a_mutated_failed_plan_fails(validator, failed, edit):
    data = copy.deepcopy(failed)
    edit(data)
    assert errors(validator, data)
