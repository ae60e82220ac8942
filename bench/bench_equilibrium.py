"""Equilibrium regions (models/equilibrium.py): LP vs closed form, and vectorized membership tests."""

import math

import numpy as np

from bench.harness import at_least, at_most, median_seconds, Result
from models import Contact, Wrench, WrenchBox
from models.equilibrium import feasible_region, pairwise_region, robust_region

POINTS = 100_000


def _stance(k):
    """k upright contacts along a gently uneven floor (a bounded strip, the planner's common case)."""
    rng = np.random.default_rng(k)
    contacts = []
    for i in range(k):
        slope = rng.uniform(-0.5, 0.5)
        contacts.append(Contact((-1.0 + 2.0 * i / max(k - 1, 1), rng.uniform(-0.2, 0.2)),
                                (-math.sin(slope), math.cos(slope)), rng.uniform(0.2, 0.8)))
    return contacts


def run() -> list[Result]:
    rows = []
    wrench = Wrench((0.1, -1.0), 0.02)
    for k in (2, 3, 6):
        contacts = _stance(k)
        lp = median_seconds(lambda: feasible_region(contacts, wrench))
        closed = median_seconds(lambda: pairwise_region(contacts, wrench))
        rows.append(Result(f"feasible_region (LP, HiGHS) k={k}", lp * 1e6, "us"))
        if k == 3:
            rows.append(at_most(f"pairwise_region (closed form) k={k}", closed * 1e6, "us", 50.0))
        else:
            rows.append(Result(f"pairwise_region (closed form) k={k}", closed * 1e6, "us"))
        rows.append(Result(f"LP / closed form k={k}", lp / closed, "x", note="same strip, two routes"))
    points = np.random.default_rng(0).uniform(-2.0, 2.0, (POINTS, 2))
    strip = feasible_region(_stance(3), wrench)
    t = median_seconds(lambda: strip.contains(points))
    rows.append(at_least(f"Strip.contains, {POINTS} points", POINTS / t, "points/s", 1e7))
    region = robust_region(_stance(3), WrenchBox(p=(-0.2, 0.2), q=(-0.05, 0.05)))
    t = median_seconds(lambda: region.contains(points))
    rows.append(at_least(f"RobustRegion.contains, {POINTS} points", POINTS / t, "points/s", 1e7,
                         note="bounded" if region.is_bounded else "unbounded"))
    t = median_seconds(lambda: robust_region(_stance(3), WrenchBox(p=(-0.2, 0.2), q=(-0.05, 0.05))))
    rows.append(Result("robust_region k=3 (2 LP pairs)", t * 1e3, "ms"))
    return rows
