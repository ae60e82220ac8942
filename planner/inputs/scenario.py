"""Scenario files: the validated, frozen description of one climbing problem (scenarios/README.md).

A `Scenario` is plain data: terrain, robot, start footholds, gait, disturbance
box, stability margins, knots, cost weights and solver options. It never
touches CasADi; `planner.nlp.transcription` turns it into an NLP.

Every dataclass checks itself on construction and raises `ScenarioError` with
the dotted key of the offending field; `load_scenario` adds the file name, so a
bad file always ends in one line such as
``scenarios/x.toml: key 'robot.reach': must be [lo, hi] with lo <= hi, got [1.8, 0.3]``.
"""

import dataclasses
import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from models import Terrain, WrenchBox
from models.errors import ModelInputError
from models.stability import equilibrium_region

from planner.base.errors import ScenarioError
from planner.base.tomlio import Table, load_document
from planner.inputs.terrain_profile import TerrainProfile, read_profile

LEGS = 3  # the 3-2-3 gait of Rimon et al. Sec. VI-C is for a three-legged robot
# Size limits: far above every shipped scenario, low enough that a typo cannot build an NLP
# that exhausts memory or runs for hours (a 10**8 `repeat` used to be killed by the OOM killer).
MAX_SEGMENTS = 10_000     # terrain segments (after `repeat`)
# Measured (issue 12): 256 swings of bench/long_climb.toml (2308 knots) plan in one process with a peak
# RSS of 1.7 GB, about 0.75 MB per knot; these caps keep a plan within about 2.5 GB.
MAX_SWINGS = 300          # gait.swings, also through `climb plan --steps`
MAX_KNOTS = 50            # knots.stance and knots.swing
EQUILIBRIA = ("strong", "weak")   # stability.equilibrium
MU_STRATEGIES = ("adaptive", "monotone")   # solver.mu_strategy: Ipopt's barrier parameter update
TIMING_PROFILES = ("fly-through", "stop-and-go")   # timing.profile (`planner.plan.timing`)
MAX_ATTEMPTS = 7          # solver.attempts: the length of `planner.strategy.attempt_order.ATTEMPTS`
MAX_RATE = 1000.0         # [Hz] timing.rate (a 100 s climb at 1 kHz is 10^5 samples)
MAX_PLAN_KNOTS = 3000     # knots of the whole plan (the default knots give 9 per swing)
MAX_EVALUATIONS = 1000    # goal.evaluations: candidate sequences solved by the search


class FieldError(ScenarioError):
    """A field of a scenario dataclass is invalid; `load_scenario` prefixes the file name."""

    def __init__(self, key, message):
        super().__init__(f"key '{key}': {message}")
        self.key, self.detail = key, message


def _require(condition, key, message):
    if not condition:
        raise FieldError(key, message)


@dataclass(frozen=True)
class TerrainSpec:
    """Piecewise-linear terrain, walked left to right (the body lives on the left of the walk)."""

    vertices: tuple   # [m] ((x, y), ...), at least two
    mu: tuple         # [-] friction coefficient per segment, >= 0
    profile: TerrainProfile | None = None   # the measured profile the vertices simplify, if any

    def __post_init__(self):
        _require(len(self.vertices) >= 2, "terrain.vertices", "needs at least 2 points")
        _require(len(self.vertices) - 1 <= MAX_SEGMENTS, "terrain",
                 f"must have at most {MAX_SEGMENTS} segments, got {len(self.vertices) - 1}")
        _require(len(self.mu) == len(self.vertices) - 1, "terrain.mu",
                 f"needs one value per segment ({len(self.vertices) - 1}), got {len(self.mu)}")
        if self.profile is not None:
            self._check_profile()
        try:
            self.build()
        except ModelInputError as error:
            raise FieldError("terrain", str(error)) from None

    def _check_profile(self):
        """The vertices and mu must be the profile's simplification, recomputed (`planner.inputs.terrain_profile`)."""
        profile, vertices = self.profile, tuple(map(tuple, self.vertices))
        if vertices != profile.vertices:
            differ = next((i for i, (a, b) in enumerate(zip(vertices, profile.vertices)) if a != b),
                          min(len(vertices), len(profile.vertices)))
            raise FieldError("terrain.vertices", f"must be the {len(profile.kept)} points of terrain.profile kept by "
                                                 f"Douglas-Peucker at tolerance {profile.tolerance:g} m; vertex "
                                                 f"{differ} differs")
        segment_mu = profile.segment_mu()
        if segment_mu is None:
            _require(len(set(self.mu)) == 1, "terrain.mu",
                     "must be one value for every segment (the profile has no mu column)")
        else:
            _require(tuple(self.mu) == segment_mu, "terrain.mu",
                     "must be, per segment, the least mu of the profile points it spans")

    def build(self):
        """The `models.Terrain` of this spec."""
        return Terrain(self.vertices, self.mu)

    @property
    def segment_count(self):
        return len(self.vertices) - 1


@dataclass(frozen=True)
class Robot:
    """The three-legged mechanism of Sec. VI-C: a base and three pads on massless legs."""

    base_mass: float          # [kg] > 0
    pad_mass: float           # [kg] >= 0, each pad
    pad_radius: float         # [m] >= 0, radius of the pads' circular contact surface; 0 = point pad
    reach: tuple              # [m] (lo, hi): every pad stays in this annulus around the base
    base_clearance: float     # [m] >= 0, base height above the terrain (normal distance)
    pad_clearance: float      # [m] >= 0, swinging pad above the terrain
    foothold_margin: float    # [m] >= 0, footholds stay this far from their segment's ends
    base_inertia: float = 0.0  # [kg m^2] >= 0, the base's own rotational inertia about its centre (0: a point mass)
    legs: int = LEGS          # must be 3

    def __post_init__(self):
        _require(self.legs == LEGS, "robot.legs", f"must be {LEGS} (the 3-2-3 gait), got {self.legs}")
        _require(self.base_mass > 0, "robot.base_mass", f"must be > 0 kg, got {self.base_mass:g}")
        _require(self.pad_mass >= 0, "robot.pad_mass", f"must be >= 0 kg, got {self.pad_mass:g}")
        _require(self.pad_radius >= 0, "robot.pad_radius", f"must be >= 0 m, got {self.pad_radius:g}")
        lo, hi = self.reach
        _require(0 <= lo < hi, "robot.reach", f"must be [lo, hi] with 0 <= lo < hi, got [{lo:g}, {hi:g}]")
        _require(self.base_inertia >= 0, "robot.base_inertia", f"must be >= 0 kg m^2, got {self.base_inertia:g}")
        for name in ("base_clearance", "pad_clearance", "foothold_margin"):
            value = getattr(self, name)
            _require(value >= 0, f"robot.{name}", f"must be >= 0 m, got {value:g}")

    @property
    def total_mass(self):
        """[kg] base plus all pads (legs are massless)."""
        return self.base_mass + self.legs * self.pad_mass

    @property
    def point_mass(self):
        """Whether the locked body is a point mass: no pad mass and no base inertia, so its radius of gyration is
        0 at every configuration (strong equilibrium is then that of vanishing inertia, `models.contact_modes`)."""
        return self.pad_mass == 0 and self.base_inertia == 0

    @property
    def pad_curvature(self):
        """[1/m] kappa_B of every pad; math.inf for a point pad."""
        return math.inf if self.pad_radius == 0 else 1.0 / self.pad_radius


@dataclass(frozen=True)
class Foothold:
    """A pad resting on terrain segment ``segment`` at arc parameter ``s`` [m] from its first vertex."""

    segment: int
    s: float


@dataclass(frozen=True)
class Gait:
    """The swings of the 3-2-3 gait: which leg moves, and onto which segment."""

    swings: int | None        # number of swings (two-legged phases), >= 1; None: chosen by the search ([goal])
    order: tuple              # legs to swing, cycled: swing j moves leg order[j % len(order)]
    targets: tuple | None = None   # target segment per swing; None: the segment after the front-most foothold

    def __post_init__(self):
        _require(len(self.order) >= 1 and all(0 <= leg < LEGS for leg in self.order), "gait.order",
                 f"must be a non-empty list of leg indices in [0, {LEGS - 1}], got {list(self.order)}")
        if self.swings is None:
            _require(self.targets is None, "gait.targets", "needs gait.swings (or a [goal], which chooses both)")
            return
        _require(1 <= self.swings <= MAX_SWINGS, "gait.swings",
                 f"must be an integer in [1, {MAX_SWINGS}], got {self.swings}")
        if self.targets is not None:
            _require(len(self.targets) >= self.swings, "gait.targets",
                     f"needs a target segment for each of the {self.swings} swings, got {len(self.targets)} "
                     f"(or omit it to step onto the segment after the front-most foothold)")

    def leg(self, swing):
        """The leg that moves in swing ``swing`` (0-based)."""
        return self.order[swing % len(self.order)]


@dataclass(frozen=True)
class Goal:
    """Where the climb ends (``[goal]``): the contact-sequence search (`planner.strategy`) chooses the target
    segments and the number of swings. The goal is reached when every pad's last foothold is at x >= ``x``."""

    x: float                  # [m] every pad ends at a foothold at or beyond this abscissa
    swing_cost: float = 0.1   # [1 per swing] > 0, the cost of one swing: the other terms favour many short swings
    max_swings: int = 24      # the search considers sequences of at most this many swings
    evaluations: int = 16     # at most this many candidate sequences are planned (solved with Ipopt)

    def __post_init__(self):
        _require(math.isfinite(self.x), "goal.x", f"must be a finite abscissa in m, got {self.x!r}")
        _require(self.swing_cost > 0 and math.isfinite(self.swing_cost), "goal.swing_cost",
                 f"must be > 0 (without a price per swing the cheapest climb takes as many short swings as "
                 f"goal.max_swings allows), got {self.swing_cost:g}")
        _require(1 <= self.max_swings <= MAX_SWINGS, "goal.max_swings",
                 f"must be an integer in [1, {MAX_SWINGS}], got {self.max_swings}")
        _require(1 <= self.evaluations <= MAX_EVALUATIONS, "goal.evaluations",
                 f"must be an integer in [1, {MAX_EVALUATIONS}], got {self.evaluations}")


@dataclass(frozen=True)
class Stability:
    """Margins of the SMT conditions and the bounded-sliding tolerance (Rimon et al. Sec. V-VI)."""

    sliding_tolerance: float  # [m] > 0, allowed footprint displacement when a leg lifts (Lemma 6.2)
    lambda_margin: float      # [-] >= 0, three-leg frictionless multipliers >= this (weight-relative)
    kappa_margin: float       # [m] >= 0, kappa_G <= -kappa_margin at liftoff (eq. 20)
    equilibrium: str = "strong"   # "strong": every knot strongly balanced (Pang & Trinkle); "weak": the LP only
    strong_margin: float = 0.001  # [-] >= 0, every non-static contact mode violates a condition by this

    def __post_init__(self):
        _require(self.sliding_tolerance > 0, "stability.sliding_tolerance",
                 f"must be > 0 m, got {self.sliding_tolerance:g}")
        _require(self.lambda_margin >= 0, "stability.lambda_margin", f"must be >= 0, got {self.lambda_margin:g}")
        _require(self.kappa_margin >= 0, "stability.kappa_margin", f"must be >= 0 m, got {self.kappa_margin:g}")
        _require(self.equilibrium in EQUILIBRIA, "stability.equilibrium",
                 f"must be one of {', '.join(map(repr, EQUILIBRIA))}, got {self.equilibrium!r}")
        _require(self.strong_margin >= 0, "stability.strong_margin", f"must be >= 0, got {self.strong_margin:g}")


@dataclass(frozen=True)
class Knots:
    """Knots per phase: configurations where every constraint of the phase is enforced."""

    stance: int               # >= 2, knots of a three-legged phase (the last one before liftoff)
    swing: int                # >= 2, knots of a swing phase: the liftoff knot, then the pad in the air

    def __post_init__(self):
        _require(2 <= self.stance <= MAX_KNOTS, "knots.stance",
                 f"must be an integer in [2, {MAX_KNOTS}], got {self.stance}")
        _require(2 <= self.swing <= MAX_KNOTS, "knots.swing", f"must be an integer in [2, {MAX_KNOTS}], got {self.swing}")


@dataclass(frozen=True)
class CostWeights:
    """Weights of the named cost terms (planner/nlp/cost.py documents each term)."""

    robustness: float = 1.0   # [1] on minus the mean force margin
    sliding: float = 1.0      # [1/rad^2] on the predicted rotation while a leg swings
    smoothness: float = 1.0   # [1/m^2] on knot-to-knot motion of the base and the swinging pad

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            _require(value >= 0, f"cost.{f.name}", f"must be >= 0, got {value:g}")


@dataclass(frozen=True)
class SolverOptions:
    """Ipopt options exposed to scenarios."""

    max_iter: int = 500       # Ipopt iteration limit, per attempt
    tol: float = 1e-8         # Ipopt convergence tolerance
    mu_strategy: str = "adaptive"   # Ipopt's barrier update of the first attempt (the last one uses the other)
    attempts: int = MAX_ATTEMPTS    # solve attempts tried in order until one verifies (`planner.strategy.attempts`)

    def __post_init__(self):
        _require(self.max_iter >= 1, "solver.max_iter", f"must be an integer >= 1, got {self.max_iter}")
        _require(self.tol > 0, "solver.tol", f"must be > 0, got {self.tol:g}")
        _require(self.mu_strategy in MU_STRATEGIES, "solver.mu_strategy",
                 f"must be one of {', '.join(map(repr, MU_STRATEGIES))}, got {self.mu_strategy!r}")
        _require(1 <= self.attempts <= MAX_ATTEMPTS, "solver.attempts",
                 f"must be an integer in [1, {MAX_ATTEMPTS}], got {self.attempts}")


@dataclass(frozen=True)
class TimingOptions:
    """How a plan is timed (`planner.plan.timing`): the profile, the sample rate and optional speed and acceleration
    limits."""

    profile: str = "fly-through"             # one of TIMING_PROFILES
    rate: float = 100.0                      # [Hz] trajectory samples per second, at least (> 0)
    max_base_speed: float = math.inf         # [m/s] > 0; inf: no limit
    max_base_acceleration: float = math.inf  # [m/s^2] > 0
    max_pad_speed: float = math.inf          # [m/s] > 0, the swinging pad
    max_pad_acceleration: float = math.inf   # [m/s^2] > 0

    def __post_init__(self):
        _require(self.profile in TIMING_PROFILES, "timing.profile",
                 f"must be one of {', '.join(map(repr, TIMING_PROFILES))}, got {self.profile!r}")
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name != "profile":
                _require(value > 0 and not math.isnan(value), f"timing.{f.name}", f"must be > 0, got {value:g}")
        _require(math.isfinite(self.rate) and self.rate <= MAX_RATE, "timing.rate",
                 f"must be a rate in (0, {MAX_RATE:g}] Hz, got {self.rate:g}")


@dataclass(frozen=True)
class Scenario:
    """One validated climbing problem."""

    name: str
    terrain: TerrainSpec
    robot: Robot
    start: tuple              # one `Foothold` per leg
    gait: Gait
    disturbance: WrenchBox    # weight-relative box: p = f_x / (M g), q = tau / (M g) [m]
    stability: Stability
    knots: Knots
    cost: CostWeights = field(default_factory=CostWeights)
    solver: SolverOptions = field(default_factory=SolverOptions)
    gravity: float = 9.81     # [m/s^2] > 0
    description: str = ""
    external: WrenchBox = field(default_factory=WrenchBox)   # the box's external-disturbance part; the rest
    # of the box is the inertial budget of a timed plan (`planner.plan.timing`)
    timing: TimingOptions = field(default_factory=TimingOptions)
    goal: Goal | None = None  # with a goal, the search chooses gait.swings and gait.targets (`planner.strategy`)
    motion_budget: WrenchBox | None = None   # not a file key: the part of `available_budget` a plan's motion may
    # use, chosen by a solve attempt (`planner.strategy.attempt_order`) and stored in the plan's
    # ``timing.inertial_budget``; None: all of it

    @property
    def available_budget(self):
        """The `WrenchBox` of inertial wrenches whose sum with every external one stays in the box: for each side,
        the box's bound minus the external part's bound on that side (the Minkowski difference; it holds 0)."""
        return _side_difference(self.disturbance, self.external)

    @property
    def inertial_budget(self):
        """The inertial wrenches a plan's motion may take (the bounded-sliding cones are tilted by its corners, the
        time law keeps the motion inside it): `motion_budget`, or all of `available_budget`."""
        return self.available_budget if self.motion_budget is None else self.motion_budget

    @property
    def motion_external(self):
        """The external part of the box the motion leaves: the box minus `inertial_budget` side by side (the
        declared ``external`` when the motion takes the whole available budget)."""
        return self.external if self.motion_budget is None else _side_difference(self.disturbance, self.motion_budget)

    def with_motion_budget(self, budget):
        """A copy whose motion takes the inertial wrenches of ``budget`` (a `WrenchBox` inside `available_budget`),
        leaving the rest of the box to outside pushes."""
        return dataclasses.replace(self, motion_budget=budget)

    def with_motion_share(self, share):
        """A copy whose motion takes ``share`` (in (0, 1]) of `available_budget` on every side."""
        budget = self.available_budget
        return self.with_motion_budget(WrenchBox(p=(share * budget.p[0], share * budget.p[1]),
                                                 q=(share * budget.q[0], share * budget.q[1])))

    def __post_init__(self):
        if self.terrain.profile is not None:   # the clearances hold against the polyline; the rock is within tolerance
            tolerance, robot = self.terrain.profile.tolerance, self.robot
            _require(tolerance < min(robot.pad_clearance, robot.base_clearance), "terrain.tolerance",
                     f"must be < robot.pad_clearance = {robot.pad_clearance:g} m and robot.base_clearance = "
                     f"{robot.base_clearance:g} m: the clearances are enforced against the simplified polyline and "
                     f"the measured points lie up to the tolerance from it, so a tolerance as large as a clearance "
                     f"voids it; got {tolerance:g} m")
        _require(self.gravity > 0, "gravity", f"must be > 0 m/s^2, got {self.gravity:g}")
        for name in ("p", "q"):
            (lo, hi), (box_lo, box_hi) = getattr(self.external, name), getattr(self.disturbance, name)
            _require(box_lo <= lo and hi <= box_hi, f"disturbance.external_{name}",
                     f"must lie within disturbance.{name} = [{box_lo:g}, {box_hi:g}] (the external part of the "
                     f"box; the rest is the inertial budget), got [{lo:g}, {hi:g}]")
        if self.motion_budget is not None:
            _require(budget_inside(self.motion_budget.p, self.motion_budget.q, self.available_budget),
                     "timing.inertial_budget",
                     f"must hold 0 and lie inside the box minus its external part, p "
                     f"{list(self.available_budget.p)}, q {list(self.available_budget.q)}; got p "
                     f"{list(self.motion_budget.p)}, q {list(self.motion_budget.q)}")
        robot = self.robot
        _require(not (robot.point_mass and self.stability.equilibrium == "strong" and robot.base_clearance == 0
                      and robot.reach[0] == 0), "robot.base_clearance",
                 "must be > 0 (or robot.reach[0] > 0) for a point mass (robot.pad_mass = 0, robot.base_inertia = 0) "
                 "in strong equilibrium: a pad could then stand at the base, a contact at the body's COM, about "
                 "which a body without inertia has no defined pivot; got 0 with robot.reach[0] = 0")
        _require(len(self.start) == self.robot.legs, "start.footholds",
                 f"needs one foothold per leg ({self.robot.legs}), got {len(self.start)}")
        for leg, foothold in enumerate(self.start):
            self._check_foothold(foothold, f"start.footholds[{leg}]")
        self._check_start_stance()
        swings, key = ((self.gait.swings, "gait.swings") if self.gait.swings is not None
                       else (self.goal.max_swings, "goal.max_swings") if self.goal is not None else (None, None))
        _require(swings is not None, "gait.swings", "is required (or give a [goal] and let the planner choose)")
        total = self.knots.stance * (swings + 1) + self.knots.swing * swings
        _require(total <= MAX_PLAN_KNOTS, key,
                 f"{swings} swings with knots.stance = {self.knots.stance} and knots.swing = "
                 f"{self.knots.swing} make {total} knots; at most {MAX_PLAN_KNOTS} are allowed")
        self.swing_targets()  # validates the gait against the terrain
        if self.goal is not None:
            self._check_goal_on_terrain()
        if self.goal is not None and self.gait.swings is not None:
            self._check_goal_reachable()

    def _check_foothold(self, foothold, key):
        count = self.terrain.segment_count
        _require(0 <= foothold.segment < count, f"{key}.segment",
                 f"must be a segment index in [0, {count - 1}], got {foothold.segment}")
        length = self.terrain_model.length(foothold.segment)
        margin = self.robot.foothold_margin
        _require(2 * margin < length, "robot.foothold_margin",
                 f"must be < half the length of segment {foothold.segment} ({length:g} m) so that {key} "
                 f"has room on it, got {margin:g} m")
        _require(margin <= foothold.s <= length - margin, f"{key}.s",
                 f"must lie on segment {foothold.segment} at least robot.foothold_margin = {margin:g} m "
                 f"from its ends, in [{margin:g}, {length - margin:g}] m, got {foothold.s:g}")

    def _check_start_stance(self):
        """The robot must be able to stand on its start footholds: normals spanning the vertical, pads in reach."""
        terrain = self.terrain_model
        contacts = [terrain.contact(f.segment, f.s, self.robot.pad_radius) for f in self.start]
        _require(not equilibrium_region(contacts).is_empty, "start.footholds",
                 f"the normals of segments {[f.segment for f in self.start]} do not positively span the vertical, "
                 f"so no equilibrium exists on them (Rimon et al. Prop. 5.1); use segments leaning both ways")
        radius = _enclosing_radius([c.point for c in contacts])
        _require(radius <= self.robot.reach[1], "start.footholds",
                 f"no base position is within robot.reach[1] = {self.robot.reach[1]:g} m of all three pads "
                 f"(their smallest enclosing circle has radius {radius:.3g} m); move the footholds closer")

    def _check_goal_on_terrain(self):
        """The terrain is walked left to right (x grows along every segment: the goal is a bound on the arc
        parameter, `constraints.goal`), some segment holds a foothold at x >= goal.x, and some start pad is
        before it (else there is nothing to plan)."""
        terrain, margin = self.terrain_model, self.robot.foothold_margin
        back = [i for i in range(terrain.segment_count) if terrain.direction(i)[0] <= 0]
        if back:
            raise FieldError("goal", f"needs a terrain whose x grows along every segment; segment {back[0]} does "
                                     f"not (vertical or walked right to left)")
        start_x = min(terrain.point(f.segment, f.s)[0] for f in self.start)
        _require(start_x < self.goal.x, "goal.x", f"must be beyond the rear start pad (x = {start_x:g} m), "
                                                  f"or every pad is there already; got {self.goal.x:g} m")
        furthest = max(self._last_foothold_x(i) for i in range(terrain.segment_count)
                       if terrain.length(i) > 2 * margin)
        _require(self.goal.x <= furthest, "goal.x", f"must be at most {furthest:g} m, the furthest x a foothold can "
                                                    f"have on this terrain, got {self.goal.x:g} m")

    def _last_foothold_x(self, segment):
        """[m] the largest x of a foothold on ``segment``: its far end less the margin (x grows along it)."""
        terrain = self.terrain_model
        return terrain.point(segment, terrain.length(segment) - self.robot.foothold_margin)[0]

    def _check_goal_reachable(self):
        """A resolved goal scenario (a chosen sequence): every pad's last foothold can be at x >= goal.x."""
        final = {leg: ("start", foothold) for leg, foothold in enumerate(self.start)}
        for leg, target in self.swing_targets():
            final[leg] = ("target", target)
        for leg, (kind, where) in sorted(final.items()):
            if kind == "start":
                x = self.terrain_model.point(where.segment, where.s)[0]
                _require(x >= self.goal.x, "goal.x", f"leg {leg} never swings and stays at x = {x:g} m, before "
                                                     f"the goal x = {self.goal.x:g} m")
            else:
                x = self._last_foothold_x(where)
                _require(x >= self.goal.x, "goal.x", f"leg {leg} ends on segment {where}, whose footholds end at "
                                                     f"x = {x:g} m, before the goal x = {self.goal.x:g} m")

    @property
    def needs_search(self):
        """Whether the contact-sequence search must choose the swings first (a [goal] without a sequence)."""
        return self.gait.swings is None

    def with_sequence(self, targets):
        """The scenario of one candidate contact sequence: ``len(targets)`` swings onto ``targets``."""
        return dataclasses.replace(self, gait=dataclasses.replace(self.gait, swings=len(targets),
                                                                  targets=tuple(targets)))

    @cached_property
    def terrain_model(self):
        """The `models.Terrain` built from `terrain`."""
        return self.terrain.build()

    def swing_targets(self):
        """``[(leg, target_segment), ...]`` for every swing, checked against the terrain."""
        count = self.terrain.segment_count
        segments = [f.segment for f in self.start]
        result = []
        for swing in range(self.gait.swings or 0):
            leg = self.gait.leg(swing)
            if self.gait.targets is not None:
                target, key = self.gait.targets[swing], f"gait.targets[{swing}]"
                _require(0 <= target < count, key, f"must be a segment index in [0, {count - 1}], got {target}")
            else:
                target = max(segments) + 1
                _require(target < count, "gait.swings",
                         f"swing {swing} would step onto segment {target}, but the terrain has only {count} "
                         f"segments; lengthen the terrain or lower gait.swings to {swing}")
            length = self.terrain_model.length(target)
            _require(length > 2 * self.robot.foothold_margin, f"gait.targets[{swing}]" if self.gait.targets
                     else "robot.foothold_margin",
                     f"segment {target} ({length:g} m) is too short for a foothold "
                     f"robot.foothold_margin = {self.robot.foothold_margin:g} m from both ends")
            segments[leg] = target
            result.append((leg, target))
        return result

    def with_swings(self, swings):
        """A copy with ``swings`` swings (``climb plan --steps``), validated like the original."""
        _require(self.goal is None, "goal", f"the planner chooses the number of swings to reach the goal; remove "
                                            f"--steps {swings} or the [goal] table")
        return dataclasses.replace(self, gait=dataclasses.replace(self.gait, swings=swings))

    def to_dict(self):
        """The scenario as plain JSON-ready data (embedded in plan files)."""
        data = dataclasses.asdict(self)
        del data["motion_budget"]       # the plan's choice, stored in its timing: the embedded scenario is the file's
        data["disturbance"] = {"p": list(self.disturbance.p), "q": list(self.disturbance.q)}
        data["external"] = {"p": list(self.external.p), "q": list(self.external.q)}
        data["timing"] = {k: None if isinstance(v, float) and math.isinf(v) else v
                          for k, v in data["timing"].items()}   # JSON: no inf
        return _jsonable(data)


def budget_inside(p, q, available):
    """Whether the box of ``p`` and ``q`` ([lo, hi] pairs, not yet a `WrenchBox`: a plan file's may have lo > hi)
    holds the zero wrench and lies inside the `WrenchBox` ``available``."""
    return all(outer[0] <= inner[0] <= 0.0 <= inner[1] <= outer[1] for inner, outer in ((p, available.p), (q, available.q)))


def _side_difference(box, part):
    """The `WrenchBox` of ``box``'s bounds minus ``part``'s, side by side (the Minkowski difference of two boxes)."""
    return WrenchBox(p=(box.p[0] - part.p[0], box.p[1] - part.p[1]), q=(box.q[0] - part.q[0], box.q[1] - part.q[1]))


def _enclosing_radius(points):
    """[m] radius of the smallest circle containing three points (half the longest side if obtuse)."""
    a, b, c = (np.asarray(p, dtype=float) for p in points)
    sides = sorted([np.linalg.norm(b - c), np.linalg.norm(c - a), np.linalg.norm(a - b)])
    if sides[2] ** 2 >= sides[0] ** 2 + sides[1] ** 2:          # right or obtuse: the longest side is a diameter
        return sides[2] / 2
    area = abs(np.cross(np.append(b - a, 0), np.append(c - a, 0))[2]) / 2
    return sides[0] * sides[1] * sides[2] / (4 * area)         # circumradius


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    return value


# --- reading files ------------------------------------------------------------------------------

def load_scenario(path, swings=None):
    """Read and validate the scenario file at ``path``; every problem is one `ScenarioError` naming file and key.

    ``swings`` overrides ``gait.swings`` (``climb plan --steps``) and is validated with the file.
    """
    root = load_document(path)
    try:
        scenario = _scenario(root, Path(path))
        if swings is not None:
            scenario = scenario.with_swings(swings)
    except FieldError as error:
        suffix = f" (with --steps {swings})" if swings is not None else ""
        raise ScenarioError(f"{root.path}: {error}{suffix}") from None
    return scenario


def scenario_from_data(data, path):
    """The `Scenario` of the TOML data ``data`` (a dict), validated as `load_scenario` validates the file ``path``
    (a sweep point: its base scenario's data with the point's values set)."""
    try:
        return _scenario(Table(data, path, ""), Path(path))
    except FieldError as error:
        raise ScenarioError(f"{path}: {error}") from None


TOP_LEVEL_KEYS = ("name", "description", "gravity", "terrain", "robot", "start", "gait", "disturbance", "stability",
                  "knots", "cost", "solver", "timing", "goal")
TERRAIN_KEYS = ("vertices", "segments", "profile", "tolerance", "start", "repeat", "mu")
DISTURBANCE_KEYS = ("p", "q", "external_p", "external_q")


def _field_names(cls):
    """The keys of a TOML table read field by field into the dataclass ``cls``."""
    return tuple(f.name for f in dataclasses.fields(cls))


def _scenario(root, path):
    root.allow(*TOP_LEVEL_KEYS)
    name = root.string("name", default=path.stem)
    description = root.string("description", default="")
    gravity = root.number("gravity", positive=True, default=9.81)
    terrain = _terrain(root.table("terrain"))
    robot = _robot(root.table("robot"))
    start = _start(root.table("start"))
    goal = _goal(root.table("goal", default=None))
    gait = _gait(root.table("gait"), goal)
    disturbance, external = _disturbance(root.table("disturbance", default=None))
    stability = _stability(root.table("stability"))
    knots = _knots(root.table("knots"))
    cost = _cost(root.table("cost", default=None))
    solver = _solver(root.table("solver", default=None))
    timing = _timing(root.table("timing", default=None))
    root.finish()
    return Scenario(name=name, description=description, gravity=gravity, terrain=terrain, robot=robot,
                    start=start, gait=gait, disturbance=disturbance, stability=stability, knots=knots,
                    cost=cost, solver=solver, external=external, timing=timing, goal=goal)


def _terrain(table):
    table.allow(*TERRAIN_KEYS)
    if [table.has(key) for key in ("vertices", "segments", "profile")].count(True) != 1:
        raise table.error("segments", "give exactly one of 'vertices' ([[x, y], ...] in m), "
                                      "'segments' ([[length m, angle deg], ...]) or 'profile' (a CSV file of "
                                      "measured x, y [m] and optionally mu, with 'tolerance')")
    for key, needs in (("start", "segments"), ("repeat", "segments"), ("tolerance", "profile")):
        if table.has(key) and not table.has(needs):
            raise table.error(key, f"only applies with '{needs}'")
    if table.has("profile"):
        return _profile_terrain(table)
    repeat = table.integer("repeat", minimum=1, maximum=MAX_SEGMENTS, default=1)
    if table.has("vertices"):
        vertices = _pairs(table, "vertices", "[x, y] points in m")
        per_pattern = len(vertices) - 1
    else:
        pieces = _pairs(table, "segments", "[length m, angle deg] pairs")
        if len(pieces) * repeat > MAX_SEGMENTS:
            raise table.error("repeat", f"{len(pieces)} segments repeated {repeat} times make "
                                        f"{len(pieces) * repeat}; at most {MAX_SEGMENTS} segments are allowed")
        for i, (length, angle) in enumerate(pieces):
            if length <= 0:
                raise table.error(f"segments[{i}]", f"length must be > 0 m, got {length:g}")
            if not -90 < angle < 90:
                raise table.error(f"segments[{i}]", f"angle must be in (-90, 90) deg "
                                                    f"(terrain is walked left to right), got {angle:g}")
        x, y = table.vector("start", default=(0.0, 0.0))
        vertices = [(x, y)]
        for length, angle in pieces * repeat:
            x, y = x + length * math.cos(math.radians(angle)), y + length * math.sin(math.radians(angle))
            vertices.append((x, y))
        per_pattern = len(pieces)
    count = len(vertices) - 1
    if isinstance(table.raw("mu"), list):
        mu = table.numbers("mu", minimum=0.0)
        if len(mu) == per_pattern:
            mu = mu * repeat
        if len(mu) != count:
            raise table.error("mu", f"needs a single number or one value per segment ({per_pattern}), got {len(mu)}")
    else:
        mu = [table.number("mu", minimum=0.0)] * count
    table.finish()
    return TerrainSpec(vertices=tuple(vertices), mu=tuple(mu))


def _profile_terrain(table):
    """The terrain of ``profile`` (a CSV file relative to the scenario file's directory) and ``tolerance``."""
    written = table.string("profile")
    tolerance = table.number("tolerance", positive=True)
    try:
        points, point_mu = read_profile(table.path.parent / written)
        profile = TerrainProfile(path=written, tolerance=tolerance, points=points, mu=point_mu)
    except ScenarioError as error:
        raise table.error("profile", str(error)) from None
    if point_mu is None:
        mu = (table.number("mu", minimum=0.0),) * (len(profile.kept) - 1)
    elif table.has("mu"):
        raise table.error("mu", f"the profile {written} has a mu column; give friction there or here, not both")
    else:
        mu = profile.segment_mu()
    table.finish()
    return TerrainSpec(vertices=profile.vertices, mu=mu, profile=profile)


def _pairs(table, key, what):
    raw = table.raw(key)
    if not isinstance(raw, list) or not raw:
        raise table.error(key, f"must be a non-empty list of {what}")
    for index, item in enumerate(raw):
        if (not isinstance(item, list) or len(item) != 2 or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in item)):
            raise table.error(f"{key}[{index}]", f"must be a pair of finite numbers, got {item!r}")
    return [(float(a), float(b)) for a, b in raw]


def _robot(table):
    table.allow(*_field_names(Robot))
    robot = Robot(
        legs=table.integer("legs", default=LEGS),
        base_mass=table.number("base_mass", positive=True),
        pad_mass=table.number("pad_mass", minimum=0.0),
        pad_radius=table.number("pad_radius", minimum=0.0),
        reach=table.interval("reach"),
        base_clearance=table.number("base_clearance", minimum=0.0),
        pad_clearance=table.number("pad_clearance", minimum=0.0),
        foothold_margin=table.number("foothold_margin", minimum=0.0, default=0.05),
        base_inertia=table.number("base_inertia", minimum=0.0, default=0.0),
    )
    table.finish()
    return robot


def _start(table):
    footholds = []
    table.allow("footholds")
    for item in table.tables("footholds"):
        item.allow(*_field_names(Foothold))
        footholds.append(Foothold(segment=item.integer("segment", minimum=0), s=item.number("s")))
        item.finish()
    table.finish()
    return tuple(footholds)


def _gait(table, goal):
    table.allow(*_field_names(Gait))
    if goal is not None:
        for key in ("swings", "targets"):
            if table.has(key):
                raise table.error(key, "is chosen by the planner when the scenario has a [goal]; remove it (or "
                                       "remove [goal] to fix the swings yourself)")
    swings = None if goal is not None else table.integer("swings", minimum=1, maximum=MAX_SWINGS)
    order = tuple(_integers(table, "order", default=(0, 1, 2)))
    targets = _integers(table, "targets", default=None)
    table.finish()
    return Gait(swings=swings, order=order, targets=None if targets is None else tuple(targets))


def _goal(table):
    if table is None:
        return None
    table.allow(*_field_names(Goal))
    defaults = Goal(x=0.0)
    goal = Goal(x=table.number("x"),
                swing_cost=table.number("swing_cost", default=defaults.swing_cost),
                max_swings=table.integer("max_swings", minimum=1, maximum=MAX_SWINGS, default=defaults.max_swings),
                evaluations=table.integer("evaluations", minimum=1, maximum=MAX_EVALUATIONS,
                                          default=defaults.evaluations))
    table.finish()
    return goal


def _integers(table, key, default):
    value = table.raw(key)
    if value is None:
        return default
    if not isinstance(value, list) or not all(isinstance(v, int) and not isinstance(v, bool) for v in value):
        raise table.error(key, f"must be a list of integers, got {value!r}")
    return value


def _disturbance(table):
    """(the box, its external part) of ``[disturbance]``."""
    if table is None:
        return WrenchBox(), WrenchBox()
    table.allow(*DISTURBANCE_KEYS)
    box = WrenchBox(p=table.interval("p", default=(0.0, 0.0)), q=table.interval("q", default=(0.0, 0.0)))
    external = WrenchBox(p=table.interval("external_p", default=(0.0, 0.0)),
                         q=table.interval("external_q", default=(0.0, 0.0)))
    table.finish()
    return box, external


def _timing(table):
    if table is None:
        return TimingOptions()
    table.allow(*_field_names(TimingOptions))
    defaults = TimingOptions()
    timing = TimingOptions(profile=table.string("profile", choices=TIMING_PROFILES, default=defaults.profile),
                           **{f.name: table.number(f.name, positive=True, default=getattr(defaults, f.name))
                              for f in dataclasses.fields(TimingOptions) if f.name != "profile"})
    table.finish()
    return timing


def _stability(table):
    table.allow(*_field_names(Stability))
    stability = Stability(
        sliding_tolerance=table.number("sliding_tolerance", positive=True),
        lambda_margin=table.number("lambda_margin", minimum=0.0, default=0.02),
        kappa_margin=table.number("kappa_margin", minimum=0.0, default=0.05),
        equilibrium=table.string("equilibrium", choices=EQUILIBRIA, default="strong"),
        strong_margin=table.number("strong_margin", minimum=0.0, default=0.001),
    )
    table.finish()
    return stability


def _knots(table):
    table.allow(*_field_names(Knots))
    knots = Knots(stance=table.integer("stance", minimum=2, maximum=MAX_KNOTS),
                  swing=table.integer("swing", minimum=2, maximum=MAX_KNOTS))
    table.finish()
    return knots


def _cost(table):
    if table is None:
        return CostWeights()
    table.allow(*_field_names(CostWeights))
    defaults = CostWeights()
    cost = CostWeights(**{f.name: table.number(f.name, minimum=0.0, default=getattr(defaults, f.name))
                          for f in dataclasses.fields(CostWeights)})
    table.finish()
    return cost


def _solver(table):
    if table is None:
        return SolverOptions()
    table.allow(*_field_names(SolverOptions))
    defaults = SolverOptions()
    solver = SolverOptions(max_iter=table.integer("max_iter", minimum=1, default=defaults.max_iter),
                           tol=table.number("tol", positive=True, default=defaults.tol),
                           mu_strategy=table.string("mu_strategy", choices=MU_STRATEGIES,
                                                    default=defaults.mu_strategy),
                           attempts=table.integer("attempts", minimum=1, maximum=MAX_ATTEMPTS,
                                                  default=defaults.attempts))
    table.finish()
    return solver
