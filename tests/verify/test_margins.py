"""The per-knot margins of a plan (`planner.plan.document.MARGINS`): named after the verify conditions they measure,
each
where its condition applies, base and swinging-pad clearance apart."""

import pytest

from models import Terrain
from planner.plan.document import MARGINS
from planner.verify.knots import CONDITIONS
from tests.planning import solved


@pytest.fixture(scope="module")
def plan():
    return solved("zigzag_30")[1]


def test_every_margin_is_named_after_a_verify_condition():
    assert set(MARGINS) <= set(CONDITIONS)
    assert "kappa_G" not in CONDITIONS and "liftoff_curvature" in CONDITIONS


def test_each_margin_applies_where_its_condition_does(plan):
    for p, i, knot in plan.knots:
        phase = plan.phases[p]
        swinging = phase.kind == "swing" and i > 0
        applies = {"robust_equilibrium": True, "strong_equilibrium": True, "three_leg_lambda": phase.kind == "stance",
                   "liftoff_curvature": knot.liftoff, "bounded_sliding": swinging or knot.touchdown,
                   "footprint_on_segment": swinging or knot.touchdown, "reach": True, "base_clearance": True,
                   "pad_clearance": swinging}
        assert {name: value is not None for name, value in knot.margins.items()} == applies, (p, i)


def test_the_clearances_are_the_base_and_the_swinging_pad_apart(plan):
    terrain = Terrain(plan.scenario["terrain"]["vertices"], plan.scenario["terrain"]["mu"])
    robot = plan.scenario["robot"]
    for p, i, knot in plan.knots:
        base = terrain.signed_distance(knot.base) - robot["base_clearance"]
        assert knot.margins["base_clearance"] == pytest.approx(base, abs=1e-9), (p, i)
        if knot.margins["pad_clearance"] is not None:
            pad = knot.pads[plan.phases[p].swing_leg]
            assert knot.margins["pad_clearance"] == pytest.approx(
                terrain.signed_distance(pad) - robot["pad_clearance"], abs=1e-9), (p, i)
    # at some knot the swinging pad is the tighter of the two: one combined margin hid the base's room there
    swinging = [k.margins for _, _, k in plan.knots if k.margins["pad_clearance"] is not None]
    assert any(m["pad_clearance"] < m["base_clearance"] for m in swinging)


def test_the_smallest_margins_in_vocabulary_order(plan):
    worst = plan.worst_margins()
    assert tuple(worst) == MARGINS
    for name, entry in worst.items():
        values = [(k.margins[name], p, i) for p, i, k in plan.knots if k.margins[name] is not None]
        assert (entry["value"], entry["phase"], entry["knot"]) == min(values, key=lambda v: v[0]), name
    assert plan.worst_margin()["name"] == min(worst, key=lambda name: worst[name]["value"])
