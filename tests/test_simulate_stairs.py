"""What MuJoCo does with the stairs plan, the shipped plan in weak equilibrium only (README, "Strong
equilibrium"; docs/simulate.md, "The stairs").

At its first liftoff the two pads that stay, one on a riser and one on a tread, hold the COM only with a
squeeze between them: every static solution of the rigid body needs an internal force, even under gravity
alone (`models.internal_force`), the riser pad's normal being nearly horizontal. Position-servoed legs track
the planned geometry and squeeze only by their compliance, so as the COM reaches the two-leg line the riser pad
unloads and lifts off, and the body pivots about the tread pad: the weak-only mode (separate, stick) of the
stairs liftoff stance. The run fails there, by a separation (or a slip) of a pad that stays, while the other
carries the weight; the robot then falls.
"""

import numpy as np
import pytest

pytest.importorskip("mujoco")

from models import Contact, Wrench                                # noqa: E402
from models.internal_force import required_internal_force        # noqa: E402
from planner.sim import simulate_plan                            # noqa: E402
from planning import solved                                       # noqa: E402

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def stairs():
    plan = solved("stairs")[1]
    return plan, simulate_plan(plan)


def test_the_stairs_plan_fails_at_its_first_weak_liftoff_by_a_staying_pad_letting_go(stairs):
    plan, sim = stairs
    assert plan.scenario["stability"]["equilibrium"] == "weak"
    g, (p, _, liftoff) = next((g, k) for g, k in enumerate(plan.knots) if k[2].liftoff)
    staying = [c.leg for c in liftoff.contacts]
    contacts = [Contact(c.point, c.normal, c.mu) for c in liftoff.contacts]
    weight = sim.robot.weight
    squeeze = required_internal_force(contacts, liftoff.com, Wrench.from_box_point(0.0, 0.0), weight)
    assert squeeze > 0.05 * weight          # even under gravity alone the rigid body needs a squeeze
    times = [0.0, *sim.reference.starts[1:]]
    touchdown = next(t for t, (_, _, k) in zip(times[g:], plan.knots[g:]) if k.touchdown)
    first = sim.verdict.first
    assert first is not None and first.check in ("separation", "slip") and first.leg in staying, first
    assert times[g - 1] <= first.time <= touchdown, (first.time, times[g - 1], touchdown)
    # at that instant the other staying pad carries the weight: the body pivots about it
    other = next(leg for leg in staying if leg != first.leg)
    window = np.abs(sim.measures.time - first.time) <= 0.01
    normal = np.nanmean(sim.measures.normal_force[window], axis=0)
    assert normal[first.leg] < 0.02 * weight and normal[other] > 0.8 * weight, normal
    assert any(f.fall for f in sim.verdict.failures)                  # and later it falls
