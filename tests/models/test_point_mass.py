"""A point mass in strong equilibrium: the robot with massless pads and no base inertia (issue 31).

Its strong equilibrium is the limit of a body whose inertia tends to 0 (`models.contact_modes`). Checked
against routes that do not take that limit in closed form: the 4^k-mode LPs (`models.strong_equilibrium`),
bodies of small but finite inertia in the LPs and in the independent brute-force enumeration of
`tests.models.test_strong_equilibrium`, and the NLP twin; then a plan of a point-mass robot, verified.
"""

import math
import re

import numpy as np
import pytest

from models import Contact, Wrench
from models.contact_modes import (SOFTMIN_SHARPNESS, mode_candidates, mode_count, strong_margin, strong_mode_function,
                                  strongly_balanced)
from models.strong_equilibrium import rms_arm, strong_equilibrium
from planner import cli
from planner.base.errors import ScenarioError
from planner.inputs.scenario import load_scenario
from planner.plan.reader import read_plan
from planner.verify.knots import verify_plan
from tests.planning import scenario_path
from tests.models.test_strong_equilibrium import _enumerated_modes, _random_stance


def _stance(rng):
    """A random stance of `tests.models.test_strong_equilibrium`; in a third of them the wrench has no torque."""
    contacts, com, wrench, _, _ = _random_stance(rng)
    if rng.random() < 1 / 3:
        wrench = Wrench.from_box_point(wrench.force[0], 0.0)
    return contacts, com, wrench


def _scaled(contacts, com, wrench):
    """`mode_candidates`' arguments for a point mass: arms and torque in units of the RMS arm, eps = 0."""
    length = rms_arm([c.point for c in contacts], com)
    arms = [((c.point[0] - com[0]) / length, (c.point[1] - com[1]) / length) for c in contacts]
    return [c.normal for c in contacts], arms, [c.mu for c in contacts], (*wrench.force, wrench.torque / length), 0


def _moving(contacts, com, wrench):
    return {c.mode for c in mode_candidates(*_scaled(contacts, com, wrench))
            if min(c.conditions) >= 0 and max(map(abs, c.acceleration)) > 1e-7}


def _concluded(contacts, com, wrench):
    result = strong_margin(contacts, com, wrench, 0.0)
    return result.degenerate > 1e-6 and abs(result.margin) > 1e-7


def _sample(seed, count):
    rng = np.random.default_rng(seed)
    return [_stance(rng) for _ in range(count)]


def test_the_closed_form_of_a_point_mass_matches_the_lps():
    concluded, torque_free = 0, 0
    for contacts, com, wrench in _sample(3101, 80):
        reference = strong_equilibrium(contacts, com, wrench, radius_of_gyration=0.0)
        assert strongly_balanced(contacts, com, wrench, 0.0) == reference.strong, (contacts, com, wrench)
        if _concluded(contacts, com, wrench):
            concluded += 1
            torque_free += wrench.torque == 0
            assert _moving(contacts, com, wrench) == set(reference.mode_names), (contacts, com, wrench)
    assert concluded >= 60 and torque_free >= 15


def _robust(contacts, com, wrench):
    """The point mass's verdict, unless moving the COM by 1 cm either way changes it (near a boundary)."""
    verdict = strongly_balanced(contacts, com, wrench, 0.0)
    for dx, dy in ((0.01, 0), (-0.01, 0), (0, 0.01), (0, -0.01)):
        if strongly_balanced(contacts, (com[0] + dx, com[1] + dy), wrench, 0.0) != verdict:
            return None
    return verdict


@pytest.mark.parametrize("fraction", [1e-2, 1e-3])
def test_a_point_mass_is_the_limit_of_bodies_of_vanishing_inertia(fraction):
    """Away from boundaries, bodies of radius of gyration 1 % and 0.1 % of the RMS arm (LPs at that inertia,
    not the point mass's) start the same modes as the point mass's closed form. (Much smaller inertias put the
    forces of some modes, of the order of the inertia, below the LPs' tolerance of 1e-10.)"""
    checked = 0
    for contacts, com, wrench in _sample(3102, 60):
        if not _concluded(contacts, com, wrench) or _robust(contacts, com, wrench) is None:
            continue
        rho = fraction * rms_arm([c.point for c in contacts], com)
        small = strong_equilibrium(contacts, com, wrench, radius_of_gyration=rho)
        assert set(small.mode_names) == _moving(contacts, com, wrench), (contacts, com, wrench)
        checked += 1
    assert checked >= 35


def test_the_brute_force_enumeration_of_a_small_inertia_agrees():
    """The enumeration of `tests.models.test_strong_equilibrium` (vertices and rays, no LP, SI units) at a radius of
    gyration of 1 % of the RMS arm gives the point mass's modes (stances away from boundaries)."""
    checked = 0
    for contacts, com, wrench in _sample(3103, 40):
        if len(contacts) == 3 or not _concluded(contacts, com, wrench) or _robust(contacts, com, wrench) is None:
            continue
        rho = 1e-2 * rms_arm([c.point for c in contacts], com)
        assert _enumerated_modes(contacts, com, wrench, 1.0, rho * rho) == _moving(contacts, com, wrench)
        checked += 1
    assert checked >= 15


def test_a_point_mass_spins_under_a_torque_its_contacts_do_not_resist():
    """One pad left of the COM: a counter-clockwise torque turns the COM about it, pressing the pad down, so
    the spin is blocked; a clockwise one lifts the pad off: the point mass spins away however small the
    torque. A body of radius of gyration 0.5 m rolls about the pad in both cases (it has time to)."""
    pad = [Contact((0.0, 0.0), (0.0, 1.0), 0.8)]
    com = (0.3, 1.0)                     # arm (-0.3, -1): cross(r, n) = -0.3
    for q, spins in ((0.001, False), (-0.001, True)):
        modes = strong_equilibrium(pad, com, Wrench.from_box_point(0.0, q), radius_of_gyration=0.0).mode_names
        assert (("separate",) in modes) == spins
        assert (("separate",) in _moving(pad, com, Wrench.from_box_point(0.0, q))) == spins
    floor = [Contact((-1.0, 0.0), (0.0, 1.0), 0.5), Contact((1.0, 0.0), (0.0, 1.0), 0.5)]
    for q in (-0.02, 0.0, 0.02):          # levers of both signs: the spin is blocked either way
        assert strongly_balanced(floor, (0.2, 1.0), Wrench.from_box_point(0.0, q), 0.0)


def test_the_nlp_twin_of_a_point_mass_is_the_soft_min_of_its_conditions():
    for contacts, com, wrench in _sample(3104, 12):
        k = len(contacts)
        args = (np.array([c.point for c in contacts]).T, np.array([c.normal for c in contacts]).T,
                np.array([[c.mu for c in contacts]]), np.array(com), 123.0,   # rho2 is not read
                np.array([wrench.force[0], wrench.force[1], wrench.torque]))
        for m, candidate in enumerate(mode_candidates(*_scaled(contacts, com, wrench))):
            bound = float(strong_mode_function(k, m, point_mass=True)(*args))
            conditions = np.array(candidate.conditions, dtype=float)
            weights = np.exp(-SOFTMIN_SHARPNESS * (conditions - conditions.min()))
            assert bound == pytest.approx(weights @ conditions / weights.sum(), abs=1e-9), (contacts, com, m)
        assert mode_count(k) == m + 1


def test_a_point_mass_on_a_contact_at_its_com_is_refused():
    from models import ModelInputError
    with pytest.raises(ModelInputError, match="point mass"):
        strong_margin([Contact((0.0, 1.0), (0.0, 1.0), 0.5), Contact((1.0, 0.0), (0.0, 1.0), 0.5)], (0.0, 1.0),
                      Wrench(), 0.0)
    assert math.isfinite(strong_margin([Contact((1.0, 0.0), (0.0, 1.0), 0.5)], (0.0, 1.0), Wrench(), 0.0).margin)


def _zigzag_point_mass(tmp_path, **values):
    """scenarios/zigzag_30.toml with massless pads (base_inertia stays at its default 0): a point mass."""
    text = scenario_path("zigzag_30").read_text().replace("pad_mass = 1.0 ", "pad_mass = 0.0 ")
    for key, value in values.items():
        text, count = re.subn(rf"^{key} = .*$", f"{key} = {value}", text, flags=re.M)
        assert count == 1, key
    path = tmp_path / "point_mass.toml"
    path.write_text(text)
    return path


@pytest.mark.slow
def test_a_point_mass_robot_is_planned_in_strong_equilibrium(tmp_path, capsys):
    """pad_mass = 0 with base_inertia = 0 used to stop mid-plan with an unkeyed "radius_of_gyration must be > 0"
    (exit 2 after the solve had begun). Without a torque in the box the default zigzag plans (`climb plan`), and
    `climb verify`, which decides strong equilibrium at every knot, accepts the written plan."""
    path = _zigzag_point_mass(tmp_path, q="[0.0, 0.0]", external_q="[0.0, 0.0]")
    scenario = load_scenario(path)
    assert scenario.robot.point_mass and scenario.stability.equilibrium == "strong"
    out = tmp_path / "plan.json"
    assert cli.main(["plan", str(path), "-o", str(out)]) == 0, capsys.readouterr().out
    capsys.readouterr()
    assert cli.main(["verify", str(out)]) == 0, capsys.readouterr().out
    report = verify_plan(read_plan(out))
    assert report.ok and "strong_equilibrium" in report.worst, report.format()


def test_a_point_mass_that_could_stand_on_a_pad_is_refused_naming_the_key(tmp_path):
    path = _zigzag_point_mass(tmp_path, base_clearance="0.0", reach="[0.0, 1.8]")
    with pytest.raises(ScenarioError, match=r"point_mass.toml: key 'robot.base_clearance': must be > 0"):
        load_scenario(path)
