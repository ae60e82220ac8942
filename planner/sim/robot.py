"""The simulated robot: the plan's robot as a multibody, with the numbers the planner's model leaves out.

The plan's robot (Rimon et al. Sec. VI-C) is a base and three pads as point masses on massless legs
(`planner.plan.body`). The simulated one keeps exactly that mass distribution and adds what a machine needs:

* **Legs.** Each leg is a chain base -> hip hinge -> prismatic length -> ankle hinge -> pad. The hip and the
  length are servoed. The ankle is needed because the sole is curved: fixed to the leg, the sole would turn
  with the leg's angle, and a stance leg whose angle changes by 20 degrees would roll a 2.5 m sole 0.9 m
  along its segment. It is a *foot coupling* instead of a servo, as a parallelogram linkage or a belt from
  the body keeps a foot parallel: ankle = psi - hip, so the sole keeps the angle psi to the base whatever
  the hip does (`planner.sim.mjcf`, a MuJoCo joint equality between the ankle and the hip of the same leg,
  never touching the base). On a stay psi is the foothold's segment angle: with the base unrotated the sole
  lies on its segment as planned, and when the whole body rocks the soles rock with it, the locked body of
  Lemma 6.1. During a swing psi is re-set along the swing (`planner.sim.reference`). A servoed ankle would
  not do: turning a sole by delta rolls its contact r_B delta along the ground, so it must be as stiff as
  the legs times r_B^2 (8e5 N m/rad for the default robot), which on a pad's own inertia oscillates far
  faster than the MuJoCo step resolves; the coupling is solved implicitly by MuJoCo's constraint solver.
* **Masses.** MuJoCo needs a mass in every moving body, so the two links of a leg get `LINK_SHARE` of the
  pad mass each, placed where the plan's masses are: the hip link's at the hip (the base centre), the length
  link's at the ankle (the pad). The base and the pad bodies carry the rest, so the lumped masses and the
  COM are the plan's to rounding.
* **Inertia.** The plan's base is a point mass plus ``robot.base_inertia`` (default 0). The simulated base
  is a solid disc of radius `SimRobot.base_radius` (its collider) with that mass, plus the scenario's
  ``base_inertia``: a small physical inertia, 1-4 % of the locked body's on the default plan (the pads a
  metre away dominate), which slows a rocking stance slightly and changes no static force. A pad is a bar
  the length of its sole.
* **Servos.** Position servos with feed-forward (`planner.sim.engine`): for the hip and the length of every
  leg ``tau = kp (q_ref - q) + kv (dq_ref - dq) + tau_ff``, ``tau_ff`` the gravity and velocity-product
  forces of the links below the joint. The gains make the leg stiff at its pad: the robot's whole weight
  W = M g on a pad deflects it by `SERVO_DEFLECTION` along the leg (kp_length = W / d) or across it at full
  reach (kp_hip = W R^2 / d). The damping is `DAMPING_RATIO` of critical for a third of the robot's mass on
  the joint: more makes MuJoCo's soft contacts chatter and creep (docs/simulate.md, "Servos"). Forces are
  limited (`FORCE_LIMIT`, `HIP_LIMIT`, in units of the weight); peaks are reported, the ankles' too.
"""

import math
from dataclasses import dataclass

SERVO_DEFLECTION = 1e-3   # [m] pad deflection under the robot's whole weight (sets every kp)
LINK_SHARE = 0.01         # share of the pad mass in each of a leg's two links
SOLE_HALF_WIDTH = 0.05    # [m] half the chord of a curved sole: a 10 cm foot, within every shipped foothold margin
SOLE_THICKNESS = 0.03     # [m] the foot's height above its lowest point (the convex mesh's top)
POINT_PAD_RADIUS = 0.01   # [m] a point pad (infinite curvature) is a sphere this small
BASE_RADIUS_SHARE = 0.5   # the base disc's radius as a share of robot.base_clearance (capped at BASE_RADIUS_MAX)
BASE_RADIUS_MAX = 0.1     # [m]
FORCE_LIMIT = 3.0         # [W] a leg's length servo pushes at most three times the robot's weight
HIP_LIMIT = 1.5           # [W R] a hip holds 1.5 times the weight at full reach
DAMPING_RATIO = 0.1


@dataclass(frozen=True)
class Servo:
    """One joint's position servo: gains and force limit."""

    kp: float        # [N/m] or [N m/rad]
    kv: float        # [N s/m] or [N m s/rad]
    limit: float     # [N] or [N m], symmetric


@dataclass(frozen=True)
class SimRobot:
    """Every number of the simulated robot (module docstring), from a `planner.inputs.scenario.Robot`."""

    base_mass: float          # [kg] the base body (the scenario's, less the hip links' share)
    base_inertia: float       # [kg m^2] the base body's own, about its centre
    base_radius: float        # [m] the base collider (a disc in the plane)
    link_mass: float          # [kg] each leg link
    pad_mass: float           # [kg] the pad body (the scenario's, less the length link's share)
    pad_inertia: float        # [kg m^2] the pad body's own, about the ankle
    sole_radius: float        # [m] the sole's radius of curvature (r_B; POINT_PAD_RADIUS for a point pad)
    sole_half_angle: float    # [rad] the sole's arc on each side of its lowest point (pi for a point pad)
    point_pad: bool           # True: the sole is a small sphere
    hip: Servo
    length: Servo
    weight: float             # [N] W = M g of the plan's robot
    legs: int


def sim_robot(robot, gravity):
    """The `SimRobot` of a scenario's ``robot`` under ``gravity`` [m/s^2]."""
    weight = robot.total_mass * gravity
    link = LINK_SHARE * robot.pad_mass
    point_pad = robot.pad_radius == 0.0
    sole_radius = POINT_PAD_RADIUS if point_pad else robot.pad_radius
    half_width = min(SOLE_HALF_WIDTH, sole_radius)
    reach = robot.reach[1]
    base_radius = min(BASE_RADIUS_SHARE * robot.base_clearance, BASE_RADIUS_MAX)
    base_mass = robot.base_mass - robot.legs * link
    share = robot.total_mass / robot.legs
    stiffness = weight / SERVO_DEFLECTION
    return SimRobot(
        base_mass=base_mass, base_inertia=base_mass * base_radius ** 2 / 2.0 + robot.base_inertia,
        base_radius=base_radius, link_mass=link, pad_mass=robot.pad_mass - link,
        pad_inertia=robot.pad_mass * half_width ** 2 / 3.0, sole_radius=sole_radius,
        sole_half_angle=math.pi if point_pad else math.asin(half_width / sole_radius), point_pad=point_pad,
        hip=_servo(stiffness * reach ** 2, share * reach ** 2, HIP_LIMIT * weight * reach),
        length=_servo(stiffness, share, FORCE_LIMIT * weight),
        weight=weight, legs=robot.legs)


def _servo(kp, inertia, limit):
    """A servo of stiffness ``kp``, damped at `DAMPING_RATIO` of critical for the load ``inertia`` on its joint."""
    return Servo(kp=kp, kv=2.0 * DAMPING_RATIO * math.sqrt(kp * inertia), limit=limit)
