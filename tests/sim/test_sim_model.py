"""The simulated robot's model against independent computations: MuJoCo's own kinematics and collision
geometry against the plan's trajectory samples, the circle of the scenario's pad radius, the terrain polyline
and the verifier's exact leg test; the measured slip against a circle rolling and sliding by construction.

No simulation runs here (a few MuJoCo kinematics and distance queries), so these are fast."""

import math

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from models import Terrain                                        # noqa: E402
from models.motion_geometry import leg_sweep                                # noqa: E402
from planner.plan.motion import intervals                              # noqa: E402
from planner.plan.reader import scenario_from_dict               # noqa: E402
from planner.sim import engine                                    # noqa: E402
from planner.sim.measure import NEAR_CORNER, PAD_KEEPOUT, leg_depths, measure   # noqa: E402
from planner.sim.mjcf import terrain_piece                        # noqa: E402
from planner.sim.reference import reference                       # noqa: E402
from planner.sim.robot import sim_robot                           # noqa: E402
from tests.planning import solved                                       # noqa: E402


class Setup:
    """A shipped plan's scenario, simulated robot, reference and compiled MuJoCo model."""

    def __init__(self, name):
        self.plan = solved(name)[1]
        self.scenario = scenario_from_dict(self.plan.scenario)
        self.robot = sim_robot(self.scenario.robot, self.scenario.gravity)
        self.ref = reference(self.plan, self.scenario.terrain_model)
        self.model = engine.model_of(self.scenario, self.robot, 1.0)
        self.data = mujoco.MjData(self.model)
        self.pads = [self.model.body(f"pad{i}").id for i in range(self.robot.legs)]

    def pose(self, t):
        """Set the planned configuration at plan time ``t`` (base unrotated) and run MuJoCo's kinematics."""
        _, positions, _, _, _ = self.ref.bodies(np.array([t]))
        q, _ = self.ref.joint_targets(np.array([t]))
        self.data.qpos[:] = 0.0
        self.data.qpos[:2] = positions[0, 0]
        self.data.qpos[3:] = q[0]
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)

    def distance(self, geom1, geom2):
        return mujoco.mj_geomDistance(self.model, self.data, self.model.geom(geom1).id, self.model.geom(geom2).id,
                                      1.0, None)


@pytest.fixture(scope="module")
def default():
    return Setup("zigzag_30")


@pytest.fixture(scope="module")
def stairs():
    return Setup("stairs")


def test_the_servo_references_put_mujocos_robot_on_the_plans_trajectory_samples(default):
    """At every trajectory sample of the plan file, MuJoCo's forward kinematics of the joint references puts
    every pad where the sample has it, and every resting sole flat on its segment (its z axis the normal)."""
    samples = default.plan.trajectory["samples"]
    terrain = default.scenario.terrain_model
    for t, sample_pads in zip(samples.t, samples.pads):
        default.pose(t)
        pads = default.data.xpos[default.pads][:, [0, 2]]
        assert np.abs(pads - sample_pads).max() < 1e-9, t
        k = default.ref.interval_at(np.array([t]))[0]
        for stay in default.ref.stays:
            if stay.first <= k <= stay.last:
                axis = default.data.xmat[default.pads[stay.leg]].reshape(3, 3)[[0, 2], 2]
                assert np.abs(axis - np.array(terrain.normal(stay.segment))).max() < 1e-9


def test_the_reference_velocities_are_the_derivatives_of_the_positions_and_vanish_where_the_plan_rests(default):
    t = np.linspace(0.01, default.ref.duration - 0.01, 4001)
    h = 1e-5
    q, dq = default.ref.joint_targets(t)
    numeric = (default.ref.joint_targets(t + h)[0] - default.ref.joint_targets(t - h)[0]) / (2 * h)
    assert np.abs(numeric - dq).max() < 1e-6 * max(1.0, np.abs(dq).max())
    motions = intervals(default.plan)
    rests = [j for j, k in enumerate(default.ref.motion.moving) if motions[k].rests[0]] + \
            [j + 1 for j, k in enumerate(default.ref.motion.moving) if motions[k].rests[1]]
    _, knot_rates = default.ref.joint_targets(default.ref.starts[sorted(set(rests))])
    assert len(rests) > 2 and np.abs(knot_rates).max() < 1e-12
    # twice as fast: the same path in half the time, at twice the rates
    q2, dq2 = default.ref.joint_targets(t / 2, speed=2.0)
    assert np.abs(q2 - q).max() < 1e-12 and np.abs(dq2 - 2 * dq).max() < 1e-9


def test_the_simulated_robot_has_the_plans_mass_and_centre_of_mass(default):
    base = default.model.body("base").id
    assert default.model.body_subtreemass[base] == pytest.approx(default.scenario.robot.total_mass, rel=1e-12)
    _, _, knot = default.plan.knots[0]
    default.pose(0.0)
    assert np.abs(default.data.subtree_com[base][[0, 2]] - np.array(knot.com)).max() < 1e-9


def test_the_soles_start_exactly_on_their_segments(default):
    """At the first knot every sole touches its segment's terrain piece (distance 0, to the 1e-7 m of MuJoCo's
    single-precision mesh vertices) and no other piece."""
    default.pose(0.0)
    for stay in default.ref.stays:
        if stay.first == 0:
            assert abs(default.distance(f"sole{stay.leg}", f"terrain{stay.segment}")) < 1e-7
            others = [default.distance(f"sole{stay.leg}", f"terrain{j}")
                      for j in range(default.scenario.terrain.segment_count) if j != stay.segment]
            assert min(others) > 1e-3


def test_a_sole_is_an_arc_of_the_scenarios_pad_radius(default):
    """Lift a resting pad by h along its segment's normal and turn its sole by delta about its lowest point:
    MuJoCo's distance to the segment is that of a circle of radius r_B, h - r_B (1 - cos delta), to within the
    sag of the mesh's 5 mm facets (r_B dphi^2 / 8 = 1.25 um) and MuJoCo's single-precision vertices."""
    stay = next(s for s in default.ref.stays if s.first == 0 and s.leg == 2)
    normal = np.array(default.scenario.terrain_model.normal(stay.segment))
    r, h = default.robot.sole_radius, 0.005
    for delta in np.linspace(-0.95, 0.95, 9) * default.robot.sole_half_angle:
        default.pose(0.0)
        default.data.qpos[:2] += h * normal
        default.data.qpos[3 + 3 * stay.leg + 2] += delta
        mujoco.mj_kinematics(default.model, default.data)
        expected = h - r * (1.0 - math.cos(delta))
        assert default.distance(f"sole{stay.leg}", f"terrain{stay.segment}") == pytest.approx(expected, abs=2e-6)


@pytest.mark.parametrize("name", ["zigzag_30", "stairs"])
def test_every_terrain_piece_has_its_segment_as_top_face(name, request):
    """A sphere (the base collider) held h above a segment, over its middle 60 %, is h from that segment's piece
    (to 1e-6 m: MuJoCo stores mesh vertices in single precision, 5e-7 m at 8 m from the origin)."""
    setup = request.getfixturevalue("default" if name == "zigzag_30" else "stairs")
    terrain, radius, h = setup.scenario.terrain_model, setup.robot.base_radius, 0.03
    for j in range(terrain.segment_count):
        for s in np.linspace(0.2, 0.8, 4) * terrain.length(j):
            centre = np.array(terrain.point(j, s)) + (h + radius) * np.array(terrain.normal(j))
            setup.pose(0.0)
            setup.data.qpos[:2] = centre
            mujoco.mj_kinematics(setup.model, setup.data)
            assert setup.distance("base", f"terrain{j}") == pytest.approx(h, abs=1e-6), (j, s)   # float32 vertices


def test_terrain_pieces_stay_in_the_ground_even_at_a_spike():
    """The mitred pieces of a terrain with a spike sharper than 90 degrees lie in the ground (the terrain's
    signed distance <= 0 at every corner), where a box under each segment would poke out of its neighbour."""
    terrain = Terrain([(0.0, 0.0), (1.0, 0.0), (1.2, 1.0), (1.4, 0.0), (2.4, 0.0)], 0.5)
    assert np.dot(terrain.normal(1), terrain.normal(2)) < 0.0              # sharper than 90 degrees
    for j in range(terrain.segment_count):
        corners = terrain_piece(terrain, j)
        assert terrain.signed_distance(corners).max() < 1e-12, j
    # a box 5 cm deep under segment 1: its lower corner under the spike is out of the ground
    box_corner = np.array(terrain.vertices[2]) - 0.05 * np.array(terrain.normal(1))
    assert terrain.signed_distance(box_corner) > 0.0


def test_leg_depth_agrees_with_the_verifiers_exact_leg_test_and_a_dense_scan(stairs):
    """Random legs from above the stairs to a foothold: the depth is positive exactly when the verifier's
    leg test (models.motion_geometry, the leg's last PAD_KEEPOUT excluded) finds the leg through the terrain, and it is
    the depth of a point of the leg, so at most the deepest of 2001 points along it (plus their spacing: the
    signed distance is 1-Lipschitz)."""
    terrain = stairs.scenario.terrain_model
    rng = np.random.default_rng(25)
    bases, pads = [], []
    while len(bases) < 120:
        j = int(rng.integers(terrain.segment_count))
        pad = np.array(terrain.point(j, float(rng.uniform(0.05, 0.95)) * terrain.length(j)))
        base = pad + rng.uniform(-1.5, 1.5, 2)
        if terrain.signed_distance(base) > 0.05 and np.hypot(*(base - pad)) > 2 * PAD_KEEPOUT:
            bases.append(base)
            pads.append(pad)
    bases, pads = np.array(bases), np.array(pads)
    depth = leg_depths(terrain, bases, pads[:, None])[:, 0]
    crossing = 0
    for base, pad, d in zip(bases, pads, depth):
        exact = leg_sweep(terrain, base, base, pad, pad, pad_tolerance=PAD_KEEPOUT)
        length = np.hypot(*(pad - base))
        along = np.linspace(0.0, 1.0 - PAD_KEEPOUT / length, 2001)[:, None]
        deepest = max(0.0, float(-terrain.signed_distance(base + along * (pad - base)).min()))
        assert d <= deepest + length / 2000
        if deepest < NEAR_CORNER / 2:
            assert (d > 0.0) == exact.crosses, (base, pad, d, deepest)
        crossing += exact.crosses
    assert 10 < crossing < 110          # both kinds are well represented


def test_measured_slip_is_zero_for_a_rolling_sole_and_the_travel_for_a_sliding_one(default):
    """A synthetic record of the first knot in which leg 2's sole moves 3 mm along its segment, rolling (turning
    by -3 mm / r_B) or sliding (not turning): slip = travel - rolling is 0 and 3 mm; the gap of a sole raised by
    2 mm is 2 mm."""
    default.pose(0.0)
    stay = next(s for s in default.ref.stays if s.first == 0 and s.leg == 2)
    terrain, r = default.scenario.terrain_model, default.robot.sole_radius
    d, n = np.array(terrain.direction(stay.segment)), np.array(terrain.normal(stay.segment))
    pads = default.data.xpos[default.pads][:, [0, 2]]
    centres = pads + r * np.array([default.data.xmat[p].reshape(3, 3)[[0, 2], 2] for p in default.pads])
    times = np.array([0.0, 0.002, 0.004])
    shift = np.array([0.0, 0.0015, 0.003])
    for turn, slip in ((-shift / r, 0.0), (0.0 * shift, 0.003)):
        qpos = np.tile(default.data.qpos, (3, 1))
        qpos[:, 3 + 3 * 2 + 2] += turn
        sole_centre = np.tile(centres, (3, 1, 1))
        sole_centre[:, 2] += shift[:, None] * d + np.array([0.0, 0.0, 0.002])[:, None] * n
        record = engine.Record(time=times, qpos=qpos, sole_centre=sole_centre, pad=np.tile(pads, (3, 1, 1)),
                               force=np.zeros((3, 9)), contact=np.zeros((3, 3, 2)),
                               touching=np.zeros((3, 3, terrain.segment_count), dtype=bool),
                               base_contact=np.zeros(3, dtype=bool), settle=0.0, stopped=None)
        m = measure(record, default.ref, default.scenario, default.robot, 1.0)
        assert m.slip[-1, 2] == pytest.approx(slip, abs=1e-9)
        assert m.travel[-1, 2] - m.travel[0, 2] == pytest.approx(0.003, abs=1e-12)
        assert m.gap[-1, 2] == pytest.approx(0.002, abs=1e-9)


def test_a_point_pad_is_a_small_sphere_on_its_foothold(default):
    """A point pad (pad_radius 0, infinite curvature): the sole is a sphere of POINT_PAD_RADIUS whose lowest
    point is the pad point, so at the first knot it touches its segment, and turned about that point it is a
    circle of that radius like any sole."""
    import dataclasses

    from planner.sim.robot import POINT_PAD_RADIUS

    point = dataclasses.replace(default.scenario, robot=dataclasses.replace(default.scenario.robot, pad_radius=0.0))
    robot = sim_robot(point.robot, point.gravity)
    assert robot.point_pad and robot.sole_radius == POINT_PAD_RADIUS
    model = engine.model_of(point, robot, 1.0)
    data = mujoco.MjData(model)
    stay = next(s for s in default.ref.stays if s.first == 0 and s.leg == 0)
    _, positions, _, _, _ = default.ref.bodies(np.array([0.0]))
    q, _ = default.ref.joint_targets(np.array([0.0]))
    distance = lambda: mujoco.mj_geomDistance(model, data, model.geom("sole0").id,              # noqa: E731
                                              model.geom(f"terrain{stay.segment}").id, 1.0, None)
    for delta in (0.0, 0.5, -1.0):
        data.qpos[:2], data.qpos[3:] = positions[0, 0], q[0]
        data.qpos[3 + 2] += delta
        mujoco.mj_kinematics(model, data)
        assert distance() == pytest.approx(-POINT_PAD_RADIUS * (1.0 - math.cos(delta)), abs=1e-7)


@pytest.mark.parametrize("name", ["default", "stairs"])
def test_the_fed_forward_forces_balance_the_weight_inside_the_friction_cones(name, request):
    """The planned contact forces the servos press with (`planner.sim.reference.nominal_forces`), at every knot:
    they sum to the weight, have no moment about the COM (Or & Rimon eq. 1 under gravity alone), lie in their
    friction cones, and vanish on the pads that do not rest (the swinging one; the arriving one at touchdown)."""
    setup = request.getfixturevalue(name)
    weight = setup.scenario.robot.total_mass * setup.scenario.gravity
    for g, (p, _, knot) in enumerate(setup.plan.knots):
        forces = setup.ref.forces[g]
        resting = {c.leg for c in knot.contacts}
        if knot.touchdown:
            resting.discard(setup.plan.phases[p - 1].swing_leg)
        assert not np.abs(forces[[leg for leg in range(len(forces)) if leg not in resting]]).any(), g
        assert np.abs(forces.sum(axis=0) - [0.0, weight]).max() < 1e-6 * weight, g
        moment = sum((c.point[0] - knot.com[0]) * forces[c.leg][1] - (c.point[1] - knot.com[1]) * forces[c.leg][0]
                     for c in knot.contacts)
        assert abs(moment) < 1e-6 * weight, g
        for c in knot.contacts:
            normal = np.array(c.normal)
            pressing = forces[c.leg] @ normal
            sliding = abs(forces[c.leg] @ np.array([-normal[1], normal[0]]))
            assert sliding <= c.mu * pressing + 1e-6 * weight, (g, c.leg)


def test_the_contact_feed_forward_is_minus_the_transposed_jacobian_of_mujocos_pad(default):
    """-J^T f at the joint references, against MuJoCo's own Jacobian of each pad body's origin (mj_jacBody)."""
    rng = np.random.default_rng(3)
    legs = default.robot.legs
    for t in np.linspace(0.0, default.ref.duration, 7):
        default.pose(t)
        q, _ = default.ref.joint_targets(np.array([t]))
        forces = rng.normal(scale=50.0, size=(1, legs, 2))
        ours = engine.contact_feedforward(q, forces, legs)[0].reshape(legs, 2)
        for leg in range(legs):
            jacp = np.zeros((3, default.model.nv))
            mujoco.mj_jacBody(default.model, default.data, jacp, None, default.pads[leg])
            for column, joint in enumerate(("hip", "length")):
                dof = default.model.jnt_dofadr[default.model.joint(f"{joint}{leg}").id]
                expected = -jacp[[0, 2], dof] @ forces[0, leg]
                assert ours[leg, column] == pytest.approx(expected, rel=1e-9, abs=1e-9), (t, leg, joint)
