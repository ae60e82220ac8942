"""Seeded random scenarios (issue 10, "converge on terrains nobody tuned for"): the corpus of tests and bench.

`random_scenario(seed)` returns the TOML text of one valid scenario (scenarios/README.md), the same text
for the same seed on every machine: only `random.Random(seed)` draws it, and every number is written
rounded. Three kinds, taken in turn by the seed (``KINDS[seed % 3]``):

- ``zigzag``: segments alternately rising and falling at 15-45 deg each way, 0.5-1.5 m long, friction
  0.3-1.0 per segment; either one random period repeated (``repeat``) or every segment jittered;
- ``irregular``: a polyline given by its vertices, rising and falling at 5-50 deg, with a random trend,
  so that the net slope goes either way;
- ``stairs``: treads at -5..-10 deg, risers at 60-80 deg, 0.2-0.45 m high.

Consecutive segments always lean opposite ways: with the default targets the two legs that stay at a
liftoff stand on consecutive segments, and same-leaning normals would only be refused before solving
(Rimon et al. Prop. 5.1), which measures nothing. Everything else is drawn within what the robot of the
shipped scenarios can plausibly do: base 5-20 kg, pads 0.5-2 kg of radius 0 or 0.3-3 m, reach
``[0.2-0.4, 1.6-2.4]`` m (segments at most ``reach[1] / 1.6`` long, so three consecutive footholds fit in
the annulus), base clearance 0.2-0.35 m, pad clearance 0.1 m, a disturbance box with ``|p| <= 0.08`` and
``|q| <= 0.03`` m, 1-6 swings. Point pads (radius 0) make 15 % of the draws: at a two-leg liftoff they
need the COM below the intersection of the normals (eq. 20), so they are nearly always certified
infeasible. Equilibrium is weak in 30 % of the zigzags and irregular ones and in half the stairs (the
shipped stairs are weak: strong stairs are mostly certified infeasible), strong in the rest.

The start footholds lie on segments 0-2. A draw that `planner.inputs.scenario.load_scenario` refuses (start
normals, enclosing circle larger than the reach, a segment too short for the foothold margin) is
replaced by the draw of ``seed * 1000 + k`` for k = 1, 2, ..., so every text returned loads.
"""

import math
import random
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from dataclasses import replace

from planner.base.errors import InfeasibleError, ScenarioError
from planner.inputs.scenario import load_scenario
from planner.nlp.diagnosis import diagnose
from planner.nlp.solve import solve
from planner.plan.document import plan_from_solution
from planner.strategy.attempts import plan_scenario
from planner.verify.knots import verify_plan

KINDS = ("zigzag", "irregular", "stairs")
MAX_SWINGS = 6
REDRAWS = 50          # draws tried per seed before giving up
POINT_PADS = 0.15     # share of point pads (pad_radius = 0): their first liftoff is nearly always certified
WEAK = {"zigzag": 0.3, "irregular": 0.3, "stairs": 0.5}   # share of stability.equilibrium = "weak" per kind


def kind_of(seed):
    """The kind of terrain `random_scenario(seed)` draws."""
    return KINDS[seed % len(KINDS)]


def scenario_name(seed):
    """The ``name`` of `random_scenario(seed)`: its kind and its seed."""
    return f"{kind_of(seed)}_{seed:04d}"


def random_scenario(seed, max_swings=MAX_SWINGS):
    """The TOML text of a valid random scenario, deterministic in ``seed`` (module docstring).

    ``max_swings`` (1-6) caps ``gait.swings``; the draw of every other value does not depend on it.
    """
    if not 1 <= max_swings <= MAX_SWINGS:
        raise ValueError(f"max_swings must be in [1, {MAX_SWINGS}], got {max_swings}")
    kind, name = kind_of(seed), scenario_name(seed)
    for k in range(REDRAWS):
        draw = seed if k == 0 else seed * 1000 + k
        text = _draw(random.Random(draw), kind, name, draw, max_swings)
        if _loads(text):
            return text
    raise RuntimeError(f"no valid {kind} scenario in {REDRAWS} draws from seed {seed}")


def corpus(count, seed=0, max_swings=MAX_SWINGS):
    """``[(name, toml_text), ...]`` of the ``count`` scenarios of seeds ``seed``, ``seed + 1``, ... (kinds in turn)."""
    return [(scenario_name(s), random_scenario(s, max_swings)) for s in range(seed, seed + count)]


def load_text(text, name="random"):
    """The validated `Scenario` of a TOML text (written to a temporary file for `load_scenario`)."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{name}.toml"
        path.write_text(text)
        return load_scenario(path)


def _loads(text):
    try:
        load_text(text)
    except ScenarioError:
        return False
    return True


# --- drawing --------------------------------------------------------------------------------------

def _draw(rng, kind, name, draw, max_swings):
    reach_hi = rng.uniform(1.6, 2.4)
    longest = min(1.5, reach_hi / 1.6)           # [m] segments longer than this do not fit three footholds
    drawn = rng.randint(1, MAX_SWINGS)            # drawn from 1-6 whatever the cap, so the cap changes nothing else
    swings = min(drawn, max_swings)
    count = 3 + drawn + rng.randint(0, 2)         # start on segments 0-2, one new segment per swing, spare ones
    terrain, lengths, note = _TERRAINS[kind](rng, count, longest)
    margin = min(rng.uniform(0.1, 0.2), 0.45 * min(lengths))
    robot = {
        "base_mass": rng.uniform(5.0, 20.0),
        "pad_mass": rng.uniform(0.5, 2.0),
        "pad_radius": 0.0 if rng.random() < POINT_PADS else rng.uniform(0.3, 3.0),
        "reach": [rng.uniform(0.2, 0.4), reach_hi],
        "base_clearance": rng.uniform(0.2, 0.35),
        "pad_clearance": 0.1,
        "foothold_margin": margin,
    }
    footholds = [(segment, _on_segment(rng, lengths[segment], margin)) for segment in range(3)]
    p = _interval(rng, 0.08)
    q = _interval(rng, 0.03)
    equilibrium = "weak" if rng.random() < WEAK[kind] else "strong"
    stability = {"sliding_tolerance": rng.uniform(0.15, 0.25), "lambda_margin": 0.02, "kappa_margin": 0.05}
    lines = [
        f"# Random scenario, seed {draw} (tests/random_scenarios.py): {note}.",
        f'name = "{name}"',
        f'description = "random {kind}, {count} segments, {swings} swing{"s" if swings > 1 else ""}, '
        f'{equilibrium} equilibrium"',
        "",
        "[terrain]",
        *terrain,
        "",
        "[robot]",
        *(f"{key} = {_number(value)}" for key, value in robot.items()),
        "",
        "[start]",
        "footholds = [" + ", ".join(f"{{ segment = {i}, s = {_number(s)} }}" for i, s in footholds) + "]",
        "",
        "[gait]",
        f"swings = {swings}",
        "order = [0, 1, 2]",
        "",
        "[disturbance]",
        f"p = {_number(p)}",
        f"q = {_number(q)}",
        "",
        "[stability]",
        *(f"{key} = {_number(value)}" for key, value in stability.items()),
        f'equilibrium = "{equilibrium}"',
        "",
        "[knots]",
        "stance = 4",
        "swing = 5",
        "",
        "[cost]",
        "robustness = 1.0",
        "sliding = 1.0",
        "smoothness = 0.1",
    ]
    return "\n".join(lines) + "\n"


def _zigzag(rng, count, longest):
    """Alternating +-15-45 deg segments; half of them one period repeated, half jittered segment by segment."""
    sign = rng.choice((1, -1))                    # the first segment rises or falls
    if rng.random() < 0.5:
        period = [(rng.uniform(0.5, longest), sign * rng.uniform(15, 45)),
                  (rng.uniform(0.5, longest), -sign * rng.uniform(15, 45))]
        mu = [rng.uniform(0.3, 1.0) for _ in period]
        repeat = (count + 1) // 2
        lengths = [length for length, _ in period] * repeat
        return ([f"segments = {_number(period)}   # [m, deg], the pattern", f"repeat = {repeat}",
                 f"mu = {_number(mu)}"], lengths, "a periodic zigzag")
    pieces = [(rng.uniform(0.5, longest), (sign if i % 2 == 0 else -sign) * rng.uniform(15, 45))
              for i in range(count)]
    mu = [rng.uniform(0.3, 1.0) for _ in pieces]
    return ([f"segments = {_number(pieces)}   # [m, deg]", f"mu = {_number(mu)}"],
            [length for length, _ in pieces], "a zigzag of uneven segments")


def _irregular(rng, count, longest):
    """Vertices of a polyline rising and falling at 5-50 deg, steeper one way than the other by a random trend."""
    sign = rng.choice((1, -1))
    trend = rng.uniform(-15, 15)                  # [deg] added to rises, taken from falls: a net climb or descent
    x, y = 0.0, rng.uniform(-0.2, 0.2)
    vertices, lengths = [(x, y)], []
    for i in range(count):
        rising = (sign if i % 2 == 0 else -sign) > 0
        magnitude = min(50.0, max(5.0, rng.uniform(5, 50) + (trend if rising else -trend)))
        angle = math.radians(magnitude if rising else -magnitude)
        length = rng.uniform(0.5, longest)
        x, y = x + length * math.cos(angle), y + length * math.sin(angle)
        vertices.append((round(x, 4), round(y, 4)))
    for (x0, y0), (x1, y1) in zip(vertices, vertices[1:]):
        lengths.append(math.hypot(x1 - x0, y1 - y0))
    mu = [rng.uniform(0.3, 1.0) for _ in lengths]
    return ([f"vertices = {_number(vertices)}   # [m]", f"mu = {_number(mu)}"], lengths,
            f"an irregular polyline, trend {trend:+.1f} deg")


def _stairs(rng, count, longest):
    """Treads at -5..-10 deg and risers at 60-80 deg, each step drawn on its own."""
    pieces, mu = [], []
    tread_mu, riser_mu = rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0)
    for i in range(count):
        if i % 2 == 0:
            pieces.append((rng.uniform(0.5, min(0.9, longest)), -rng.uniform(5, 10)))
            mu.append(min(1.0, max(0.3, tread_mu + rng.uniform(-0.1, 0.1))))
        else:
            angle = rng.uniform(60, 80)
            pieces.append((rng.uniform(0.2, 0.45) / math.sin(math.radians(angle)), angle))
            mu.append(min(1.0, max(0.3, riser_mu + rng.uniform(-0.1, 0.1))))
    return ([f"segments = {_number(pieces)}   # [m, deg]: tread, riser, ...", f"mu = {_number(mu)}"],
            [length for length, _ in pieces], "stairs")


_TERRAINS = {"zigzag": _zigzag, "irregular": _irregular, "stairs": _stairs}


def _on_segment(rng, length, margin):
    """[m] a start foothold in the middle 30-70 % of its segment, at least ``margin`` from both ends."""
    return min(max(rng.uniform(0.3, 0.7) * length, margin), length - margin)


def _interval(rng, bound):
    """A box interval [lo, hi] around 0 with |lo|, |hi| <= bound: symmetric half the time."""
    hi = rng.uniform(0.0, bound)
    lo = -hi if rng.random() < 0.5 else -rng.uniform(0.0, bound)
    return [lo, hi]


def _number(value):
    """TOML text of a number or a (nested) list of numbers, rounded so the text is stable."""
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_number(v) for v in value) + "]"
    return repr(round(float(value), 4))


# --- planning one scenario ------------------------------------------------------------------------

PLANNED, CERTIFIED, UNKNOWN = "planned", "certified infeasible", "unknown"
PLANNED_SEEDS = (0, 1, 3, 5, 7, 9, 11, 12)   # planned when chosen: a certificate on one of them would be false


@dataclass(frozen=True)
class Case:
    """How `planner.strategy.attempts.plan_scenario` ended on one corpus scenario."""

    name: str
    kind: str
    seed: int
    outcome: str              # PLANNED, CERTIFIED (an `InfeasibleError` before or after the attempts) or UNKNOWN
    iterations: int           # Ipopt iterations over every attempt tried (0 when certified before solving)
    wall_s: float             # [s] the whole plan_scenario call (builds included)
    cpu_s: float              # [s] its CPU time (the process's: a loaded machine stretches wall_s, not this)
    attempt: str | None       # name of the attempt that verified (PLANNED only)
    attempts: tuple           # names of the attempts tried
    message: str              # CERTIFIED: the certificate; UNKNOWN: the first attempt's failure; else ""
    plan: object = None       # the verified `Plan` (PLANNED only)


def plan_case(name, text):
    """Plan one corpus scenario and classify the outcome (`Case`); anything but `InfeasibleError` propagates."""
    scenario = load_text(text, name)
    seed = int(name.rsplit("_", 1)[1])
    start, cpu = time.perf_counter(), time.process_time()
    try:
        outcome = plan_scenario(scenario)
    except InfeasibleError as error:        # before solving, or after every attempt failed (error.attempts)
        tried = getattr(error, "attempts", ())
        return Case(name, kind_of(seed), seed, CERTIFIED, sum(a["iterations"] for a in tried),
                    time.perf_counter() - start, time.process_time() - cpu, None, tuple(a["name"] for a in tried),
                    str(error))
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    iterations = sum(a["iterations"] for a in outcome.attempts)
    names = tuple(a["name"] for a in outcome.attempts)
    if outcome.plan is not None:
        return Case(name, kind_of(seed), seed, PLANNED, iterations, wall, cpu, names[-1], names, "", outcome.plan)
    solution = outcome.solution                   # the first attempt's
    first = diagnose(solution).message() if not solution.success else outcome.report.error().args[0]
    return Case(name, kind_of(seed), seed, UNKNOWN, iterations, wall, cpu, None, names,
                f"{outcome.attempts[0]['return_status']}: {first}")


# --- the multi-start oracle: feasibility by other means -----------------------------------------------

# A grid of starts around the strategy's (planner.strategy.attempt_order.ATTEMPTS): new footholds at 30 % and 70 % of their
# segments as well as the middle, COM guesses from 0.35 to 1.2 m, twice the default iteration limit (the
# middle footholds at 0.35, 0.6 and 0.9 m are left out: the strategy tried them when the grid was set).
ORACLE_STARTS = tuple((fraction, height) for fraction in (0.3, 0.5, 0.7) for height in (0.35, 0.6, 0.9, 1.2)
                      if not (fraction == 0.5 and height in (0.35, 0.6, 0.9)))
ORACLE_MAX_ITER = 1000


def oracle_start(scenario, starts=ORACLE_STARTS):
    """The first start of ``starts`` from which Ipopt reaches an iterate `planner.verify.knots` accepts, as
    ``{"foothold_fraction", "guess_height", "max_iter"}``, or None: a plan found this way proves the
    scenario feasible (the planner's own attempts may still miss it)."""
    for fraction, height in starts:
        if solves_from(scenario, {"foothold_fraction": fraction, "guess_height": height,
                                  "max_iter": ORACLE_MAX_ITER}):
            return {"foothold_fraction": fraction, "guess_height": height, "max_iter": ORACLE_MAX_ITER}
    return None


def solves_from(scenario, start):
    """Whether the solve from ``start`` (an `oracle_start` result) gives an iterate that verifies."""
    limited = replace(scenario, solver=replace(scenario.solver, max_iter=start["max_iter"]))
    solution = solve(limited, guess_height=start["guess_height"], foothold_fraction=start["foothold_fraction"])
    return verify_plan(plan_from_solution(solution, status="optimal" if solution.success else "feasible")).ok
