"""`climb verify --scenario FILE`: a plan is checked against the user's scenario file, not the copy it embeds.

The forged plans are the default plan with its embedded scenario weakened (no
disturbance box, more friction, a 5 m sliding tolerance) and its stored values
made consistent with the weakened copy, so that `climb verify` alone accepts
them; some also carry an edit only the weakened copy allows (forces for no
disturbance, forces that need the extra friction, a COM shift past the real
sliding cone).
The stored values are recomputed here with our own cone decomposition, the
equilibrium LP and the models' sliding functions.
"""

import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest

from models import Contact, Terrain, Wrench
from models.equilibrium import equilibrium_multipliers
from models.sliding import equilibrium_shift, exact_excursion, sliding_lever_arms
from planner import cli
from planner.inputs.scenario import load_scenario
from planner.inputs.scenario_diff import differences, format_difference
from planner.nlp.solve import solve
from planner.plan.body import radius_of_gyration, stance_internal_force, stance_strong_margin
from planner.plan.document import _json_ready, plan_from_solution
from planner.plan.reader import plan_from_dict, scenario_from_dict
from planner.plan.timing import encode_samples, time_plan
from planner.verify.knots import verify_plan
from tests.planning import scenario_path, solved
from tests.stored_margins import restore_sliding_margins

ROOT = Path(__file__).resolve().parents[2]
REAL = str(ROOT / "scenarios" / "zigzag_30.toml")
SQUEEZE = 40.0        # [N] internal force between two contacts: outside the mu = 0.5 cones, inside mu = 1


@pytest.fixture(scope="module")
def zigzag():
    """The default plan as JSON data (edit a deep copy)."""
    return solved("zigzag_30")[1].to_dict()


def run(capsys, *argv):
    code = cli.main(["verify", *map(str, argv)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def write(tmp_path, data, name="forged.json"):
    path = tmp_path / name
    path.write_text(json.dumps(data))
    return path


# --- forging: stored values made consistent with a weakened embedded scenario ---------------------------------

def weight_of(data):
    robot = data["scenario"]["robot"]
    return (robot["base_mass"] + robot["legs"] * robot["pad_mass"]) * data["scenario"]["gravity"]


def cone_multipliers(contact, force, mu=None):
    """[N] the two cone-edge multipliers of ``force`` at a stored contact, (n + mu t, n - mu t) / sqrt(1 + mu^2)."""
    mu = contact["mu"] if mu is None else mu
    n = np.array(contact["normal"])
    t = np.array([-n[1], n[0]])
    edges = np.column_stack([n + mu * t, n - mu * t]) / math.hypot(1.0, mu)
    return np.linalg.solve(edges, np.array(force, dtype=float))


def knots(data):
    """``(phase, index, knot, liftoff knot of the running swing)`` in plan order."""
    liftoff = None
    for p, phase in enumerate(data["phases"]):
        for i, knot in enumerate(phase["knots"]):
            if knot["liftoff"]:
                liftoff = knot
            yield p, i, knot, liftoff


def force_sets(data, knot, phase):
    """``[(per-vertex forces, their contacts)]`` of a knot: its forces, and at a touchdown knot the forces of
    the touchdown instant, carried by the contacts other than the arriving leg."""
    sets = [(knot["forces"], knot["contacts"])]
    if knot.get("touchdown_forces") is not None:
        arriving = data["phases"][phase - 1]["swing_leg"]
        sets.append((knot["touchdown_forces"], [c for c in knot["contacts"] if c["leg"] != arriving]))
    return sets


def restore_force_margins(data):
    """Every knot's robust_equilibrium margin: the smallest cone-edge multiplier of its stored forces, / (M g); and the
    values that follow the embedded scenario's contacts and box: the strong margin and the internal force."""
    weight = weight_of(data)
    scenario = scenario_from_dict(data["scenario"])
    vertices = scenario.disturbance.vertices()
    for p, _, knot, _ in knots(data):
        sets = force_sets(data, knot, p)
        knot["margins"]["robust_equilibrium"] = min(min(cone_multipliers(c, f)) for forces, contacts in sets
                                                    for vertex in forces for c, f in zip(contacts, vertex)) / weight
        stances = [([Contact(tuple(c["point"]), tuple(c["normal"]), c["mu"]) for c in contacts], knot["com"])
                   for _, contacts in sets]
        radius = radius_of_gyration(knot["com"], knot["base"], knot["pads"], scenario.robot)
        knot["margins"]["strong_equilibrium"] = (stance_strong_margin(stances, radius, vertices)
                                                 - scenario.stability.strong_margin)
        knot["internal_force"] = stance_internal_force(stances, vertices, weight)


def restore_cost(data):
    """The cost terms a forger stores with the knots: minus the mean stored force margin, the sum of the stored
    squared rotations, the squared knot-to-knot motion of base and pads; their weighted sum."""
    knots_ = [knot for phase in data["phases"] for knot in phase["knots"]]
    terms = data["cost_terms"]
    terms["robustness"]["value"] = -float(np.mean([k["margins"]["robust_equilibrium"] for k in knots_]))
    terms["sliding"]["value"] = sum(k["predicted_sliding"]["rotation"] ** 2 for k in knots_ if k["predicted_sliding"])
    terms["smoothness"]["value"] = float(sum(np.sum(np.diff([k[key] for k in knots_], axis=0) ** 2)
                                             for key in ("base", "pads")))
    for term in terms.values():
        term["weighted"] = term["weight"] * term["value"]
    data["cost"] = sum(term["weighted"] for term in terms.values())


def weaken(data, box=False, mu=None, tolerance=None):
    """A deep copy whose embedded scenario is weakened, every stored value following it."""
    data = copy.deepcopy(data)
    scenario = data["scenario"]
    if box:          # the nominal forces: for a symmetric box, the mean of the four vertices' (eq. 1 is linear)
        assert all(lo == -hi for lo, hi in scenario["disturbance"].values())
        scenario["disturbance"] = data["disturbance"] = {"p": [0.0, 0.0], "q": [0.0, 0.0]}
        scenario["external"] = {"p": [0.0, 0.0], "q": [0.0, 0.0]}
        for _, _, knot, _ in knots(data):
            for key in ("forces", "touchdown_forces"):
                if knot.get(key) is not None:
                    mean = np.mean(knot[key], axis=0)
                    knot[key] = [mean.tolist() for _ in range(4)]
    if mu is not None:
        scenario["terrain"]["mu"] = [mu] * len(scenario["terrain"]["mu"])
        for _, _, knot, _ in knots(data):
            for contact in knot["contacts"]:
                contact["mu"] = mu
    if tolerance is not None:
        scenario["stability"]["sliding_tolerance"] = tolerance
    restore_force_margins(data)
    data = restore_sliding_margins(data)
    restore_cost(data)
    retime(data)
    return data


def retime(data):
    """The timing and trajectory of ``data``'s knots under its embedded scenario, as a forger would store them."""
    timing, trajectory = time_plan(plan_from_dict(data), scenario_from_dict(data["scenario"]))
    data["timing"] = _json_ready(timing)
    data["trajectory"] = None if trajectory is None else {**trajectory,
                                                           "samples": encode_samples(trajectory["samples"])}


def squeeze(data, phase, knot, force=SQUEEZE):
    """Push contacts 0 and 1 of a knot towards each other: no net force or torque, more friction needed."""
    k = data["phases"][phase]["knots"][knot]
    x0, x1 = (np.array(k["contacts"][j]["point"]) for j in (0, 1))
    d = (x1 - x0) / np.linalg.norm(x1 - x0)
    for vertex in k["forces"]:
        vertex[0] = list(np.array(vertex[0]) - force * d)
        vertex[1] = list(np.array(vertex[1]) + force * d)
    restore_force_margins(data)
    restore_cost(data)


def shift_swing_com(data, phase, index, dx):
    """Move the COM of a swing knot by ``dx`` (the base carries it) and recompute that knot's stored values."""
    scenario, robot = data["scenario"], data["scenario"]["robot"]
    total = robot["base_mass"] + robot["legs"] * robot["pad_mass"]
    knot, liftoff = next((k, lift) for p, i, k, lift in knots(data) if (p, i) == (phase, index))
    knot["base"][0] += dx * total / robot["base_mass"]
    knot["com"][0] += dx
    curvature = 1.0 / robot["pad_radius"]
    contacts = [Contact(c["point"], c["normal"], c["mu"], curvature) for c in knot["contacts"]]
    lifted = [Contact(c["point"], c["normal"], c["mu"], curvature) for c in liftoff["contacts"]]
    weight, box = weight_of(data), scenario["disturbance"]
    forces = []
    for p in box["p"]:
        for q in box["q"]:          # WrenchBox.vertices order
            m = equilibrium_multipliers(contacts, knot["com"], Wrench((p, -1.0), q))
            assert m is not None, "the shifted COM must stay in the embedded scenario's robust region"
            forces.append([list(weight * (m[2 * j] * np.array(c.edges[0]) + m[2 * j + 1] * np.array(c.edges[1])))
                           for j, c in enumerate(contacts)])
    knot["forces"] = forces
    restore_force_margins(data)
    com0, shift = liftoff["com"], np.subtract(knot["com"], liftoff["com"])
    rotation = equilibrium_shift(lifted, com0, shift)[0]
    travel = exact_excursion(lifted, knot["com"]).travel
    knot["predicted_sliding"].update(rotation=rotation, excursion=list(travel),
                                     footprint=[arm * abs(rotation) for arm in sliding_lever_arms(lifted)])
    vertices = np.array(scenario["terrain"]["vertices"])
    rooms = []
    for contact, moved in zip(liftoff["contacts"], travel):
        foothold = min(data["footholds"], key=lambda f: math.dist(f["point"], contact["point"]))
        length = math.dist(vertices[foothold["segment"]], vertices[foothold["segment"] + 1])
        rooms.append(min(foothold["s"] + moved, length - foothold["s"] - moved))
    knot["margins"]["footprint_on_segment"] = min(rooms)
    distances = [math.dist(pad, knot["base"]) for pad in knot["pads"]]
    lo, hi = robot["reach"]
    knot["margins"]["reach"] = min(min(distances) - lo, hi - max(distances))
    terrain = Terrain(scenario["terrain"]["vertices"], scenario["terrain"]["mu"])
    swinging = data["phases"][phase]["swing_leg"]
    knot["margins"]["base_clearance"] = terrain.signed_distance(knot["base"]) - robot["base_clearance"]
    knot["margins"]["pad_clearance"] = terrain.signed_distance(knot["pads"][swinging]) - robot["pad_clearance"]
    data.update(restore_sliding_margins(data))       # under the inertial tilt, as the planner stores them
    restore_cost(data)
    retime(data)


# --- the default plan and the real file ------------------------------------------------------------------------

def test_the_default_plan_against_its_own_file_has_no_differences(zigzag, tmp_path, capsys):
    path = write(tmp_path, zigzag, "plan.json")
    code, out, _ = run(capsys, path, "--scenario", REAL)
    assert code == 0 and "checks hold" in out
    assert out.rstrip().endswith("scenario: checked against the scenario file, identical to the plan's embedded copy")
    code, out, _ = run(capsys, path, "--scenario", REAL, "--json")
    report = json.loads(out)
    assert code == 0 and report["scenario_source"] == "file" and report["differences"] == []
    assert report["scenario_file"] == REAL


def test_without_scenario_the_report_says_it_trusted_the_embedded_copy(zigzag, tmp_path, capsys):
    path = write(tmp_path, zigzag, "plan.json")
    code, out, _ = run(capsys, path)
    lines = out.splitlines()
    total = json.loads(path.read_text())["timing"]["total"]
    assert code == 0 and len(lines) == 3 and "checks hold" in lines[0] and lines[1].startswith(f"timing: {total:.4g} s")
    assert lines[2].startswith("scenario: trusted the embedded scenario") and "--scenario FILE" in lines[2]
    code, out, _ = run(capsys, path, "--json")
    report = json.loads(out)
    assert report["scenario_source"] == "embedded" and report["scenario_file"] is None and report["differences"] == []


def test_a_missing_or_bad_scenario_file_is_exit_2_in_one_line(zigzag, tmp_path, capsys):
    path = write(tmp_path, zigzag, "plan.json")
    code, out, err = run(capsys, path, "--scenario", tmp_path / "missing.toml")
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1 and "missing.toml" in err
    bad = tmp_path / "bad.toml"
    bad.write_text(Path(REAL).read_text().replace("reach = [0.3, 1.8]", "reach = [1.8, 0.3]"))
    code, out, err = run(capsys, path, "--scenario", bad)
    assert code == 2 and out == "" and err.strip().splitlines() == [
        f"climb: {bad}: key 'robot.reach': must be [lo, hi] with lo <= hi, got [1.8, 0.3]"]
    with pytest.raises(SystemExit) as exit_:             # --steps overrides the file's gait: it needs a file
        cli.main(["verify", str(path), "--steps", "2"])
    assert exit_.value.code == 2


# --- weakened embedded scenarios -----------------------------------------------------------------------------------

WEAKENINGS = {
    "no box": (dict(box=True), {"disturbance.p[0]: plan 0, file -0.05", "disturbance.p[1]: plan 0, file 0.05",
                                "disturbance.q[0]: plan 0, file -0.02", "disturbance.q[1]: plan 0, file 0.02",
                                "external.p[0]: plan 0, file -0.025", "external.p[1]: plan 0, file 0.025",
                                "external.q[0]: plan 0, file -0.01", "external.q[1]: plan 0, file 0.01"}),
    "mu 1": (dict(mu=1.0), {f"terrain.mu[{s}]: plan 1, file 0.5" for s in range(8)}),
    "tolerance 5 m": (dict(tolerance=5.0), {"stability.sliding_tolerance: plan 5, file 0.2"}),
}
WEAKENINGS["all three"] = ({key: value for weakening, _ in WEAKENINGS.values() for key, value in weakening.items()},
                           set().union(*(lines for _, lines in WEAKENINGS.values())))


def check_forgery(data, tmp_path, capsys, expected_differences):
    """Accepted on its embedded copy, rejected against the real file; returns the rejected conditions."""
    path = write(tmp_path, data)
    code, out, _ = run(capsys, path)
    assert code == 0, out
    assert "trusted the embedded scenario" in out
    code, out, _ = run(capsys, path, "--scenario", REAL)
    assert code == 1, out
    listed = out.split("difference(s) from the plan's embedded copy:\n")[1].splitlines()
    assert {line.strip() for line in listed} == expected_differences
    code, out, _ = run(capsys, path, "--scenario", REAL, "--json")
    report = json.loads(out)
    assert code == 1 and report["scenario_source"] == "file" and len(report["differences"]) == len(listed)
    return {v["condition"] for v in report["violations"]}, report["violations"]


@pytest.mark.parametrize("name", WEAKENINGS)
def test_a_weakened_embedded_scenario_fails_against_the_file(zigzag, tmp_path, capsys, name):
    weakening, lines = WEAKENINGS[name]
    conditions, _ = check_forgery(weaken(zigzag, **weakening), tmp_path, capsys, lines)
    # the stored values follow the weakened copy (e.g. the margins), and the real file gives others
    assert "stored_values" in conditions
    if "box" in weakening:
        assert "disturbance" in conditions
    if "mu" in weakening:
        assert "contact" in conditions      # the plan's contacts say mu = 1 where the terrain has 0.5


def test_forces_that_need_more_friction_pass_only_the_raised_mu(zigzag, tmp_path, capsys):
    data = weaken(zigzag, mu=1.0)
    squeeze(data, 0, 1)
    knot = data["phases"][0]["knots"][1]
    real = min(min(cone_multipliers(c, f, 0.5)) for v in knot["forces"] for c, f in zip(knot["contacts"], v))
    raised = min(min(cone_multipliers(c, f)) for v in knot["forces"] for c, f in zip(knot["contacts"], v))
    assert real < -1.0 < 1.0 < raised                  # [N] outside the real cones, inside the raised ones
    _, violations = check_forgery(data, tmp_path, capsys, WEAKENINGS["mu 1"][1])
    outside = [v for v in violations if v["condition"] == "stored_values" and "outside the friction cone" in v["detail"]]
    assert {(v["phase"], v["knot"]) for v in outside} == {(0, 1)}
    assert all("(mu = 0.5)" in v["detail"] for v in outside)


def test_a_com_shift_past_the_real_sliding_cone_passes_only_the_5_m_tolerance(zigzag, tmp_path, capsys):
    data = weaken(zigzag, tolerance=5.0)
    shift_swing_com(data, 1, 1, 0.2)
    conditions, violations = check_forgery(data, tmp_path, capsys, WEAKENINGS["tolerance 5 m"][1])
    assert "bounded_sliding" in conditions and "robust_equilibrium" not in conditions
    assert any(v["condition"] == "bounded_sliding" and (v["phase"], v["knot"]) == (1, 1) for v in violations)


def test_all_three_weakenings_with_their_edits(zigzag, tmp_path, capsys):
    data = weaken(zigzag, box=True, mu=1.0, tolerance=5.0)
    shift_swing_com(data, 1, 1, 0.2)
    squeeze(data, 0, 1)
    conditions, violations = check_forgery(data, tmp_path, capsys, WEAKENINGS["all three"][1])
    assert {"bounded_sliding", "disturbance", "contact", "stored_values"} <= conditions
    assert {(v["phase"], v["knot"]) for v in violations if v["condition"] == "bounded_sliding"} == {(1, 1)}
    details = [v["detail"] for v in violations if v["condition"] == "stored_values"]
    assert any("outside the friction cone of its contact (mu = 0.5)" in d for d in details)    # the squeeze
    assert any(d.startswith("stored forces[0] (box vertex p = -0.05, q = -0.02) leave") for d in details)   # no box


# --- --steps ---------------------------------------------------------------------------------------------------------

def test_steps_overrides_the_files_swings(tmp_path, capsys):
    scenario = load_scenario(scenario_path("long_zigzag"), swings=2)      # as `climb plan --steps 2`
    path = tmp_path / "plan.json"
    plan_from_solution(solve(scenario)).write(path)
    code, out, _ = run(capsys, path, "--scenario", scenario_path("long_zigzag"), "--steps", 2)
    assert code == 0 and out.rstrip().endswith("identical to the plan's embedded copy"), out
    code, out, _ = run(capsys, path, "--scenario", scenario_path("long_zigzag"))
    assert code == 1 and "plan: schedule: phases are" in out
    assert out.rstrip().endswith("  gait.swings: plan 2, file 16")


def test_differences_walk_every_key(zigzag):
    """Nested keys, list items, lists of other lengths, numbers to 1e-12 relative, strings exactly."""
    real = load_scenario(REAL)
    plan = plan_from_dict(copy.deepcopy(zigzag)).scenario
    edited = copy.deepcopy(plan)
    edited["description"] += "!"
    edited["terrain"]["mu"][3] = 0.5 * (1 + 1e-13)                 # the same number
    edited["robot"]["reach"][1] = 1.9
    edited["gait"]["targets"] = [3, 4]
    assert differences(scenario_from_dict(edited), real) == [
        {"key": "robot.reach[1]", "plan": 1.9, "file": 1.8},
        {"key": "gait.targets", "plan": [3, 4], "file": None},
        {"key": "description", "plan": real.description + "!", "file": real.description}]
    longer = copy.deepcopy(plan)
    (x, y), = longer["terrain"]["vertices"][-1:]
    longer["terrain"]["vertices"].append([x + 1.0, y])           # one more segment: lists of other lengths
    longer["terrain"]["mu"].append(0.5)
    found = differences(scenario_from_dict(longer), real)
    assert [d["key"] for d in found] == ["terrain.vertices", "terrain.mu"]
    assert found[0]["plan"] == longer["terrain"]["vertices"]
    assert format_difference(found[1]) == ("terrain.mu: plan [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5], "
                                           "file [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]")
    text = format_difference(found[0])                            # long values are shortened
    assert text.startswith("terrain.vertices: plan [[0.0, 0.0], [0.866") and "..., file [[0.0, 0.0]" in text
