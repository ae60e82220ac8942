"""Running a plan on the MuJoCo model: the servo loop and the raw record of the simulated state.

The only module of climb that imports MuJoCo (the optional extra ``climb[sim]``).

The run (docs/simulate.md, "The run"):

1. Every joint at its reference of the first sample: the planned configuration of the first knot, the
   soles exactly on their segments (distance 0; `planner.sim.mjcf.MARGIN` detects them at once), at rest.
2. A settle of `SETTLE` s holding those references, before the plan's clock starts: the robot sags onto
   its soles by the servos' and the contacts' compliance (a fraction of a millimetre) and comes to rest,
   so that the climb starts from a loaded, still stance, as the plan's first knot is.
3. The plan's clock: every step the servo targets of the trajectory at that time (`planner.sim.reference`)
   plus the feed-forward, and the foot couplings' sole angles, then one MuJoCo step. The feed-forward of a
   joint is MuJoCo's bias force on it (gravity and velocity products of the links below it, evaluated at
   the current state between ``mj_step1`` and ``mj_step2``), so a swinging leg does not sag and a servo's
   error carries only the load the contacts put through it.
4. Every `RECORD_EVERY` steps (500 Hz) the state is recorded (`Record`). The run stops at the end of the
   plan, or early when the robot is lost: its base touches the terrain (a contact MuJoCo reports) or is
   `LOST` from where the plan has it, ten times the verdict's base tolerance, so always after a failure
   the verdict names (`planner.sim.verdict`; the other falls are measured afterwards, `planner.sim.measure`).

The random generator is never used and MuJoCo is deterministic on one machine, so one plan gives one run.
"""

from dataclasses import dataclass

import numpy as np

from planner.base.errors import MissingExtraError

try:
    import mujoco
except ImportError as error:         # the optional extra is not installed
    raise MissingExtraError(f"climb simulate needs MuJoCo, the optional extra climb[sim] ({error}); install it "
                            f"with: pip install 'climb[sim]'") from None

from planner.sim.mjcf import JOINTS, SERVOED, TIMESTEP, model_xml

SETTLE = 0.5          # [s] before the plan's clock
LOST = 0.2            # [m] a base this far from its planned position stops the run
RECORD_EVERY = 8      # steps between records: 500 Hz at `TIMESTEP` (a pad moving at 1 m/s moves 2 mm between records)


def contact_feedforward(joints, forces, legs):
    """(m, 2 legs) [N m, N] the hip torque and length force, in actuator order, that hold each pad against the
    terrain's planned force on it (``forces``, (m, legs, 2) [N]) at the joint references ``joints`` (m, 3 legs):
    ``-J^T f`` with the pad's Jacobian in (hip angle, length), d pad / d phi = L n, d pad / d L = u (u along the
    leg, n across it). A position servo alone settles each closed-chain stance on whatever forces its
    deflections give (a third pad may carry nothing, docs/simulate.md); fed forward, the servos press with the
    forces the plan balanced, its internal squeeze included, and correct only the rest."""
    q = joints.reshape(len(joints), legs, 3)
    hip, length = q[..., 0], q[..., 1]
    along = np.stack([np.cos(hip), np.sin(hip)], axis=-1)
    across = np.stack([-np.sin(hip), np.cos(hip)], axis=-1)
    torque = -length * np.einsum("mlk,mlk->ml", forces, across)
    force = -np.einsum("mlk,mlk->ml", forces, along)
    return np.stack([torque, force], axis=-1).reshape(len(joints), -1)


@dataclass(frozen=True)
class Record:
    """The simulated state every `RECORD_EVERY` steps from the plan's t = 0 (arrays over the m records)."""

    time: np.ndarray          # (m,) [s] simulated time since the plan's clock started
    qpos: np.ndarray          # (m, 3 + 3 legs): base x, y [m], angle [rad]; per leg hip [rad], length [m], ankle [rad]
    sole_centre: np.ndarray   # (m, legs, 2) [m] each sole's centre of curvature, world
    pad: np.ndarray           # (m, legs, 2) [m] each pad frame's origin (the ankle), world
    force: np.ndarray         # (m, 3 legs) [N m, N, N m] per leg the hip's and the length's servo force and the
    # foot coupling's torque on the ankle
    contact: np.ndarray       # (m, legs, 2) [N] the terrain's total force on each sole, world
    touching: np.ndarray      # (m, legs, segments) bool: the sole has a contact with that terrain piece
    base_contact: np.ndarray  # (m,) bool: the base touches the terrain
    settle: float             # [s] the settle before the clock
    stopped: str | None       # why the run stopped before the plan's end, or None


def model_of(scenario, robot, mu_scale):
    """The compiled `mujoco.MjModel` of the scenario's terrain and the `SimRobot` ``robot``."""
    return mujoco.MjModel.from_xml_string(model_xml(scenario, robot, mu_scale))


def run(scenario, robot, ref, speed=1.0, mu_scale=1.0, feedforward=True):
    """Simulate the `planner.sim.reference.Reference` ``ref`` played ``speed`` times faster, the servos pressing
    with its contact forces (`contact_feedforward`) unless ``feedforward`` is False; returns a `Record`."""
    model = model_of(scenario, robot, mu_scale)
    data = mujoco.MjData(model)
    legs = robot.legs
    dofs = model.jnt_dofadr[model.actuator_trnid[:, 0]]
    kp, kv = model.actuator_gainprm[:, 0].copy(), -model.actuator_biasprm[:, 2].copy()
    couplings = [model.equality(f"foot{i}").id for i in range(legs)]
    duration = ref.duration / speed
    steps = int(np.ceil(duration / TIMESTEP))
    settle_steps = int(round(SETTLE / TIMESTEP))
    clock = np.arange(-settle_steps, steps + 1) * TIMESTEP
    joints, rates = ref.joint_targets(np.maximum(clock, 0.0), speed)
    soles = ref.bodies(np.maximum(clock, 0.0), speed)[3]
    servoed = [3 * i + JOINTS.index(joint) for i in range(legs) for joint in SERVOED]    # in actuator order
    # the servo's control: the target, plus feed-forward of the reference velocity through the damping (the
    # bias force is added every step)
    commands = joints[:, servoed] + np.where(clock[:, None] < 0.0, 0.0, rates[:, servoed]) * kv / kp
    if feedforward:
        commands += contact_feedforward(joints, ref.contact_forces(np.maximum(clock, 0.0), speed), legs) / kp
    data.qpos[:2] = ref.bodies(np.zeros(1))[1][0, 0]
    data.qpos[3:] = joints[0]
    model.eq_data[couplings, 0] = soles[0]
    mujoco.mj_forward(model, data)
    count = steps // RECORD_EVERY + 1
    planned_base = ref.bodies(np.arange(count) * RECORD_EVERY * TIMESTEP, speed)[1][:, 0]
    out = _Buffers(model, legs, scenario.terrain.segment_count, count, servoed, couplings)
    stopped, m = None, 0
    for k, (command, sole) in enumerate(zip(commands, soles)):
        mujoco.mj_step1(model, data)
        data.ctrl[:] = command + data.qfrc_bias[dofs] / kp
        model.eq_data[couplings, 0] = sole
        mujoco.mj_step2(model, data)
        step = k - settle_steps
        if step < 0 or step % RECORD_EVERY:
            continue
        base_touch = out.record(m, step * TIMESTEP, data, robot.sole_radius)
        off = float(np.hypot(*(data.qpos[:2] - planned_base[m])))
        m += 1
        if base_touch or off > LOST:
            why = "the base touched the terrain" if base_touch else f"the base was {off:.2f} m off its plan"
            stopped = f"stopped at t = {step * TIMESTEP:.4g} s: {why}"
            break
        if m == count:
            break
    return out.record_of(m, SETTLE, stopped)


class _Buffers:
    """Preallocated arrays of a `Record`, filled one record at a time."""

    def __init__(self, model, legs, segments, count, servoed, couplings):
        """``servoed``: the force column of each actuator; ``couplings``: the equality id of each leg's foot."""
        self.time = np.zeros(count)
        self.qpos = np.zeros((count, 3 + 3 * legs))
        self.sole_centre = np.zeros((count, legs, 2))
        self.pad = np.zeros((count, legs, 2))
        self.force = np.zeros((count, 3 * legs))
        self.contact = np.zeros((count, legs, 2))
        self.touching = np.zeros((count, legs, segments), dtype=bool)
        self.base_contact = np.zeros(count, dtype=bool)
        self.pads = np.array([model.body(f"pad{i}").id for i in range(legs)])
        # per geom id: the leg of a sole, the segment of a terrain piece (-1 otherwise)
        self.leg_of = np.full(model.ngeom, -1)
        self.leg_of[[model.geom(f"sole{i}").id for i in range(legs)]] = np.arange(legs)
        self.segment_of = np.full(model.ngeom, -1)
        self.segment_of[[model.geom(f"terrain{j}").id for j in range(segments)]] = np.arange(segments)
        self.base = model.geom("base").id
        self.servoed = servoed
        self.ankle_of = np.zeros(model.neq, dtype=int)          # per equality id: the force column of its ankle
        self.ankle_of[couplings] = [3 * i + JOINTS.index("ankle") for i in range(legs)]

    def record(self, m, t, data, sole_radius):
        """Fill record ``m`` from ``data``; returns whether the base touches the terrain.

        Contact forces from ``efc_force``: with elliptic cones and condim 3 a contact's three rows are its
        normal and two tangential forces in the contact frame, whose normal points from geom1 to geom2 (the
        force on geom2). A foot coupling's row is the constraint ankle + hip - psi = 0, whose Jacobian is +1
        on the ankle: its force is the torque on the ankle."""
        self.time[m] = t
        self.qpos[m] = data.qpos
        self.force[m, self.servoed] = data.actuator_force
        rows = np.flatnonzero(data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY)
        self.force[m, self.ankle_of[data.efc_id[rows]]] = data.efc_force[rows]
        origins, frames = data.xpos[self.pads], data.xmat[self.pads].reshape(-1, 3, 3)
        self.pad[m] = origins[:, [0, 2]]
        self.sole_centre[m] = (origins + sole_radius * frames[:, :, 2])[:, [0, 2]]
        if data.ncon == 0:
            return False
        contact = data.contact
        geoms = contact.geom
        if (geoms == self.base).any():
            self.base_contact[m] = True
        legs = self.leg_of[geoms]                   # (n, 2)
        segments = self.segment_of[geoms]
        sole_first = legs[:, 0] >= 0
        leg = np.where(sole_first, legs[:, 0], legs[:, 1])
        segment = np.where(sole_first, segments[:, 1], segments[:, 0])
        keep = (leg >= 0) & (segment >= 0)
        if keep.any():
            rows = contact.efc_address[keep, None] + np.arange(3)
            local = data.efc_force[rows]                                      # (n, 3) in the contact frame
            world = np.einsum("nij,ni->nj", contact.frame[keep].reshape(-1, 3, 3), local)
            world[sole_first[keep]] *= -1.0                                   # on the sole
            np.add.at(self.contact[m], leg[keep], world[:, [0, 2]])
            self.touching[m, leg[keep], segment[keep]] = (contact.dist[keep] < 0.0) | (local[:, 0] > 0.0)
        return bool(self.base_contact[m])

    def record_of(self, m, settle, stopped):
        """The `Record` of the first ``m`` records."""
        return Record(self.time[:m], self.qpos[:m], self.sole_centre[:m], self.pad[:m], self.force[:m],
                      self.contact[:m], self.touching[:m], self.base_contact[:m], settle, stopped)
