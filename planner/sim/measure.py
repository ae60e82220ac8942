"""What the simulation measured: the recorded MuJoCo state turned into the quantities of the verdict.

Every quantity is computed from the simulated state alone (`planner.sim.engine.Record`); the plan enters
only as the reference it was asked to follow (where the base should be, which pad should rest where):

=====================  ===================================================================================
base error             |base - planned base| [m] and the base angle [rad] (the planned angle is 0)
footprint              where a resting sole touches its segment: the projection of its centre of curvature
                       on the segment line (exact for a circle on a line), as arc length along the segment
travel                 footprint - the planned foothold [m]: what bounded sliding bounds (Lemmas 6.1-6.2)
slip                   the sole's sliding on the ground since the pad came to rest: footprint travel minus
                       rolling, ``ds + r dpsi`` (a circle of radius r rolling without sliding has
                       ds = -r dpsi, psi its angle) [m]
gap                    the sole's distance from its segment's line, ``n . (centre - a) - r`` [m]
normal force           the terrain's force on the sole along the segment normal [N] (MuJoCo's contacts)
sole angle             the sole's turn against its segment; beyond its arc a pad on the ground stands on its edge
rotation               during a swing, the base angle minus its value at liftoff [rad]
rotation bound         theta_max of Lemma 6.2 for the scenario's sliding tolerance, from the measured
                       footprints at liftoff (`models.sliding.sliding_lever_arms`)
leg depth              how deep a leg's line passes into the ground where it passes a terrain corner [m]
base height            the base's signed distance from the terrain [m]
strike                 a swinging pad touching the terrain on an interval that neither lifts nor lands it
=====================  ===================================================================================
"""

from dataclasses import dataclass

import numpy as np

from models import Contact
from models.sliding import sliding_lever_arms

PAD_KEEPOUT = 0.05    # [m] a leg's last stretch before its ankle belongs to the foot (not checked for depth)
NEAR_CORNER = 0.1     # [m] terrain corners farther than this from a leg's line are not looked at (`leg_depths`)


@dataclass(frozen=True)
class Measures:
    """The measured series, one row per record (m records, legs pads); NaN where a quantity does not apply."""

    time: np.ndarray          # (m,) [s] simulated time since the plan's clock started
    interval: np.ndarray      # (m,) the moving interval each record falls in (`planner.sim.reference.Reference`)
    phase: np.ndarray         # (m,) its phase
    loaded: np.ndarray        # (m, legs) bool: the plan has the pad resting there
    handover: np.ndarray      # (m, legs) bool: on a resting pad's interval into its liftoff or out of its touchdown,
    # where the plan takes its load to nothing or from nothing (lambda = 0 at liftoff, the touchdown instant)
    sole_half_angle: float    # [rad] the soles' arc on each side of their lowest point
    base_error: np.ndarray    # (m,) [m]
    angle: np.ndarray         # (m,) [rad] base angle
    travel: np.ndarray        # (m, legs) [m] resting pads only
    slip: np.ndarray          # (m, legs) [m] resting pads only
    gap: np.ndarray           # (m, legs) [m] resting pads only
    normal_force: np.ndarray  # (m, legs) [N] resting pads only
    off_segment: np.ndarray   # (m, legs) [m] how far a resting footprint is beyond its segment's ends (<= 0 on it)
    sole_turn: np.ndarray     # (m, legs) [rad] resting pads only: the sole's turn against its segment
    touching: np.ndarray      # (m, legs) bool: the sole has a contact with the terrain (MuJoCo's)
    rotation: np.ndarray      # (m,) [rad] during swings only: base angle minus its liftoff value
    rotation_bound: np.ndarray  # (m,) [rad] during swings only: theta_max at the swing's liftoff
    leg_depth: np.ndarray     # (m, legs) [m] >= 0
    base_height: np.ndarray   # (m,) [m]
    strike: np.ndarray        # (m, legs) bool
    base_contact: np.ndarray  # (m,) bool
    force: np.ndarray         # (m, 3 legs) [N m, N, N m] per leg the hip and length servos', the ankle coupling's
    sim_base: np.ndarray      # (m, 2) [m] the simulated base
    sim_pads: np.ndarray      # (m, legs, 2) [m] the simulated pads (ankles)
    plan_base: np.ndarray     # (m, 2) [m] the planned base at the same instants


def measure(record, ref, scenario, robot, speed):
    """The `Measures` of a `planner.sim.engine.Record` of the `planner.sim.reference.Reference` ``ref``."""
    terrain = scenario.terrain_model
    t = record.time
    interval, planned, _, _, _ = ref.bodies(t, speed)
    loaded = ref.loaded[interval]
    q = record.qpos
    legs = robot.legs
    base, angle = q[:, :2], q[:, 2]
    sole_angle = angle[:, None] + q[:, 3::3] + q[:, 5::3]      # base + hip + ankle: the pads' world angles
    shape = (len(t), legs)
    travel, slip, gap, normal, off, turn = (np.full(shape, np.nan) for _ in range(6))
    for stay in ref.stays:
        rows = np.flatnonzero((interval >= stay.first) & (interval <= stay.last))
        if len(rows) == 0:
            continue
        j, leg = stay.segment, stay.leg
        a, d, n = (np.array(v) for v in (terrain.vertices[j], terrain.direction(j), terrain.normal(j)))
        centre = record.sole_centre[rows, leg] - a
        s = centre @ d
        travel[rows, leg] = s - stay.s
        slip[rows, leg] = (s - s[0]) + robot.sole_radius * (sole_angle[rows, leg] - sole_angle[rows[0], leg])
        gap[rows, leg] = centre @ n - robot.sole_radius
        normal[rows, leg] = record.contact[rows, leg] @ n
        off[rows, leg] = np.maximum(-s, s - terrain.length(j))
        turn[rows, leg] = sole_angle[rows, leg] - terrain.angle(j)
    rotation, bound = _swing_rotations(ref, interval, angle, record, terrain, robot, scenario)
    return Measures(
        time=t, interval=interval, phase=ref.phases[interval], loaded=loaded,
        handover=_handover(ref.loaded)[interval],
        sole_half_angle=robot.sole_half_angle,
        base_error=np.hypot(*(base - planned[:, 0]).T), angle=angle, travel=travel, slip=slip, gap=gap,
        normal_force=normal, off_segment=off, sole_turn=turn, touching=record.touching.any(axis=2),
        rotation=rotation, rotation_bound=bound,
        leg_depth=leg_depths(terrain, base, record.pad), base_height=terrain.signed_distance(base),
        strike=_strikes(ref, interval, record), base_contact=record.base_contact, force=record.force,
        sim_base=base, sim_pads=record.pad, plan_base=planned[:, 0])


def _swing_rotations(ref, interval, angle, record, terrain, robot, scenario):
    """(rotation, bound) (m,) [rad]: during each swing the base angle minus its value at the swing's first
    record, and theta_max = tolerance / max lever arm of the two resting pads' measured footprints there."""
    rotation, bound = np.full(len(interval), np.nan), np.full(len(interval), np.nan)
    swinging = ~ref.loaded[interval].all(axis=1)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], swinging.astype(int), [0]])))
    for first, end in zip(edges[::2], edges[1::2]):
        rotation[first:end] = angle[first:end] - angle[first]
        resting = [stay for stay in ref.stays if stay.first <= interval[first] <= stay.last]
        contacts = []
        for stay in resting:
            j = stay.segment
            centre = record.sole_centre[first, stay.leg]
            point = centre - robot.sole_radius * np.array(terrain.normal(j))
            curvature = np.inf if robot.point_pad else 1.0 / robot.sole_radius
            contacts.append(Contact(tuple(point), terrain.normal(j), terrain.mu(j), curvature))
        arms = sliding_lever_arms(contacts)
        bound[first:end] = scenario.stability.sliding_tolerance / max(arms)
    return rotation, bound


def _handover(loaded):
    """(k, legs) per plan interval: the pad rests over it but not over the next (it lifts off at its end) or
    not over the previous one (it touched down at its start); the plan's first interval is no touchdown."""
    rests = np.ones_like(loaded[:1])
    return loaded & ~(np.vstack([loaded[1:], rests]) & np.vstack([rests, loaded[:-1]]))


def _strikes(ref, interval, record):
    """(m, legs) a swinging pad touching any terrain piece on an interval that neither lifts nor lands it
    (neither the interval after a rest nor the one before the next)."""
    loaded = ref.loaded
    before = np.vstack([loaded[:1], loaded[:-1]])
    after = np.vstack([loaded[1:], loaded[-1:]])
    air = ~loaded & ~before & ~after
    return air[interval] & record.touching.any(axis=2)


LEG_CHUNK = 2000      # records whose leg depths are computed together (bounds the arrays' size)


def leg_depths(terrain, base, pads):
    """(m, legs) [m] how deep each leg's line (base to pad, less the last `PAD_KEEPOUT`) is in the ground where
    it passes a terrain corner: the depth below the terrain of the leg point nearest each vertex, the largest
    over the vertices (0 when clear). Both ends of a leg are outside the ground, so the leg can only pass into
    it around a corner poking through it, and then the point nearest that corner is inside."""
    return np.concatenate([_leg_depths(terrain, base[i:i + LEG_CHUNK], pads[i:i + LEG_CHUNK])
                           for i in range(0, len(base), LEG_CHUNK)] or [np.zeros((0, pads.shape[1]))])


def _leg_depths(terrain, base, pads):
    vertices = terrain.vertices
    leg = pads - base[:, None]                                       # (m, legs, 2)
    length = np.hypot(leg[..., 0], leg[..., 1])
    unit = leg / length[..., None]
    rel = vertices[None, None] - base[:, None, None]                  # (m, 1, V, 2)
    along = np.einsum("mlk,mlvk->mlv", unit, np.broadcast_to(rel, leg.shape[:2] + rel.shape[2:]))
    across = np.abs(unit[..., None, 0] * rel[..., 1] - unit[..., None, 1] * rel[..., 0])
    # a corner poking through the leg is within the leg's span and, while shallower than NEAR_CORNER, that
    # close to its line: a poke deepens continuously, so its first instant past LEG_DEPTH is seen
    near = (along > 0.0) & (along < (length - PAD_KEEPOUT)[..., None]) & (across < NEAR_CORNER)
    depth = np.zeros(near.shape)
    m, l, v = np.nonzero(near)
    if len(m):
        points = base[m] + along[m, l, v, None] * unit[m, l]
        depth[m, l, v] = -terrain.signed_distance(points)
    return np.maximum(depth.max(axis=2), 0.0)
