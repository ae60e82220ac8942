"""The frozen corpus nobody tuned on (issue 31): plausible random terrains from a generator of its own.

`tests/random_scenarios.py` is the corpus the planner was tuned on. This module draws other
scenarios, from seeds `SEEDS` that were fixed, with this generator, *before* any change of the
planner's attempts was tried on any corpus: `bench/bench_unseen.py` reports on them, and nothing in
the planner may be chosen by looking at them. Do not change the generator or the seeds: a changed
corpus is a seen one.

Four kinds of terrain, taken by ``KINDS[seed % 4]``, all walked left to right:

- ``zigzag``: rising and falling segments of 0.4-1.4 m at 10-50 deg each way, one friction for all;
- ``rocks``: irregular rock faces, rising 15-55 deg and falling back 5-35 deg, 0.3-1.3 m long, a
  friction per face (0.35-1.0);
- ``stairs``: treads tilted -3..-12 deg, 0.45-0.95 m deep, risers of 55-85 deg and 0.15-0.5 m;
- ``slope``: a climb or descent of 5-25 deg overall, as a sawtooth of steep short faces and long
  gentle ones; friction varies from face to face over 0.25-1.1 (wet patches, dry rock).

The robot: base 3-30 kg; massless pads (``pad_mass = 0``) in a fifth of the draws, else 0.2-3 kg;
no base inertia (``base_inertia`` left at its default 0) in half of them, else 0.02-1.5 kg m^2, so
about one draw in ten is a point mass; pads of radius 0.25-4 m (a point pad in one draw of ten);
reach ``[0.15-0.45, 1.5-2.5]`` m; base clearance 0.15-0.4 m; pad clearance 0.05-0.15 m. The box has
``|p| <= 0.1`` and ``|q| <= 0.04`` m (sometimes no torque at all); 1-6 swings; equilibrium strong
(the default, key left out) in four draws of five, weak in the rest. Knots: 3-5 per stance, 4-6 per
swing. Nothing is redrawn: a draw that `planner.inputs.scenario` refuses is a bad input the planner must
refuse before solving, and counts as such.
"""

import math
import random

KINDS = ("zigzag", "rocks", "stairs", "slope")
SEEDS = range(310000, 310060)     # frozen with the generator, before any tuning (module docstring)
SALT = "climb-unseen-31"          # mixed into every seed: these draws share nothing with the tuned corpus


def kind_of(seed):
    """The kind of terrain of ``seed``."""
    return KINDS[seed % len(KINDS)]


def scenario_name(seed):
    """``{kind}_{seed}``: the name of `unseen_scenario(seed)`."""
    return f"{kind_of(seed)}_{seed}"


def corpus():
    """``[(name, toml_text), ...]`` of every seed of `SEEDS`."""
    return [(scenario_name(seed), unseen_scenario(seed)) for seed in SEEDS]


def unseen_scenario(seed):
    """The TOML text of the scenario of ``seed`` (module docstring); the same text on every machine."""
    rng = random.Random(f"{SALT}-{seed}")
    kind = kind_of(seed)
    swings = rng.randint(1, 6)
    count = 3 + swings + rng.randint(0, 2)
    reach = [rng.uniform(0.15, 0.45), rng.uniform(1.5, 2.5)]
    longest = reach[1] / 1.7                       # three consecutive footholds within the reach, mostly
    terrain, lengths = _TERRAINS[kind](rng, count, longest)
    margin = math.floor(min(rng.uniform(0.05, 0.2), 0.4 * min(lengths)) * 1e4) / 1e4   # as written (4 digits)
    robot = {"base_mass": rng.uniform(3.0, 30.0),
             "pad_mass": 0.0 if rng.random() < 0.2 else rng.uniform(0.2, 3.0),
             "pad_radius": 0.0 if rng.random() < 0.1 else rng.uniform(0.25, 4.0),
             "reach": reach,
             "base_clearance": rng.uniform(0.15, 0.4),
             "pad_clearance": rng.uniform(0.05, 0.15),
             "foothold_margin": margin}
    if rng.random() < 0.5:
        robot["base_inertia"] = rng.uniform(0.02, 1.5)
    # a millimetre inside the margin, so that the 4 digits written stay within it
    starts = [min(max(rng.uniform(0.25, 0.75) * lengths[i], margin + 1e-3), lengths[i] - margin - 1e-3)
              for i in range(3)]
    p_hi = rng.uniform(0.0, 0.1)
    p = [-p_hi if rng.random() < 0.5 else -rng.uniform(0.0, 0.1), p_hi]
    q = [0.0, 0.0] if rng.random() < 0.2 else [-rng.uniform(0.0, 0.04), rng.uniform(0.0, 0.04)]
    weak = rng.random() < 0.2
    stability = [f"sliding_tolerance = {_number(rng.uniform(0.1, 0.3))}",
                 f"lambda_margin = {_number(rng.uniform(0.01, 0.03))}",
                 f"kappa_margin = {_number(rng.uniform(0.03, 0.08))}"]
    if weak:
        stability.append('equilibrium = "weak"')
    lines = [f"# Unseen corpus (bench/unseen_corpus.py), seed {seed}: {kind}; never used to tune the planner.",
             f'name = "{scenario_name(seed)}"',
             "", "[terrain]", *terrain,
             "", "[robot]", *(f"{key} = {_number(value)}" for key, value in robot.items()),
             "", "[start]",
             "footholds = [" + ", ".join(f"{{ segment = {i}, s = {_number(s)} }}" for i, s in enumerate(starts)) + "]",
             "", "[gait]", f"swings = {swings}",
             "", "[disturbance]", f"p = {_number(p)}", f"q = {_number(q)}",
             "", "[stability]", *stability,
             "", "[knots]", f"stance = {rng.randint(3, 5)}", f"swing = {rng.randint(4, 6)}",
             "", "[cost]", "robustness = 1.0", f"sliding = {_number(rng.uniform(0.5, 2.0))}",
             f"smoothness = {_number(rng.uniform(0.05, 0.3))}"]
    return "\n".join(lines) + "\n"


def _polyline(pieces):
    """``vertices`` TOML line and segment lengths of (length, angle deg) pieces laid end to end from (0, 0)."""
    x, y, vertices = 0.0, 0.0, [(0.0, 0.0)]
    for length, angle in pieces:
        x, y = x + length * math.cos(math.radians(angle)), y + length * math.sin(math.radians(angle))
        vertices.append((round(x, 4), round(y, 4)))
    lengths = [math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(vertices, vertices[1:])]
    return f"vertices = {_number(vertices)}   # [m]", lengths


def _zigzag(rng, count, longest):
    sign = rng.choice((1, -1))
    pieces = [(rng.uniform(0.4, min(1.4, longest)), (sign if i % 2 == 0 else -sign) * rng.uniform(10, 50))
              for i in range(count)]
    line, lengths = _polyline(pieces)
    return [line, f"mu = {_number(rng.uniform(0.3, 1.0))}"], lengths


def _rocks(rng, count, longest):
    sign = rng.choice((1, -1))
    pieces = []
    for i in range(count):
        rising = (sign if i % 2 == 0 else -sign) > 0
        angle = rng.uniform(15, 55) if rising else -rng.uniform(5, 35)
        pieces.append((rng.uniform(0.3, min(1.3, longest)), angle))
    line, lengths = _polyline(pieces)
    return [line, f"mu = {_number([rng.uniform(0.35, 1.0) for _ in pieces])}"], lengths


def _stairs(rng, count, longest):
    pieces = []
    for i in range(count):
        if i % 2 == 0:
            pieces.append((rng.uniform(0.45, min(0.95, longest)), -rng.uniform(3, 12)))
        else:
            angle = rng.uniform(55, 85)
            pieces.append((rng.uniform(0.15, 0.5) / math.sin(math.radians(angle)), angle))
    line, lengths = _polyline(pieces)
    tread, riser = rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0)
    return [line, f"mu = {_number([tread if i % 2 == 0 else riser for i in range(count)])}"], lengths


def _slope(rng, count, longest):
    grade = rng.choice((1, -1)) * rng.uniform(5, 25)          # [deg] the overall climb or descent
    steep_first = rng.random() < 0.5
    pieces = []
    for i in range(count):
        steep = (i % 2 == 0) == steep_first
        if steep:
            pieces.append((rng.uniform(0.25, min(0.7, longest)), grade + math.copysign(rng.uniform(25, 45), grade)))
        else:
            pieces.append((rng.uniform(0.6, min(1.4, longest)), grade - math.copysign(rng.uniform(20, 40), grade)))
    line, lengths = _polyline(pieces)
    return [line, f"mu = {_number([rng.uniform(0.25, 1.1) for _ in pieces])}"], lengths


_TERRAINS = {"zigzag": _zigzag, "rocks": _rocks, "stairs": _stairs, "slope": _slope}


def _number(value):
    """TOML text of a number or a (nested) list of numbers, rounded so that the text is stable."""
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_number(v) for v in value) + "]"
    return repr(round(float(value), 4))
