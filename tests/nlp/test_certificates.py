"""Infeasibility certificates (`planner.nlp.certificates`): exact necessary conditions at the first liftoff, and
scans of the later liftoffs over their chosen footholds."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

import planner.nlp.solve

from models.motion_geometry import leg_sweep
from models.stability import normal_intersection
from planner import cli
from planner.base.errors import InfeasibleError
from planner.inputs.scenario import load_scenario
from planner.nlp.certificates import check_later_liftoffs
from planner.nlp.solve import solve
from planner.plan.schedule import build_schedule
from tests.planning import FEASIBLE, scenario_path
from tests.random_scenarios import PLANNED_SEEDS, load_text, random_scenario, scenario_name


def _strong_copy(tmp_path, name):
    text = scenario_path(name).read_text().replace('equilibrium = "weak"', 'equilibrium = "strong"')
    path = tmp_path / f"{name}_strong.toml"
    path.write_text(text)
    return path


def test_strong_stairs_is_certified_with_the_numbers_of_the_hand_analysis(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert cli.main(["plan", str(_strong_copy(tmp_path, "stairs")), "-o", str(out)]) == 3
    message = capsys.readouterr().err
    assert "swing 0 liftoff" in message and "x = 1.099 m" in message and "strong equilibrium" in message
    assert "y = 1.418 m" in message and "leg 1 above the terrain vertex (0.784, 0.241)" in message
    assert re.search(r"proved by interval arithmetic on \d+ sub-intervals", message) and "scan" not in message
    assert "iteration" not in message and not out.exists()      # refused before any Ipopt iteration


def test_the_lowest_base_of_the_certificate_is_what_the_exact_checks_allow(tmp_path):
    """The bound from below, independently: scan the vertical line of the base with the verifier's exact
    clearance and leg checks; the lowest base they accept is the certificate's (1.822 m) to the scan step."""
    scenario = load_scenario(scenario_path("stairs"))
    terrain, robot = scenario.terrain_model, scenario.robot
    contacts = [terrain.contact(f.segment, f.s, robot.pad_radius) for f in scenario.start]
    pads = [np.array(c.point) for c in contacts]
    p, _ = normal_intersection(contacts[1:])
    base_x = (robot.total_mass * p[0] - robot.pad_mass * sum(q[0] for q in pads)) / robot.base_mass
    # the lowest accepted base of the scan, from the bottom up (the same minimum as a full scan)
    lowest = next((y for y in np.arange(0.0, 3.0, 0.001)
                   if terrain.signed_distance(np.array([base_x, y])) >= robot.base_clearance
                   and not any(leg_sweep(terrain, np.array([base_x, y]), np.array([base_x, y]), q, q).crosses
                               for q in pads)), None)
    assert lowest == pytest.approx(1.822, abs=0.0015)


def test_strong_icy_is_certified(tmp_path, capsys):
    assert cli.main(["plan", str(_strong_copy(tmp_path, "icy_infeasible")), "-o", str(tmp_path / "p.json")]) == 3
    assert "no plan exists" in capsys.readouterr().err


@pytest.mark.parametrize("name", FEASIBLE)
def test_no_certificate_refuses_a_shipped_feasible_scenario(name):
    try:
        solve(load_scenario(scenario_path(name)))      # the checks run before Ipopt
    except InfeasibleError as error:                   # pragma: no cover - a false certificate
        pytest.fail(f"{name} refused: {error}")


# --- later liftoffs, after every attempt failed ---------------------------------------------------------------

LATER_CERTIFIED = 130        # irregular_0130: the second liftoff fails for every foothold of the new leg


def test_a_later_liftoff_is_certified_for_every_placement_of_its_footholds():
    name = scenario_name(LATER_CERTIFIED)
    scenario = load_text(random_scenario(LATER_CERTIFIED), name)
    with pytest.raises(InfeasibleError) as raised:
        check_later_liftoffs(scenario, build_schedule(scenario))
    message = str(raised.value)
    assert message.startswith("swing 1 liftoff (leg 1 lifts): for every placement of its chosen footholds")
    assert "scanned at 201 placements" in message and "no plan exists" in message
    assert raised.value.family == "certificate" and raised.value.violation > 0
    # the multi-start oracle, an independent search, found no plan for it either
    assert name in json.loads((Path(__file__).parents[1] / "corpus_oracle.json").read_text())["searched"]


@pytest.mark.parametrize("name", FEASIBLE)
def test_no_later_liftoff_certificate_refuses_a_shipped_feasible_scenario(name):
    scenario = load_scenario(scenario_path(name))
    check_later_liftoffs(scenario, build_schedule(scenario))     # raises on a false certificate


class _Checked(Exception):
    """Raised once `planner.nlp.solve` has run its checks before solving: the solve itself is not needed."""


@pytest.mark.parametrize("seed", PLANNED_SEEDS)
def test_no_certificate_before_solving_refuses_a_planned_corpus_scenario(seed, monkeypatch):
    """The checks that `solve` runs before Ipopt (the normals, then the first-liftoff certificate) pass on every
    corpus scenario the planner planned; stopped right after them (tests/strategy/test_corpus.py plans a subset)."""
    real = planner.nlp.solve.check_first_liftoff

    def check_then_stop(*args):
        real(*args)
        raise _Checked

    monkeypatch.setattr(planner.nlp.solve, "check_first_liftoff", check_then_stop)
    with pytest.raises(_Checked):
        solve(load_text(random_scenario(seed), scenario_name(seed)))


@pytest.mark.parametrize("seed", PLANNED_SEEDS)
def test_no_later_liftoff_certificate_refuses_a_planned_corpus_scenario(seed):
    scenario = load_text(random_scenario(seed), scenario_name(seed))
    check_later_liftoffs(scenario, build_schedule(scenario))
