"""Strong equilibrium in plans (issue 16): strong plans re-checked by the 4^k-LP enumeration, the row
selection's guarantee, the stairs (weak) and why it cannot be strong, the internal force a weak plan reports."""

import dataclasses
import math

import numpy as np
import pytest

from models import Contact
from models.contact_modes import strong_margin, strongly_balanced
from models.internal_force import required_internal_force
from models.motion_geometry import leg_sweep
from models.stability import normal_intersection
from models.strong_equilibrium import strong_equilibrium
from planner import cli
from planner.inputs.scenario import load_scenario
from planner.nlp.strong_selection import mode_margins
from planner.plan.body import radius_of_gyration
from planner.plan.reader import read_plan
from planner.verify.knots import verify_plan
from tests.planning import scenario_path, solved


def stances(plan):
    """(phase, knot, who, contacts, knot) of every knot's loaded contacts and every touchdown instant."""
    for p, i, knot in plan.knots:
        contacts = [Contact(c.point, c.normal, c.mu) for c in knot.contacts]
        yield p, i, "loaded", contacts, knot
        if knot.touchdown:
            swung = plan.phases[p - 1].swing_leg
            yield p, i, "touchdown", [c for c, pc in zip(contacts, knot.contacts) if pc.leg != swung], knot


@pytest.mark.parametrize("name", ["zigzag_30", "rough_slope", pytest.param("ledge", marks=pytest.mark.slow)])
def test_every_knot_of_a_strong_plan_is_strong_by_the_lp_enumeration(name):
    _, plan = solved(name)
    scenario = load_scenario(scenario_path(name))
    assert plan.scenario["stability"]["equilibrium"] == "strong"
    checked = 0
    for p, i, who, contacts, knot in stances(plan):
        rho = radius_of_gyration(knot.com, knot.base, knot.pads, scenario.robot)
        for wrench in scenario.disturbance.vertices():
            result = strong_equilibrium(contacts, knot.com, wrench, mass=scenario.robot.total_mass,
                                        radius_of_gyration=rho)
            assert result.strong, (p, i, who, wrench, result.mode_names)
            checked += 1
    assert checked >= 4 * len(plan.knots)


@pytest.mark.parametrize("name", ["zigzag_30", "rough_slope"])
def test_every_mode_without_a_row_is_excluded_by_the_strong_margin(name):
    """`planner.nlp.strong_selection`'s guarantee at the solution, recomputed from the plan file's numbers."""
    solution, plan = solved(name)
    schedule = solution.transcription.schedule
    selected = set(solution.transcription.structure.strong_modes)
    base = [knot.base for _, _, knot in plan.knots]
    pads = [knot.pads for _, _, knot in plan.knots]
    points = [f["point"] for f in plan.footholds]
    margins = mode_margins(load_scenario(scenario_path(name)), schedule, base, pads, points)
    unselected = [value for key, value in margins.items() if key not in selected]
    assert unselected and (selected or name == "zigzag_30")     # the default plan needs no strong row at all
    margin = plan.scenario["stability"]["strong_margin"]
    assert min(unselected) >= margin
    # the selected ones are excluded by the NLP's margin (its rows bound a soft-min above the minimum)
    assert min((margins[key] for key in selected), default=margin) >= margin - 1e-6


def test_stored_strong_margin_is_the_closed_form_minimum_over_vertices_and_instants():
    _, plan = solved("zigzag_30")
    scenario = load_scenario(scenario_path("zigzag_30"))
    worst = {}
    for p, i, _, contacts, knot in stances(plan):
        rho = radius_of_gyration(knot.com, knot.base, knot.pads, scenario.robot)
        value = min(strong_margin(contacts, knot.com, w, rho).margin for w in scenario.disturbance.vertices())
        worst[(p, i)] = min(worst.get((p, i), math.inf), value)
    for p, i, knot in plan.knots:
        assert knot.margins["strong_equilibrium"] == pytest.approx(worst[(p, i)] - scenario.stability.strong_margin,
                                                                   abs=1e-12)
        assert knot.margins["strong_equilibrium"] >= -1e-9


def test_stairs_is_weak_and_its_plan_relies_on_internal_forces():
    _, plan = solved("stairs")
    scenario = load_scenario(scenario_path("stairs"))
    assert scenario.stability.equilibrium == "weak"
    assert all(knot.margins["strong_equilibrium"] is None for _, _, knot in plan.knots)
    weight = scenario.robot.total_mass * scenario.gravity
    # the two-leg liftoff stances (a tread pad and a riser pad) need wedging, up to twice the robot's weight
    liftoffs = [knot.internal_force for _, _, knot in plan.knots if knot.liftoff]
    assert len(liftoffs) == scenario.gait.swings and min(liftoffs) > 0.5 * weight and max(liftoffs) > 2 * weight
    # and some knot of it is only weakly balanced: a contact mode other than the static one can start
    weak_only = []
    for p, i, who, contacts, knot in stances(plan):
        rho = radius_of_gyration(knot.com, knot.base, knot.pads, scenario.robot)
        for wrench in scenario.disturbance.vertices():
            if strong_margin(contacts, knot.com, wrench, rho).margin < -1e-3:
                weak_only.append((p, i, who, wrench))
    assert weak_only
    p, i, who, wrench = weak_only[0]
    knot = plan.phases[p].knots[i]
    contacts = next(c for q, j, w, c, _ in stances(plan) if (q, j, w) == (p, i, who))
    rho = radius_of_gyration(knot.com, knot.base, knot.pads, scenario.robot)
    result = strong_equilibrium(contacts, knot.com, wrench, radius_of_gyration=rho)
    assert result.weak and not result.strong


def test_internal_force_of_a_two_leg_knot_matches_the_squeeze_along_the_legs_line():
    """Independent of the QP: with two contacts the internal forces are +-lambda u along the line joining them;
    the least |f - f*| over the feasible lambda interval, from the four cone inequalities."""
    _, plan = solved("stairs")
    scenario = load_scenario(scenario_path("stairs"))
    weight = scenario.robot.total_mass * scenario.gravity
    p, i, knot = next((p, i, k) for p, i, k in plan.knots if k.liftoff)
    contacts = [Contact(c.point, c.normal, c.mu) for c in knot.contacts]
    worst = 0.0
    for wrench in scenario.disturbance.vertices():
        a, b = (np.array(c.point) for c in contacts)
        u = (b - a) / np.linalg.norm(b - a)
        G = np.zeros((3, 4))
        for j, c in enumerate(contacts):
            r = np.array(c.point) - np.array(knot.com)
            G[:2, 2 * j:2 * j + 2] = np.eye(2)
            G[2, 2 * j:2 * j + 2] = (-r[1], r[0])
        f_star = np.linalg.pinv(G) @ (-weight * np.array([*wrench.force, wrench.torque]))
        direction = np.concatenate([-u, u])          # squeezes both pads towards each other for lambda > 0
        lo, hi = -math.inf, math.inf
        for j, c in enumerate(contacts):
            n, t = np.array(c.normal), np.array(c.tangent)
            for row in (c.mu * n - t, c.mu * n + t):     # row . (f*_j + lambda d_j) >= 0
                value, slope = row @ f_star[2 * j:2 * j + 2], row @ direction[2 * j:2 * j + 2]
                if slope > 0:
                    lo = max(lo, -value / slope)
                elif slope < 0:
                    hi = min(hi, -value / slope)
        assert lo <= hi + 1e-9
        lam = min(max(0.0, lo), hi)
        expected = abs(lam) * np.linalg.norm(direction)
        assert required_internal_force(contacts, knot.com, wrench, weight) == pytest.approx(expected, rel=1e-6, abs=1e-6)
        worst = max(worst, expected)
    assert knot.internal_force == pytest.approx(worst, rel=1e-6)


def test_verify_against_a_strong_copy_of_the_stairs_names_the_weak_knots(tmp_path, capsys):
    _, plan = solved("stairs")
    path = tmp_path / "stairs.plan.json"
    plan.write(path)
    strong = scenario_path("stairs").read_text().replace('equilibrium = "weak"', 'equilibrium = "strong"')
    assert strong != scenario_path("stairs").read_text()
    (tmp_path / "stairs_strong.toml").write_text(strong)
    report = verify_plan(read_plan(path), scenario=load_scenario(tmp_path / "stairs_strong.toml"))
    failed = [v for v in report.violations if v.condition == "strong_equilibrium"]
    assert failed and all("can start a motion from rest" in v.detail for v in failed)
    assert any("stick" in v.detail and "separate" in v.detail for v in failed)      # a pivot about one pad
    assert cli.main(["verify", str(path), "--scenario", str(tmp_path / "stairs_strong.toml")]) == 1
    assert "strong_equilibrium" in capsys.readouterr().out


def test_the_stairs_first_liftoff_cannot_be_strong():
    """Why stairs.toml is weak, from first principles: at the first liftoff the two staying pads (start
    footholds 1 and 2) fix the two-leg equilibrium line x = p_x (eqs. 20-22); on it, strong equilibrium for
    every box vertex needs the COM below a height that the base constraints (clearance, reach, legs clear of
    the terrain, with the three pads on the start footholds) never reach."""
    scenario = load_scenario(scenario_path("stairs"))
    terrain, robot = scenario.terrain_model, scenario.robot
    contacts = [terrain.contact(f.segment, f.s, robot.pad_radius) for f in scenario.start]
    pads = [np.array(c.point) for c in contacts]
    staying = contacts[1:]                       # leg 0 swings first
    assert scenario.gait.leg(0) == 0
    p, _ = normal_intersection(staying)
    vertices = scenario.disturbance.vertices()
    heights = np.linspace(-2.0, 4.0, 601)        # 1 cm steps along the line
    for rho in (0.2, 0.5, 1.0, 1.5):             # whatever the radius of gyration of the locked body
        # the highest strong height of the grid, scanned from the top down (the same maximum as a full scan)
        top = next((y for y in heights[::-1] if all(strongly_balanced(staying, (p[0], y), w, rho) for w in vertices)),
                   None)
        assert top is not None and top < 0.45, rho
        # the edge, confirmed by the 4^k-LP enumeration on both sides
        assert all(strong_equilibrium(staying, (p[0], top - 0.02), w, radius_of_gyration=rho).strong
                   for w in vertices)
        assert not all(strong_equilibrium(staying, (p[0], top + 0.02), w, radius_of_gyration=rho).strong
                       for w in vertices)
    base_x = (robot.total_mass * p[0] - robot.pad_mass * sum(q[0] for q in pads)) / robot.base_mass

    def feasible(y):
        base = np.array([base_x, y])
        reach = [np.linalg.norm(q - base) for q in pads]
        return (terrain.signed_distance(base) >= robot.base_clearance and robot.reach[0] <= min(reach)
                and max(reach) <= robot.reach[1] and not any(leg_sweep(terrain, base, base, q, q).crosses
                                                             for q in pads))

    # the lowest feasible base of the grid, scanned from the bottom up (the same minimum as a full scan)
    lowest = next((y for y in np.linspace(-1.0, 4.0, 2501) if feasible(y)), None)
    assert lowest is not None
    lowest_com = (robot.base_mass * lowest + robot.pad_mass * sum(q[1] for q in pads)) / robot.total_mass
    assert lowest_com > 1.4


def test_weak_and_strong_share_the_knot_physics_but_not_the_rows():
    solution, _ = solved("rough_slope")
    scenario = load_scenario(scenario_path("rough_slope"))
    weak = dataclasses.replace(scenario, stability=dataclasses.replace(scenario.stability, equilibrium="weak"))
    from planner.nlp.solve import solve
    weak_solution = solve(weak)
    assert weak_solution.transcription.structure.strong_modes == ()
    assert solution.transcription.structure.strong_modes
    assert not any(r.family == "strong_equilibrium" for r in weak_solution.transcription.rows)


def _slippery_gusty(tmp_path, equilibrium):
    """zigzag_30 on mu = 0.35 with a box three times wider in p and four times in q (the inertial budget
    unchanged): its weak optimum is not
    strongly balanced everywhere (found by a sweep over mu and box sizes)."""
    text = scenario_path("zigzag_30").read_text()
    for old, new in (("mu = 0.5", "mu = 0.35"), ("p = [-0.05, 0.05]", "p = [-0.15, 0.15]"),
                     ("q = [-0.02, 0.02]", "q = [-0.08, 0.08]"),
                     # the inertial budget as the shipped file's (the rest of the wider box is outside pushes)
                     ("external_p = [-0.025, 0.025]", "external_p = [-0.125, 0.125]"),
                     ("external_q = [-0.01, 0.01]", "external_q = [-0.07, 0.07]"),
                     ("kappa_margin = 0.05", f'kappa_margin = 0.05\nequilibrium = "{equilibrium}"')):
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / f"gusty_{equilibrium}.toml"
    path.write_text(text)
    return load_scenario(path)


def test_the_strong_rows_turn_a_weak_only_optimum_into_a_strong_plan(tmp_path):
    from planner.plan.document import plan_from_solution
    from planner.nlp.solve import solve
    strong_scenario = _slippery_gusty(tmp_path, "strong")
    weak = solve(_slippery_gusty(tmp_path, "weak"))
    assert weak.success
    report = verify_plan(plan_from_solution(weak), scenario=strong_scenario)
    assert any(v.condition == "strong_equilibrium" for v in report.violations)
    # besides: the weak plan stores no strong margin where the strong scenario expects one
    assert all(v.condition == "strong_equilibrium" or "margins.strong_equilibrium" in v.detail
               for v in report.violations)
    strong = solve(strong_scenario)
    assert strong.success and strong.transcription.structure.strong_modes
    plan = plan_from_solution(strong)
    assert verify_plan(plan).ok
    for p, i, who, contacts, knot in stances(plan):       # and by the LP enumeration, independently
        rho = radius_of_gyration(knot.com, knot.base, knot.pads, strong_scenario.robot)
        assert all(strong_equilibrium(contacts, knot.com, w, radius_of_gyration=rho).strong
                   for w in strong_scenario.disturbance.vertices()), (p, i, who)
