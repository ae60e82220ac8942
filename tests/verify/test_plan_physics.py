"""A plan satisfies the physics, checked independently of the NLP.

Every knot's contacts are rebuilt as `models.Contact` from the plan's numbers
and re-tested with the numeric models, never with the NLP's multipliers: the
COM is in the robust region of the loaded contacts (Or & Rimon Thm. 2, an LP
per box vertex), three-leg frictionless multipliers are positive at every
stance knot (the liftoff knot carries two legs), kappa_G < 0 at liftoff, the
swing keeps the COM shift inside the bounded-sliding cone. Then the whole plan
goes through `planner.verify.knots` (what `climb verify` runs): footholds, schedule,
reach, clearances as well.
"""

import math

import numpy as np
import pytest

from models import Contact, Terrain, WrenchBox
from models.equilibrium import robust_region
from models.sliding import equilibrium_shift, sliding_cone, sliding_lever_arms, theta_max_from_tolerance
from models.stability import frictionless_multipliers, relative_curvature
from planner.verify.knots import verify_plan
from tests.planning import FAST, FEASIBLE, solved

PARAMS = [pytest.param(name, marks=() if name in FAST else pytest.mark.slow) for name in FEASIBLE]
TOL = 1e-6   # Ipopt meets active constraints to ~1e-8


def contacts(knot):
    return [Contact(c.point, c.normal, c.mu, pad_curvature=math.inf if c.pad_curvature is None else c.pad_curvature)
            for c in knot.contacts]


@pytest.mark.parametrize("name", PARAMS)
def test_com_in_the_robust_region_at_every_knot(name):
    _, plan = solved(name)
    box = WrenchBox(p=tuple(plan.disturbance["p"]), q=tuple(plan.disturbance["q"]))
    for p, i, knot in plan.knots:
        region = robust_region(contacts(knot), box)
        assert region.contains(knot.com, tol=TOL), f"phase {p} knot {i}: margin {region.margin(knot.com)}"


@pytest.mark.parametrize("name", PARAMS)
def test_lambdas_kappa_and_sliding_from_the_numeric_models(name):
    _, plan = solved(name)
    stability = plan.scenario["stability"]
    liftoffs, cone = 0, None
    for p, i, knot in plan.knots:
        cs = contacts(knot)
        lam = frictionless_multipliers(cs, knot.com)
        assert np.allclose(knot.lambdas, lam, atol=1e-6)        # the plan's numbers agree
        if knot.liftoff:
            liftoffs += 1
            assert len(cs) == 2 and np.all(lam > 0)
            assert relative_curvature(cs, knot.com) < -stability["kappa_margin"] + TOL
            theta_max = theta_max_from_tolerance(cs, knot.com, stability["sliding_tolerance"])
            cone = sliding_cone(cs, knot.com, theta_max)
        elif knot.predicted_sliding is not None:                 # swing knots and touchdown
            shift = np.subtract(knot.com, cone.com0)
            assert cone.margin(shift) >= -TOL, f"phase {p} knot {i}: outside the sliding cone"
        if len(cs) == 3:
            assert np.all(lam >= stability["lambda_margin"] - TOL), f"phase {p} knot {i}: lambda {lam}"
    assert liftoffs == plan.scenario["gait"]["swings"]


@pytest.mark.parametrize("name", PARAMS)
def test_climb_verify_finds_nothing(name):
    _, plan = solved(name)
    report = verify_plan(plan)
    assert report.violations == []
    assert report.checks > 0


def test_liftoff_lambda_of_the_lifted_leg_vanishes():
    """With the lifted pad added back at liftoff, its three-leg lambda is zero (DESIGN.md's subtlety)."""
    _, plan = solved("zigzag_30")
    terrain = Terrain(plan.scenario["terrain"]["vertices"], plan.scenario["terrain"]["mu"])
    for phase in (p for p in plan.phases if p.kind == "swing"):
        knot = phase.knots[0]
        assert knot.liftoff
        pad = knot.pads[phase.swing_leg]
        foothold = next(f for f in plan.footholds if math.dist(f["point"], pad) < 1e-12)
        lifted = Contact(pad, terrain.normal(foothold["segment"]), 0.5, 0.4)
        lam = frictionless_multipliers(contacts(knot) + [lifted], knot.com)
        assert abs(lam[-1]) < 1e-6 and np.all(lam[:-1] > 0)


@pytest.mark.parametrize("name", PARAMS)
def test_predicted_sliding_within_tolerance(name):
    """The plan's predicted rotation and footprints are eq. 25 and the lever arms of the numeric models."""
    _, plan = solved(name)
    tolerance = plan.scenario["stability"]["sliding_tolerance"]
    checked, liftoff = 0, None
    for p, i, knot in plan.knots:
        if knot.liftoff:
            liftoff = (contacts(knot), knot.com)
        elif knot.predicted_sliding is not None:                 # swing knots and touchdown
            cs, com0 = liftoff
            rotation, _ = equilibrium_shift(cs, com0, np.subtract(knot.com, com0))
            footprint = [arm * abs(rotation) for arm in sliding_lever_arms(cs)]
            assert knot.predicted_sliding["rotation"] == pytest.approx(rotation, abs=1e-9), (p, i)
            assert knot.predicted_sliding["footprint"] == pytest.approx(footprint, abs=1e-9), (p, i)
            # released at rest, the body swings up to twice the equilibrium rotation (Lemma 6.2)
            assert 2 * max(footprint) <= tolerance + TOL, (p, i)
            checked += 1
    assert checked == plan.scenario["gait"]["swings"] * plan.scenario["knots"]["swing"]
