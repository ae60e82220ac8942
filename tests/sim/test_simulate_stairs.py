"""What MuJoCo does with the stairs plan, the shipped plan in weak equilibrium only (docs/planning.md, "Strong
equilibrium"; docs/simulate.md, "The stairs").

Its liftoff and touchdown stances hold the COM only with a squeeze between a riser pad and a tread pad: every
static solution of the rigid body needs an internal force, even under gravity alone (`models.internal_force`),
the riser pad's normal being nearly horizontal. With the plan's contact forces fed forward (the default,
`planner.sim.engine.contact_feedforward`) the servos press with that squeeze and the plan executes. With
position servos only, the legs track the planned geometry and squeeze only by their compliance, so sooner or
later, around one of those knots, a pad that should rest unloads and lets go and the body pivots about a single
pad that carries the weight: the weak-only mode (separate, stick). That run fails there, by a separation (or a
slip) of a resting pad; the robot then falls. Which squeezed knot gives way first depends on the timing; the
test does not name it.
"""

import numpy as np
import pytest

pytest.importorskip("mujoco")

from models import Contact, Wrench                                # noqa: E402
from models.internal_force import required_internal_force        # noqa: E402
from planner.sim import simulate_plan                            # noqa: E402
from tests.planning import solved                                       # noqa: E402

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def stairs():
    plan = solved("stairs")[1]
    return plan, simulate_plan(plan, feedforward=False)


def test_the_stairs_plan_executes_when_the_servos_press_with_its_squeeze():
    sim = simulate_plan(solved("stairs")[1])
    assert sim.verdict.executed, [f.describe() for f in sim.verdict.failures]


def test_with_position_servos_only_it_fails_around_a_squeezed_knot_by_a_resting_pad_letting_go(stairs):
    plan, sim = stairs
    assert plan.scenario["stability"]["equilibrium"] == "weak"
    weight = sim.robot.weight
    zero = Wrench.from_box_point(0.0, 0.0)
    squeezed = [g for g, (_, _, knot) in enumerate(plan.knots) if (knot.liftoff or knot.touchdown)
                and required_internal_force([Contact(c.point, c.normal, c.mu) for c in knot.contacts], knot.com,
                                            zero, weight) > 0.05 * weight]
    assert squeezed, "no stance of the stairs needs a squeeze under gravity alone?"
    times = np.concatenate([[0.0], np.cumsum([i["duration"] for i in plan.timing["intervals"]])])
    first = sim.verdict.first
    assert first is not None and first.check in ("separation", "slip") and not first.fall, first
    near = [g for g in squeezed if times[max(g - 1, 0)] <= first.time <= times[min(g + 1, len(times) - 1)]]
    assert near and first.leg in [c.leg for c in plan.knots[near[0]][2].contacts], (first, squeezed)
    # at that instant the pad has let go and a single pad carries the weight: the body pivots about it
    window = np.abs(sim.measures.time - first.time) <= 0.01
    normal = np.nanmean(sim.measures.normal_force[window], axis=0)
    assert normal[first.leg] < 0.02 * weight and np.nanmax(normal) > 0.8 * weight, normal
    assert any(f.fall for f in sim.verdict.failures)                  # and later it falls
