"""The simulated robot: the plan's robot as a multibody, with the numbers the planner's model leaves out.

The plan's robot (Rimon et al. Sec. VI-C) is a base and three pads as point masses on massless legs
(`planner.body`). The simulated one keeps exactly that mass distribution and adds what a machine needs:

* **Legs.** Each leg is a chain base -> hip hinge -> prismatic length -> ankle hinge -> pad. The ankle is
  needed because the sole is curved: without it the sole would turn with the leg's angle, and a stance leg
  whose angle changes by 20 degrees would roll a 2.5 m sole 0.9 m along its segment. The ankle servo holds
  the sole's angle to the leg, so with the base unrotated the sole lies on its segment as planned; when the
  whole body rocks, the soles rock with it: the locked body of Lemma 6.1.
* **Masses.** MuJoCo needs a mass in every moving body, so the two links of a leg get `LINK_SHARE` of the
  pad mass each, placed where the plan's masses are: the hip link's at the hip (the base centre), the length
  link's at the ankle (the pad). The base and the pad bodies carry the rest, so the lumped masses and the
  COM are the plan's to rounding.
* **Inertia.** The plan's base is a point mass plus ``robot.base_inertia`` (default 0). The simulated base
  is a solid disc of radius `base_radius` (a collider, see below) with that mass, plus the scenario's
  ``base_inertia``: a small physical inertia, about 2 % of the locked body's (the pads 1 m away dominate),
  which slows a rocking stance slightly and changes no static force. A pad is a bar the length of its sole.
* **Servos.** Position servos with feed-forward (`planner.sim.engine`): for every joint
  ``tau = kp (q_ref - q) + kv (dq_ref - dq) + tau_ff``, ``tau_ff`` the gravity and velocity-product forces of
  the links below the joint. The gains make the leg stiff at its pad: the robot's whole weight W = M g on a
  pad deflects it by `SERVO_DEFLECTION` along the leg (kp_length = W / d), across it at full reach
  (kp_hip = W R^2 / d), or turns the sole's tip by that much with the weight at the tip (kp_ankle = W w^2 / d).
  Damping is critical for a third of the robot's mass on the joint (the pad's bar inertia for the ankle).
  Forces are limited (`servo_limits`); the limits are stated in docs/simulate.md and peaks are reported.
"""

import math
from dataclasses import dataclass

SERVO_DEFLECTION = 1e-3   # [m] pad deflection under the robot's whole weight (sets every kp)
LINK_SHARE = 0.01         # share of the pad mass in each of a leg's two links
SOLE_HALF_WIDTH = 0.1     # [m] half the chord of a curved sole (a 20 cm foot)
SOLE_THICKNESS = 0.03     # [m] the foot's height above its lowest point (the convex mesh's top)
POINT_PAD_RADIUS = 0.01   # [m] a point pad (infinite curvature) is a sphere this small
BASE_RADIUS_SHARE = 0.5   # the base disc's radius as a share of robot.base_clearance (capped at BASE_RADIUS_MAX)
BASE_RADIUS_MAX = 0.1     # [m]
FORCE_LIMIT = 3.0         # [W] a leg's length servo pushes at most three times the robot's weight
HIP_LIMIT = 1.5           # [W R] a hip holds 1.5 times the weight at full reach
ANKLE_LIMIT = 1.0         # [W w] an ankle holds the whole weight at its sole's tip
DAMPING_RATIO = 0.1


@dataclass(frozen=True)
class Servo:
    """One joint's position servo: gains and force limit."""

    kp: float        # [N/m] or [N m/rad]
    kv: float        # [N s/m] or [N m s/rad]
    limit: float     # [N] or [N m], symmetric


@dataclass(frozen=True)
class SimRobot:
    """Every number of the simulated robot (module docstring), from a `planner.scenario.Robot`."""

    base_mass: float          # [kg] the base body (the scenario's, less the hip links' share)
    base_inertia: float       # [kg m^2] the base body's own, about its centre
    base_radius: float        # [m] the base collider (a disc in the plane)
    link_mass: float          # [kg] each leg link
    pad_mass: float           # [kg] the pad body (the scenario's, less the length link's share)
    pad_inertia: float        # [kg m^2] the pad body's own, about the ankle
    sole_radius: float        # [m] the sole's radius of curvature (r_B; POINT_PAD_RADIUS for a point pad)
    sole_half_angle: float    # [rad] the sole's arc on each side of its lowest point (pi for a point pad)
    point_pad: bool           # True: the sole is a small sphere
    reach: tuple              # [m] (lo, hi): the length joints' end stops
    hip: Servo
    length: Servo
    ankle: Servo
    weight: float             # [N] W = M g of the plan's robot
    legs: int


def sim_robot(robot, gravity):
    """The `SimRobot` of a scenario's ``robot`` under ``gravity`` [m/s^2]."""
    weight = robot.total_mass * gravity
    link = LINK_SHARE * robot.pad_mass
    point_pad = robot.pad_radius == 0.0
    sole_radius = POINT_PAD_RADIUS if point_pad else robot.pad_radius
    half_width = min(SOLE_HALF_WIDTH, sole_radius)
    sole_half_angle = math.pi if point_pad else math.asin(half_width / sole_radius)
    reach = robot.reach[1]
    base_radius = min(BASE_RADIUS_SHARE * robot.base_clearance, BASE_RADIUS_MAX)
    base_mass = robot.base_mass - robot.legs * link
    pad_mass = robot.pad_mass - link
    pad_inertia = robot.pad_mass * half_width ** 2 / 3.0
    share = robot.total_mass / robot.legs
    stiffness = weight / SERVO_DEFLECTION
    return SimRobot(
        base_mass=base_mass, base_inertia=base_mass * base_radius ** 2 / 2.0 + robot.base_inertia,
        base_radius=base_radius, link_mass=link, pad_mass=pad_mass, pad_inertia=pad_inertia,
        sole_radius=sole_radius, sole_half_angle=sole_half_angle, point_pad=point_pad, reach=tuple(robot.reach),
        hip=_servo(stiffness * reach ** 2, share * reach ** 2, HIP_LIMIT * weight * reach),
        length=_servo(stiffness, share, FORCE_LIMIT * weight),
        ankle=_servo(stiffness * half_width ** 2, pad_inertia, ANKLE_LIMIT * weight * half_width),
        weight=weight, legs=robot.legs)


def _servo(kp, inertia, limit):
    """A servo of stiffness ``kp`` critically damped (`DAMPING_RATIO`) for the load ``inertia`` on its joint."""
    return Servo(kp=kp, kv=2.0 * DAMPING_RATIO * math.sqrt(kp * inertia), limit=limit)
