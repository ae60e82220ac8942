"""The closed-form necessary conditions of models.necessary against the LP of models.equilibrium.

The LP (Or & Rimon Thm. 1, HiGHS) and the robust region (Thm. 2, its four strips) are computed from
`models.Terrain` contacts, so the normals, the cone edges and the valley geometry of the closed form are
checked too. Every threshold is tested on both sides: below it the LP must find no equilibrium for any
sampled placement of the pads on their faces, above it the LP must find one.
"""

import math
import random

import pytest

from models import ModelInputError, Terrain, Wrench, WrenchBox, necessary_condition_holds
from models.equilibrium import feasible_region, robust_region
from models.necessary import (two_contact_force_closure_mu, two_contact_robust_region_exists,
                              two_contact_torque_width, zigzag_first_liftoff_robust_mu,
                              zigzag_same_face_force_closure_mu, zigzag_two_contact_force_closure_mu,
                              zigzag_valley_pads)
from planner.inputs.scenario import load_scenario

DEFAULT_BOX = WrenchBox(p=(-0.05, 0.05), q=(-0.02, 0.02))
PLACEMENTS = [(0.0, 0.0), (0.2, 0.8), (0.5, 0.5), (0.8, 0.2), (1.0, 1.0), (0.05, 0.95)]   # arc s on each face


def contacts(slopes, mu, placement, start=(0.0, 0.0)):
    """Contacts of two pads on a two-segment terrain of 1 m faces with ``slopes`` [rad] from ``start``, at arc
    ``placement``."""
    terrain = Terrain.from_segments([(1.0, slope) for slope in slopes], mu, start=start)
    return [terrain.contact(i, s, pad_radius=2.5) for i, s in enumerate(placement)]


def force_part_feasible(pair, p):
    return not feasible_region(pair, Wrench((p, -1.0), 0.0)).is_empty


def random_boxes(seed, count):
    rng = random.Random(seed)
    for _ in range(count):
        p = sorted(rng.uniform(-0.7, 0.7) for _ in range(2))
        q = sorted(rng.uniform(-0.08, 0.08) for _ in range(2))
        yield rng, WrenchBox(p=tuple(p), q=tuple(q))


# ---------------------------------------------------------------- item 1: force closure (Thm. 1)

@pytest.mark.parametrize("faces", ["opposite", "valley", "same"])
def test_force_closure_mu_is_the_lp_threshold_on_both_sides(faces):
    """Below the closed-form mu no placement balances some box vertex; above it every placement balances both."""
    checked_infeasible = 0
    for rng, box in random_boxes({"opposite": 1, "valley": 2, "same": 3}[faces], 60):
        alpha = math.radians(rng.uniform(1.0, 40.0))
        slopes = {"opposite": (alpha, -alpha), "valley": (-alpha, alpha), "same": (alpha, alpha)}[faces]
        least = (two_contact_force_closure_mu(alpha, alpha, box) if faces == "same"
                 else zigzag_two_contact_force_closure_mu(alpha, box))
        if math.isinf(least):
            continue
        for placement in PLACEMENTS:
            above = contacts(slopes, least * 1.02 + 1e-6, placement)
            assert all(force_part_feasible(above, p) for p in box.p), (faces, alpha, box, least, placement)
            if least > 1e-3:
                below = contacts(slopes, least * 0.98, placement)
                assert not all(force_part_feasible(below, p) for p in box.p), (faces, alpha, box, least, placement)
                checked_infeasible += 1
    assert checked_infeasible >= 60          # both sides were really tested


def test_opposite_faces_need_no_friction_on_the_default_grid():
    """The gait's pad pair (opposite faces) balances the default box frictionless from 2.9 deg on."""
    for degrees in (3, 10, 25, 40):
        alpha = math.radians(degrees)
        assert zigzag_two_contact_force_closure_mu(alpha, DEFAULT_BOX) == 0.0
        assert all(force_part_feasible(contacts((-alpha, alpha), 0.0, (0.5, 0.5)), p) for p in DEFAULT_BOX.p)
    assert zigzag_two_contact_force_closure_mu(math.radians(2.0), DEFAULT_BOX) == pytest.approx(
        math.tan(math.atan(0.05) - math.radians(2.0)))
    # one face: mu >= tan(alpha + atan P), the harder of the two faces
    alpha, box = math.radians(30), WrenchBox(p=(-0.05, 0.1))
    assert zigzag_same_face_force_closure_mu(alpha, box) == pytest.approx(math.tan(alpha + math.atan(0.1)))
    assert zigzag_same_face_force_closure_mu(alpha, box) == max(
        two_contact_force_closure_mu(alpha, alpha, box), two_contact_force_closure_mu(-alpha, -alpha, box))


def test_force_closure_mu_is_infinite_when_no_friction_suffices():
    steep = math.radians(80)
    assert two_contact_force_closure_mu(steep, steep, (-20.0, 0.0)) == math.inf
    assert two_contact_force_closure_mu(-steep, steep, (-20.0, 20.0)) < math.inf   # the cones can squeeze


# ------------------------------------------------------------- item 2: robust region (Thm. 2)

def test_torque_width_equals_the_lp_strip_width():
    rng = random.Random(7)
    kinds = set()
    for _ in range(300):
        slopes = [math.radians(rng.uniform(-60, 60)) for _ in range(2)]
        mu, p = rng.choice([0.0, rng.uniform(0, 0.2), rng.uniform(0, 1.5)]), rng.uniform(-0.8, 0.8)
        placement = (rng.random(), rng.random())
        pair = contacts(slopes, mu, placement)
        strip = feasible_region(pair, Wrench((p, -1.0), 0.0))
        width = two_contact_torque_width(pair[0].point, slopes[0], pair[1].point, slopes[1], mu, p)
        if strip.is_empty:
            assert width is None
            kinds.add("empty")
        elif math.isinf(strip.tau_max - strip.tau_min):
            assert width == math.inf
            kinds.add("unbounded")
        else:
            assert width == pytest.approx(strip.tau_max - strip.tau_min, rel=1e-7, abs=1e-9)
            kinds.add("bounded")
    assert kinds == {"empty", "unbounded", "bounded"}


def test_robust_region_existence_matches_the_lp():
    outcomes = set()
    for rng, box in random_boxes(11, 300):
        alpha = math.radians(rng.uniform(2.0, 50.0))
        mu = rng.choice([rng.uniform(0, 0.05), rng.uniform(0, 1.0)])
        arcs = (rng.random(), rng.random())
        pair = contacts((-alpha, alpha), mu, arcs, start=(-math.cos(alpha), math.sin(alpha)))   # valley at 0
        (a, slope_a), (b, slope_b) = zigzag_valley_pads(alpha, (1.0 - arcs[0], arcs[1]))
        assert math.dist(a, pair[0].point) < 1e-12 and math.dist(b, pair[1].point) < 1e-12
        exists = two_contact_robust_region_exists(a, slope_a, b, slope_b, mu, box)
        assert exists == (not robust_region(pair, box).is_empty), (alpha, mu, arcs, box)
        outcomes.add(exists)
    assert outcomes == {True, False}


def first_liftoff_pads(degrees, mu):
    """The two pads that stay at the first liftoff of scenarios/zigzag_30.toml at another angle and friction."""
    scenario = load_scenario("scenarios/zigzag_30.toml")
    assert [scenario.gait.leg(0)] == [0] and [f.segment for f in scenario.start] == [0, 1, 2]
    alpha = math.radians(degrees)
    terrain = Terrain.from_segments([(1.0, alpha), (1.0, -alpha)] * 2, mu)
    return [terrain.contact(f.segment, f.s, scenario.robot.pad_radius) for f in scenario.start[1:]], scenario


@pytest.mark.parametrize("degrees", [5, 10, 20, 30, 40])
def test_first_liftoff_robust_mu_is_the_lp_threshold_on_both_sides(degrees):
    least = zigzag_first_liftoff_robust_mu(math.radians(degrees), DEFAULT_BOX)
    below, scenario = first_liftoff_pads(degrees, least * 0.99)
    above, _ = first_liftoff_pads(degrees, least * 1.01)
    assert scenario.disturbance == DEFAULT_BOX
    assert 0.0 < least < 0.05
    assert robust_region(below, DEFAULT_BOX).is_empty
    assert not robust_region(above, DEFAULT_BOX).is_empty
    assert not necessary_condition_holds(least * 0.99, math.radians(degrees), DEFAULT_BOX)
    assert necessary_condition_holds(least * 1.01, math.radians(degrees), DEFAULT_BOX)


def test_a_torque_free_box_needs_no_friction_and_a_huge_one_needs_the_squeeze():
    alpha = math.radians(30)
    assert zigzag_first_liftoff_robust_mu(alpha, WrenchBox(p=(-0.05, 0.05))) == 0.0
    # a nearly horizontal push and a large torque: only cones that reach each other's opposite (the pads
    # squeezing the valley, an unbounded strip) hold it, from half-angle 90 deg - alpha on
    huge = WrenchBox(p=(-1e4, 1e4), q=(-5.0, 5.0))
    assert zigzag_first_liftoff_robust_mu(alpha, huge) == pytest.approx(math.tan(math.radians(60)), rel=1e-6)


def test_bad_input_is_refused():
    with pytest.raises(ModelInputError, match="alpha"):
        zigzag_two_contact_force_closure_mu(math.radians(95), DEFAULT_BOX)
    with pytest.raises(ModelInputError, match="mu"):
        necessary_condition_holds(-0.1, 0.5, DEFAULT_BOX)
    with pytest.raises(ModelInputError, match="box"):
        necessary_condition_holds(0.5, 0.5, (-0.05, 0.05))
