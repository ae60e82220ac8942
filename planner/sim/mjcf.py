"""The MuJoCo model (MJCF text) of a plan's terrain and robot; plain text, no MuJoCo import.

Frames: the project's plane (x, y) is MuJoCo's (x, z). Every hinge turns about -y, so that a positive
angle is counter-clockwise in the plane (x cross z = -y), as everywhere in climb.

* **Terrain.** One static convex piece per segment (`terrain_piece`): its top face is the segment, its ends
  are mitred along the bisectors of the terrain's corners, so neighbouring pieces meet without a gap and no
  piece pokes out of the ground beside it, even at a spike sharper than 90 degrees (a box would).
* **Robot** (`planner.sim.robot`). The base is a free planar body: slide x, slide z and a hinge, no weld,
  mocap or equality. Each leg: a hip hinge at the base centre, a prismatic length along the leg (both with a
  position servo, a MuJoCo ``general`` actuator), an ankle hinge at the pad held by the foot coupling, the
  joint equality ``ankle = psi - hip`` (its psi, ``eq_data[:, 0]``, set by the engine). qpos is then the
  plan's own coordinates: the base position and angle, the leg angle in the base frame, the leg length, and
  the sole's angle to the leg. The pad frame's origin is the sole's lowest point (the plan's pad point) and
  its z axis the terrain normal when the pad rests on a segment: the sole is a circle of the scenario's pad
  radius through that origin, centred on that axis. It is a convex mesh of the arc over
  +-`SimRobot.sole_half_angle`, closed by the foot's top `robot.SOLE_THICKNESS` above (MuJoCo collides its
  convex hull); a point pad is a sphere of `robot.POINT_PAD_RADIUS`.
* **Contacts** (docs/simulate.md, "Contact settings"). Each sole collides with every terrain piece through
  an explicit pair carrying that segment's friction (times ``mu_scale``); the base's sphere collides with the
  terrain through contype/conaffinity (every such contact is a fall). The legs are no colliders: a
  telescoping leg changes length and a MuJoCo geom is rigid, so a rod as long as a stretched leg would poke
  out behind a short one. Whether a leg meets the terrain is measured exactly on the simulated state
  instead (`planner.sim.measure`); it ends the run as a fall, so no contact response after it is needed.
"""

import numpy as np

from planner.sim.robot import SOLE_THICKNESS

TIMESTEP = 2.5e-4          # [s]
TIMECONST = 0.005          # [s] solref[0]: contact stiffness as a time constant, 20 timesteps
DAMPRATIO = 1.0            # solref[1]: critically damped contacts
SOLIMP = "0.99 0.999 0.001"
IMPRATIO = 10.0            # friction rows 10x stiffer than normal rows: less creep of sticking pads
MARGIN = 1e-9              # [m] a sole placed exactly on its segment is detected at the first step
TERRAIN_DEPTH = 0.05       # [m] a terrain piece's thickness below its segment (less where its ends meet)
WIDTH = 0.5                # [m] terrain pieces' half-depth out of the plane
SOLE_WIDTH = 0.05          # [m] the sole's half-depth out of the plane
SOLE_POINTS = 21           # vertices along the sole's arc (odd: one at its lowest point; 5 mm apart on a 10 cm foot)
TERRAIN_BIT, BASE_BIT = 1, 1   # contype of the terrain, conaffinity of the base: the base collides with it

JOINTS = ("hip", "length", "ankle")          # per leg, base to pad
SERVOED = ("hip", "length")                  # the joints with a servo (an actuator of the same name)
JOINT_UNITS = {"hip": "N m", "length": "N", "ankle": "N m"}   # of the forces on them


def _f(value):
    return repr(float(value))


def _xz(point, y=0.0):
    """MuJoCo (x, y, z) text of a planar point."""
    return f"{_f(point[0])} {_f(y)} {_f(point[1])}"


def _mitre(terrain, j, k):
    """Unit direction into the ground along which piece ``j``'s end at its shared vertex with segment ``k``
    is cut: the bisector of the two normals, or -n_j at an end of the terrain (``k`` out of range) or a
    hairpin (opposite normals)."""
    n = np.array(terrain.normal(j))
    if not 0 <= k < terrain.segment_count:
        return -n
    both = n + np.array(terrain.normal(k))
    size = float(np.hypot(*both))
    return -n if size < 1e-9 else -both / size


def terrain_piece(terrain, j):
    """[m] the planar quadrilateral of segment ``j``'s terrain piece: its two vertices, then the bottom
    corners under the end and the start, `TERRAIN_DEPTH` below the segment, or half the depth at which its
    mitred ends would meet (a short segment between sharp corners)."""
    a, b = (np.array(v) for v in terrain.vertices[j:j + 2])
    n, d, length = np.array(terrain.normal(j)), np.array(terrain.direction(j)), terrain.length(j)
    ends = [_mitre(terrain, j, j - 1), _mitre(terrain, j, j + 1)]
    along = [float(e @ d) / float(-(e @ n)) for e in ends]    # along the segment per metre of depth
    closing = along[0] - along[1]
    depth = TERRAIN_DEPTH if closing <= 0.0 else min(TERRAIN_DEPTH, 0.5 * length / closing)
    return np.array([a, b, b + ends[1] * depth / float(-(ends[1] @ n)), a + ends[0] * depth / float(-(ends[0] @ n))])


def _prism(points, half_width):
    """MJCF vertex text of a planar convex polygon extruded over +-``half_width`` out of the plane."""
    return " ".join(_xz(p, y) for p in points for y in (-half_width, half_width))


def sole_outline(robot):
    """[m] the planar outline of a curved sole in its pad frame: the arc (x = r sin u, y = r (1 - cos u)),
    then the foot's top corners above its two ends."""
    r = robot.sole_radius
    u = np.linspace(-robot.sole_half_angle, robot.sole_half_angle, SOLE_POINTS)
    arc = np.column_stack([r * np.sin(u), r * (1.0 - np.cos(u))])
    top = max(SOLE_THICKNESS, float(arc[0, 1]) + SOLE_THICKNESS)
    return np.vstack([arc, [[arc[-1, 0], top], [arc[0, 0], top]]])


def model_xml(scenario, robot, mu_scale=1.0):
    """The MJCF text of ``scenario``'s terrain and the `SimRobot` ``robot`` (every joint at 0: the legs and pads
    at the base centre; the caller sets qpos). ``mu_scale`` multiplies every segment's friction."""
    terrain = scenario.terrain_model
    assets = [f'<mesh name="terrain{j}" vertex="{_prism(terrain_piece(terrain, j), WIDTH)}"/>'
              for j in range(terrain.segment_count)]
    pieces = [f'<geom name="terrain{j}" type="mesh" mesh="terrain{j}" contype="{TERRAIN_BIT}" conaffinity="0" '
              f'rgba="0.6 0.5 0.4 1"/>' for j in range(terrain.segment_count)]
    if robot.point_pad:
        sole = f'type="sphere" size="{_f(robot.sole_radius)}" pos="0 0 {_f(robot.sole_radius)}"'
    else:
        assets.append(f'<mesh name="sole" vertex="{_prism(sole_outline(robot), SOLE_WIDTH)}"/>')
        sole = 'type="mesh" mesh="sole"'
    legs = "\n".join(_leg_xml(robot, i, sole) for i in range(robot.legs))
    pairs = [f'<pair geom1="sole{i}" geom2="terrain{j}" condim="3" '
             f'friction="{_f(mu_scale * terrain.mu(j))} {_f(mu_scale * terrain.mu(j))} 0 0 0" '
             f'solref="{TIMECONST} {DAMPRATIO}" solimp="{SOLIMP}" margin="{MARGIN}"/>'
             for i in range(robot.legs) for j in range(terrain.segment_count)]
    actuators = [f'<general name="{joint}{i}" joint="{joint}{i}" gainprm="{_f(servo.kp)}" biastype="affine" '
                 f'biasprm="0 {_f(-servo.kp)} {_f(-servo.kv)}" forcelimited="true" '
                 f'forcerange="{_f(-servo.limit)} {_f(servo.limit)}"/>'
                 for i in range(robot.legs) for joint, servo in zip(SERVOED, (robot.hip, robot.length))]
    couplings = [f'<joint name="foot{i}" joint1="ankle{i}" joint2="hip{i}" polycoef="0 -1 0 0 0" '
                 f'solref="{TIMECONST} {DAMPRATIO}" solimp="{SOLIMP}"/>' for i in range(robot.legs)]
    newline = "\n    "
    return f"""<mujoco model="climb">
  <compiler angle="radian"/>
  <option timestep="{TIMESTEP}" gravity="0 0 {_f(-scenario.gravity)}" cone="elliptic" impratio="{IMPRATIO}"
          integrator="implicitfast"/>
  <asset>
    {newline.join(assets)}
  </asset>
  <worldbody>
    {newline.join(pieces)}
    <body name="base">
      <joint name="base_x" type="slide" axis="1 0 0"/>
      <joint name="base_y" type="slide" axis="0 0 1"/>
      <joint name="base_theta" type="hinge" axis="0 -1 0"/>
      <inertial pos="0 0 0" mass="{_f(robot.base_mass)}" diaginertia="{_diagonal(robot.base_inertia)}"/>
      <geom name="base" type="sphere" size="{_f(robot.base_radius)}" contype="0" conaffinity="{BASE_BIT}" mass="0"/>
{legs}
    </body>
  </worldbody>
  <contact>
    {newline.join(pairs)}
  </contact>
  <equality>
    {newline.join(couplings)}
  </equality>
  <actuator>
    {newline.join(actuators)}
  </actuator>
</mujoco>"""


def _diagonal(inertia):
    """MJCF diaginertia text of a body turning about MuJoCo's y (the plane's normal) with ``inertia`` [kg m^2]
    (the other two axes never turn: every joint is planar)."""
    return " ".join([_f(inertia)] * 3)


def _leg_xml(robot, i, sole):
    """Leg ``i``: hip link (its mass at the hip), length link (its mass at the ankle), pad with its sole."""
    small = _diagonal(robot.link_mass * 1e-4)      # [kg m^2] a link is a point mass; MuJoCo wants some inertia
    pad = _diagonal(robot.pad_inertia)
    return f"""      <body name="thigh{i}">
        <joint name="hip{i}" type="hinge" axis="0 -1 0"/>
        <inertial pos="0 0 0" mass="{_f(robot.link_mass)}" diaginertia="{small}"/>
        <body name="shank{i}">
          <joint name="length{i}" type="slide" axis="1 0 0"/>
          <inertial pos="0 0 0" mass="{_f(robot.link_mass)}" diaginertia="{small}"/>
          <body name="pad{i}">
            <joint name="ankle{i}" type="hinge" axis="0 -1 0"/>
            <inertial pos="0 0 0" mass="{_f(robot.pad_mass)}" diaginertia="{pad}"/>
            <geom name="sole{i}" {sole} contype="0" conaffinity="0" mass="0"/>
          </body>
        </body>
      </body>"""
