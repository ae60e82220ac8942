"""Strong equilibrium along a segment of COM heights (`models.strong_segment`), and its interval arithmetic.

The search's two answers are checked by routes it does not use: a height it calls strongly balanced by
the 4^k-LP enumeration (`models.strong_equilibrium`), a segment it proves empty by a dense scan of the
exact point test. A window of strong heights narrower than the 1 mm steps of the scan the certificate
used before is built on purpose: the old scan missed it (and certified a feasible liftoff infeasible),
the search finds it.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from models import Contact, Wrench
from models.contact_modes import strong_decisions, strongly_balanced
from models.interval import Interval, sqrt
from models.stability import normal_intersection
from models.strong_equilibrium import strong_equilibrium
from models.strong_segment import strong_heights
from planner.inputs.stance import load_stance

STAIRS = load_stance(Path(__file__).resolve().parents[2] / "scenarios" / "stances" / "stairs_liftoff.toml")
X = normal_intersection(STAIRS.contacts)[0][0]     # the vertical through the normals' intersection
RHO = 0.5
# Two wrenches whose strong heights on that vertical overlap in a window 0.4 mm wide, [0.27974, 0.28014] m:
# (p = -0.1, q = -0.04) is strongly balanced above 0.27974 m, (p = 0.1, q = QB) below 0.28014 m (QB found by
# bisection on the closed form; the window is checked below with the LP enumeration).
QB = -0.022400495147399262
WINDOW = (Wrench.from_box_point(-0.1, -0.04), Wrench.from_box_point(0.1, QB))
LO, HI = 0.2005, 0.35           # a 1 mm scan from LO tests 0.2795 and 0.2805 m, on both sides of the window


def _constant(rho):
    return lambda heights: rho


def _lp_strong(contacts, com, wrenches, rho):
    return all(strong_equilibrium(contacts, com, w, radius_of_gyration=rho).strong for w in wrenches)


def test_a_window_narrower_than_the_old_scan_step_is_found():
    scan = np.arange(LO, HI + 0.0005, 0.001)
    assert not any(all(strongly_balanced(STAIRS.contacts, (X, y), w, RHO) for w in WINDOW) for y in scan)
    verdict = strong_heights(STAIRS.contacts, X, LO, HI, _constant(RHO), WINDOW)
    assert not verdict.none and verdict.strong_at is not None
    y = verdict.strong_at
    assert 0.27974 <= y <= 0.28014
    assert _lp_strong(STAIRS.contacts, (X, y), WINDOW, RHO)                     # the independent route agrees
    for outside in (0.27974 - 3e-4, 0.28014 + 3e-4):                            # and the window is that narrow
        assert not _lp_strong(STAIRS.contacts, (X, outside), WINDOW, RHO)


def test_a_segment_without_strong_heights_is_proved_empty_and_a_dense_scan_agrees():
    verdict = strong_heights(STAIRS.contacts, X, LO, 0.2795, _constant(RHO), WINDOW)
    assert verdict.none and verdict.cells > 0
    assert not _scan(STAIRS.contacts, X, np.linspace(LO, 0.2795, 2001), WINDOW, RHO)   # 40 um steps


def _scan(contacts, x, heights, wrenches, rho):
    """Whether some of ``heights`` is strongly balanced at every wrench (the exact point test, in one batch)."""
    decided = strong_decisions([(contacts, (x, float(y)), rho) for y in heights], wrenches)
    return any(all(strong for _, strong in row) for row in decided)


def _random_liftoff(rng):
    """Two contacts leaning opposite ways, the vertical through their normals' intersection, a box."""
    contacts = []
    for side in (-1, 1):
        angle = math.radians(rng.uniform(10, 75)) * -side
        contacts.append(Contact((side * rng.uniform(0.3, 0.9), rng.uniform(-0.2, 0.2)),
                                (-math.sin(angle), math.cos(angle)), rng.uniform(0.2, 0.9)))
    x = normal_intersection(contacts)[0][0]
    p, q = rng.uniform(0.0, 0.5), rng.uniform(0.0, 0.08)
    wrenches = [Wrench.from_box_point(a, b) for a in (-p, p) for b in (-q, q)]
    return contacts, x, wrenches, rng.uniform(0.2, 1.0)


@pytest.mark.parametrize("point_mass", [False, True])
def test_random_segments_agree_with_a_dense_scan_and_the_lp(point_mass):
    """Every proof of an empty segment survives a 0.5 mm scan of the point test; every strong height found is
    strong by the LPs; an undecided segment is rare. Both bodies: with inertia and a point mass."""
    rng = np.random.default_rng(31 + point_mass)
    outcomes = {"none": 0, "strong": 0, "undecided": 0}
    for _ in range(14):
        contacts, x, wrenches, rho = _random_liftoff(rng)
        rho = 0.0 if point_mass else rho
        lo = rng.uniform(-0.5, 1.5)
        hi = lo + rng.uniform(0.05, 0.6)
        verdict = strong_heights(contacts, x, lo, hi, None if point_mass else _constant(rho), wrenches)
        if verdict.none:
            outcomes["none"] += 1
            assert not _scan(contacts, x, np.arange(lo, hi, 0.0005), wrenches, rho)
        elif verdict.strong_at is not None:
            outcomes["strong"] += 1
            assert lo <= verdict.strong_at <= hi
            assert _lp_strong(contacts, (x, verdict.strong_at), wrenches, rho)
        else:
            outcomes["undecided"] += 1
    assert outcomes["none"] >= 2 and outcomes["strong"] >= 2 and outcomes["undecided"] <= 1, outcomes


def test_interval_arithmetic_encloses_every_value():
    """Seeded operands: each result of + - * / square sqrt lies within the interval of its operands' intervals."""
    rng = np.random.default_rng(7)
    a = np.sort(rng.uniform(-3, 3, (2, 2000)), axis=0)
    b = np.sort(rng.uniform(-3, 3, (2, 2000)), axis=0)
    A, B = Interval(a[0], a[1]), Interval(b[0], b[1])
    x = a[0] + rng.uniform(0, 1, 2000) * (a[1] - a[0])
    y = b[0] + rng.uniform(0, 1, 2000) * (b[1] - b[0])
    for result, value in ((A + B, x + y), (A - B, x - y), (A * B, x * y), (A / B, x / y), (A * A, x * x),
                          (2.5 - A, 2.5 - x), (sqrt(A * A), np.abs(x))):
        assert np.all((result.lo <= value) & (value <= result.hi))
    assert np.all((A / B).lo[(b[0] <= 0) & (b[1] >= 0)] == -np.inf)      # a denominator that may be 0
    zero = Interval(0.0) * Interval(-1.0, 2.0)
    assert zero.lo == 0 and zero.hi == 0 and (Interval(0.0) / Interval(1.0, 2.0)).sign() == 0
