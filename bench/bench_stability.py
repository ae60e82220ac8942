"""Timings of models.stability: stable regions for k = 1, 2, 3 and the symbolic twins' numeric calls."""

import math

import numpy as np

from bench.harness import Result, median_seconds
from models import Contact
from models.sliding import delta_theta_function, sliding_margin_function
from models.stability import (contact_arrays, frictionless_multipliers, kappa_G_function, multipliers_function,
                              stable_region)


def _stances():
    def c(x, angle, radius=0.2, terrain=0.0):
        return Contact(x, (-math.sin(angle), math.cos(angle)), 0.5, 1.0 / radius, terrain)
    one = [Contact((0.0, 0.0), (0.0, 1.0), 0.5, 1 / 0.3, -0.5)]
    two = [c((-1.0, 0.0), -0.5), c((1.0, 0.2), 0.5)]
    three = two + [c((0.2, -0.2), 0.1)]
    return one, two, three


def run():
    one, two, three = _stances()
    rows = []
    for k, stance in ((1, one), (2, two), (3, three)):
        seconds = median_seconds(lambda s=stance: stable_region(s))
        rows.append(Result(f"stable_region k={k}", seconds * 1e6, "us"))
    seconds = median_seconds(lambda: frictionless_multipliers(three, (0.1, 0)))
    rows.append(Result("frictionless_multipliers k=3", seconds * 1e6, "us"))
    pts2, nrm2, kb2, ka2 = contact_arrays(two)
    pts3, nrm3, _, _ = contact_arrays(three)
    com = np.array([0.0, -1.0])
    com0 = np.array([stable_region(two).x_interval[0], -1.0])
    twins = [
        ("twin multipliers k=2", multipliers_function(2), (pts2, nrm2, com)),
        ("twin multipliers k=3", multipliers_function(3), (pts3, nrm3, com)),
        ("twin kappa_G", kappa_G_function(), (pts2, nrm2, kb2, ka2, com)),
        ("twin sliding_margin", sliding_margin_function(), (pts2, nrm2, kb2, ka2, com0, com0 + [0.02, -0.1], 0.1)),
        ("twin delta_theta", delta_theta_function(), (pts2, nrm2, kb2, ka2, com0, com0 + [0.02, -0.1])),
    ]
    for name, fn, args in twins:
        seconds = median_seconds(lambda f=fn, a=args: f(*a))
        rows.append(Result(name, seconds * 1e6, "us", note="numeric call of the casadi.Function (DM in/out)"))
    return rows
