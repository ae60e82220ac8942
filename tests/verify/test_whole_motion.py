"""`climb verify` checks the motion between knots and the touchdown instants, not only the knots.

Each tampered plan is the default plan with a few numbers edited so that every knot
condition that `climb verify` had before this check still holds where the edit is meant
to break only the motion: the old verifier would have accepted it.
"""

import copy
import re

import numpy as np
import pytest

from models import Contact
from models.equilibrium import feasible_region
from planner.plan.reader import plan_from_dict
from planner.verify.knots import verify_plan
from tests.planning import solved


def _data():
    return copy.deepcopy(solved("zigzag_30")[1].to_dict())


def _verify(data):
    return verify_plan(plan_from_dict(data, "tampered.json"))


def _robot(data):
    robot = data["scenario"]["robot"]
    return robot["base_mass"], robot["pad_mass"], robot["base_mass"] + robot["legs"] * robot["pad_mass"]


def _failed(report, condition, phase=None, knot=None):
    return [v for v in report.violations
            if v.condition == condition and (phase is None or (v.phase, v.knot) == (phase, knot))]


def _contacts(data, knot, legs):
    return [Contact(tuple(c["point"]), tuple(c["normal"]), c["mu"], c["pad_curvature"] or float("inf"))
            for c in knot["contacts"] if c["leg"] in legs]


def _boxes(data):
    from models import WrenchBox
    return WrenchBox(tuple(data["disturbance"]["p"]), tuple(data["disturbance"]["q"])).vertices()


def test_the_default_plan_holds_along_its_whole_motion():
    report = verify_plan(solved("zigzag_30")[1])
    assert report.ok, report.format()
    for condition in ("touchdown_equilibrium", "footprint_on_segment", "interval_base_clearance",
                      "interval_pad_clearance", "interval_leg_terrain", "interval_reach"):
        assert condition in report.worst, condition


def test_touchdown_com_outside_the_two_leg_region_is_rejected():
    """Moving the touchdown COM sideways keeps it in the three-leg region but leaves the two-leg one."""
    data = _data()
    phase = 2                                              # the stance after swing 0: knot 0 is its touchdown
    knot = data["phases"][phase]["knots"][0]
    swing_leg = data["phases"][1]["swing_leg"]
    two = _contacts(data, knot, {c["leg"] for c in knot["contacts"]} - {swing_leg})
    three = _contacts(data, knot, {c["leg"] for c in knot["contacts"]})
    base_mass, _, total = _robot(data)
    com = np.array(knot["com"])
    chosen = None
    for dx in np.linspace(-0.6, 0.6, 241):
        moved = com + [dx, 0.0]
        two_margin = min(feasible_region(two, w).margin(moved) for w in _boxes(data))
        three_margin = min(feasible_region(three, w).margin(moved) for w in _boxes(data))
        if two_margin < -0.01 and three_margin > 0.01:
            chosen = dx
            break
    assert chosen is not None, "no COM shift separates the two-leg from the three-leg region"
    knot["com"] = list(com + [chosen, 0.0])
    knot["base"] = [knot["base"][0] + chosen * total / base_mass, knot["base"][1]]
    report = _verify(data)
    assert _failed(report, "touchdown_equilibrium", phase, 0), report.format()
    assert not _failed(report, "robust_equilibrium", phase, 0), report.format()


def test_a_swing_path_through_a_ridge_is_rejected_though_every_knot_clears():
    """Two air knots on either side of a ridge, each above its own slope by the clearance; the line cuts it."""
    data = _data()
    base_mass, pad_mass, _ = _robot(data)
    terrain = np.array(data["scenario"]["terrain"]["vertices"])
    swing = data["phases"][1]
    leg = swing["swing_leg"]
    first, second = swing["knots"][1], swing["knots"][2]
    ridge = terrain[1]                                     # the peak between segments 0 and 1
    for knot, dx in ((first, -0.3), (second, 0.3)):
        x = ridge[0] + dx
        height = np.interp(x, terrain[:, 0], terrain[:, 1])
        moved = np.array([x, height + 0.13])                # 0.113 m from its slope: above pad_clearance 0.1
        shift = moved - np.array(knot["pads"][leg])
        knot["pads"][leg] = list(moved)
        knot["base"] = list(np.array(knot["base"]) - pad_mass / base_mass * shift)   # the COM stays
    report = _verify(data)
    assert _failed(report, "interval_pad_clearance", 1, 1), report.format()
    assert not _failed(report, "pad_clearance"), report.format()


def test_a_leg_through_a_ridge_is_rejected():
    """Lowering the base at the first stance knot makes the rear leg pass under the ridge in front of its pad."""
    data = _data()
    base_mass, _, total = _robot(data)
    knot = data["phases"][0]["knots"][0]
    terrain = np.array(data["scenario"]["terrain"]["vertices"])
    pad, ridge = np.array(knot["pads"][0]), terrain[1]
    base = np.array(knot["base"])
    # put the base on the line from the pad through a point 5 cm under the ridge, at its own abscissa
    slope = (ridge[1] - 0.05 - pad[1]) / (ridge[0] - pad[0])
    lowered = pad[1] + slope * (base[0] - pad[0])
    knot["base"] = [base[0], lowered]
    knot["com"] = [knot["com"][0], knot["com"][1] + (lowered - base[1]) * base_mass / total]
    report = _verify(data)
    failed = _failed(report, "interval_leg_terrain", 0, 0)
    assert failed and "leg 0" in failed[0].detail, report.format()


def test_a_footprint_driven_off_its_segment_is_rejected_inside_the_sliding_cone():
    """On the stairs a riser footprint travels ~2.6 m per radian: a COM shift that the Lemma 6.2 cone still
    admits (first order, sliding_tolerance 0.2 m, at rest) rolls it off its 0.35 m riser."""
    from models.sliding import exact_excursion, robust_sliding_margin
    from planner.plan.reader import scenario_from_dict

    data = copy.deepcopy(solved("stairs")[1].to_dict())
    base_mass, _, total = _robot(data)
    tolerance = data["scenario"]["stability"]["sliding_tolerance"]
    vertices = np.array(data["scenario"]["terrain"]["vertices"])
    lengths = np.hypot(*np.diff(vertices, axis=0).T)
    # the whole box external: no inertial budget, so the cone is the quasi-static one (the tilted cones of the
    # shipped stairs keep every footprint on its riser; here the footprint check must catch what that cone admits)
    data["scenario"]["external"] = {"p": data["disturbance"]["p"], "q": data["disturbance"]["q"]}
    budget = scenario_from_dict(data["scenario"]).inertial_budget
    for p, phase in enumerate(data["phases"]):
        if phase["kind"] != "swing":
            continue
        liftoff = phase["knots"][0]
        contacts = _contacts(data, liftoff, {c["leg"] for c in liftoff["contacts"]})
        com0 = np.array(liftoff["com"])
        staying = [c["leg"] for c in liftoff["contacts"]]
        footholds = [_foothold_of(data, p, leg) for leg in staying]
        for index, knot in enumerate(phase["knots"][1:], start=1):
            for dx in np.linspace(-0.3, 0.3, 601):
                com = np.array(knot["com"]) + [dx, 0.0]
                if robust_sliding_margin(contacts, com0, com, tolerance, budget)[0] < 0.005:
                    continue
                extent = exact_excursion(contacts, com).extent
                room = min(min(f["s"] + lo, lengths[f["segment"]] - f["s"] - hi)
                           for f, (lo, hi) in zip(footholds, extent))
                if room < -0.005:
                    knot["com"] = list(com)
                    knot["base"] = [knot["base"][0] + dx * total / base_mass, knot["base"][1]]
                    report = _verify(data)
                    assert _failed(report, "footprint_on_segment", p, index), report.format()
                    assert not _failed(report, "bounded_sliding", p, index), report.format()
                    return
    raise AssertionError("no COM shift inside the sliding cone rolls a stairs footprint off its segment")


def _foothold_of(data, phase, leg):
    """The foothold (dict) under ``leg`` during swing phase ``phase``: the one its pad rests on at liftoff."""
    pad = np.array(data["phases"][phase]["knots"][0]["pads"][leg])
    return min(data["footholds"], key=lambda f: np.hypot(*(np.array(f["point"]) - pad)))


@pytest.mark.slow
def test_a_leg_through_the_ledge_wall_is_rejected():
    """A knot whose loaded leg reaches across the top of the ledge wall: lowered base, leg through the wall."""
    data = copy.deepcopy(solved("ledge")[1].to_dict())
    base_mass, _, total = _robot(data)
    wall_top = np.array(data["scenario"]["terrain"]["vertices"][4])
    for p, phase in enumerate(data["phases"]):
        for i, knot in enumerate(phase["knots"]):
            base = np.array(knot["base"])
            for contact in knot["contacts"]:
                pad = np.array(knot["pads"][contact["leg"]])
                if not min(pad[0], base[0]) + 0.05 < wall_top[0] < max(pad[0], base[0]) - 0.05:
                    continue
                slope = (wall_top[1] - 0.05 - pad[1]) / (wall_top[0] - pad[0])
                lowered = pad[1] + slope * (base[0] - pad[0])
                knot["base"] = [base[0], lowered]
                knot["com"] = [knot["com"][0], knot["com"][1] + (lowered - base[1]) * base_mass / total]
                report = _verify(data)
                failed = _failed(report, "interval_leg_terrain", p, i) + _failed(report, "interval_leg_terrain")
                assert any(f"leg {contact['leg']}" in v.detail and "vertex 4" in v.detail for v in failed), \
                    report.format()
                return
    raise AssertionError("no loaded leg of the ledge plan reaches across the wall top")


def test_rows_missed_at_the_guess_are_selected_again_at_the_solution(monkeypatch):
    """Without leg rows at the guess, the stairs solution runs legs through the nosings; the exact checks
    find those intervals, their rows are selected there, and the second solve verifies."""
    from planner.nlp import solve as planner_solve
    from planner.plan.document import plan_from_solution
    from planner.inputs.scenario import load_scenario
    from tests.planning import scenario_path

    real, calls = planner_solve.leg_vertices, []

    def none_at_the_guess(*args):
        calls.append(args)
        return ((), (), ()) if len(calls) == 1 else real(*args)

    monkeypatch.setattr(planner_solve, "leg_vertices", none_at_the_guess)
    solution = planner_solve.solve(load_scenario(scenario_path("stairs")))
    assert solution.success and solution.selection_rounds >= 2
    assert solution.transcription.structure.leg_ends
    report = verify_plan(plan_from_solution(solution))
    assert report.ok, report.format()


def test_the_plan_file_states_its_motion_and_refuses_another(tmp_path):
    """A plan file says how bodies move between knots; one that says something else is not a plan we can check."""
    import json

    import planner.plan.motion
    from planner.base.errors import PlanFileError
    from planner.plan.reader import read_plan

    data = _data()
    assert data["motion"] == planner.plan.motion.MODEL == "straight-lines"
    for motion in ("splines", None):
        edited = copy.deepcopy(data)
        if motion is None:
            del edited["motion"]
        else:
            edited["motion"] = motion
        path = tmp_path / "plan.json"
        path.write_text(json.dumps(edited))
        with pytest.raises(PlanFileError, match="field 'motion'"):
            read_plan(path)


@pytest.mark.parametrize("pattern, mu, tolerance", [("[[1.206, 30.79], [0.898, -15.31]]", 0.662, 0.3),
                                                    ("[[1.129, 33.67], [0.949, -35.76]]", 0.448, 0.2)])
def test_a_pad_cannot_pass_through_the_base_to_escape_the_inner_reach(tmp_path, pattern, mu, tolerance):
    """Two random zigzags on which the solver once moved the swinging pad straight through the base, where the
    supporting line of the inner-reach rows is undefined: the plan must hold between knots now. (The first needs
    a sliding tolerance of 0.3 m since its swings' cones are tilted by the inertial budget.)"""
    from pathlib import Path

    from planner.plan.document import plan_from_solution
    from planner.inputs.scenario import load_scenario
    from planner.nlp.solve import solve
    from tests.planning import scenario_path

    text = Path(scenario_path("zigzag_30")).read_text()
    text = text.replace("segments = [[1.0, 30.0], [1.0, -30.0]]", f"segments = {pattern}").replace("mu = 0.5", f"mu = {mu}")
    text = re.sub(r"^sliding_tolerance = [^\n]*", f"sliding_tolerance = {tolerance}", text, flags=re.M)
    path = tmp_path / "zigzag.toml"
    path.write_text(text)
    solution = solve(load_scenario(path))
    assert solution.success
    report = verify_plan(plan_from_solution(solution))
    assert report.ok, report.format()
    assert report.worst["interval_reach"]["slack"] > -1e-6
