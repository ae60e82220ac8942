"""Equilibrium regions (models/equilibrium.py): LP vs closed form, and vectorized membership tests;
strong equilibrium (models/contact_modes.py vs models/strong_equilibrium.py): closed form vs 4^k LPs."""

import math
from unittest import mock

import numpy as np

from bench.harness import at_least, at_most, median_seconds, Result
from models import Contact, Wrench, WrenchBox, contact_modes
from models.contact_modes import strong_margin, strongly_balanced
from models.equilibrium import feasible_region, pairwise_region, robust_region
from models.strong_equilibrium import strong_equilibrium

POINTS = 100_000
STANCES = 40      # seeded stances per k of the strong-equilibrium rows


def _stance(k):
    """k upright contacts along a gently uneven floor (a bounded strip, the planner's common case)."""
    rng = np.random.default_rng(k)
    contacts = []
    for i in range(k):
        slope = rng.uniform(-0.5, 0.5)
        contacts.append(Contact((-1.0 + 2.0 * i / max(k - 1, 1), rng.uniform(-0.2, 0.2)),
                                (-math.sin(slope), math.cos(slope)), rng.uniform(0.2, 0.8)))
    return contacts


def _strong_stances(k, count=STANCES):
    """``count`` seeded stances (contacts, com, wrench, radius of gyration) on k contacts: pads spread along x,
    normals up to 80 deg from the vertical (floors to walls), mu 0.05-0.8, the COM above, a box-vertex wrench;
    a mix of strong, weak-only and unbalanced stances."""
    rng = np.random.default_rng(100 + k)
    stances = []
    for _ in range(count):
        contacts = []
        for i in range(k):
            tilt = rng.uniform(-1.4, 1.4)
            contacts.append(Contact((-1.0 + 2.0 * i / (k - 1) + rng.uniform(-0.2, 0.2), rng.uniform(-0.3, 0.3)),
                                    (-math.sin(tilt), math.cos(tilt)), float(rng.uniform(0.05, 0.8))))
        com = (float(rng.uniform(-1.2, 1.2)), float(rng.uniform(0.3, 1.2)))
        wrench = Wrench.from_box_point(rng.uniform(-0.3, 0.3), rng.uniform(-0.1, 0.1))
        stances.append((contacts, com, wrench, float(rng.uniform(0.3, 1.0))))
    return stances


def _strong_rows(k):
    """Per-stance times of the closed-form strong margin, the LP enumeration and `strongly_balanced`."""
    stances = _strong_stances(k)
    lp_route = lambda: [strong_equilibrium(c, com, w, radius_of_gyration=rho) for c, com, w, rho in stances]
    references = lp_route()                 # also builds and caches the HiGHS solvers
    with mock.patch.object(contact_modes, "strong_equilibrium", wraps=strong_equilibrium) as fallback:
        answers = [strongly_balanced(*stance) for stance in stances]
    agree = sum(a == r.strong for a, r in zip(answers, references))
    strong = sum(r.strong for r in references)
    weak = sum(r.weak for r in references) - strong
    closed = median_seconds(lambda: [strong_margin(*stance) for stance in stances]) / len(stances)
    lp = median_seconds(lp_route, repeat=3, number=1) / len(stances)
    balanced = median_seconds(lambda: [strongly_balanced(*stance) for stance in stances]) / len(stances)
    outcomes = (f"{len(stances)} seeded stances: {strong} strong, {weak} weak only, "
                f"{len(stances) - strong - weak} neither")
    return [
        Result(f"strong_margin (closed form, {contact_modes.mode_count(k)} modes) k={k}", closed * 1e6, "us",
               note=f"per stance; {outcomes}"),
        Result(f"strong_equilibrium (LP enumeration, 4^{k} modes, HiGHS) k={k}", lp * 1e3, "ms", note="per stance"),
        Result(f"strong_equilibrium / strong_margin k={k}", lp / closed, "x", note="same stances, two routes"),
        Result(f"strongly_balanced (closed form, LP fallback) k={k}", balanced * 1e6, "us",
               note=f"per stance, weak LP included; LP enumeration on {fallback.call_count} of {len(stances)}; "
                    f"agrees with strong_equilibrium on {agree}"),
    ]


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
    for k in (2, 3):
        rows += _strong_rows(k)
    return rows
