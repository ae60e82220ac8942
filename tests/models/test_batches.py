"""The batched evaluations of the post-processing against the one-call routes they replace in `climb plan` and
`climb verify`.

Each batch is checked against an independent route on seeded inputs: the closed-form contact modes on numpy
arrays against one float evaluation per stance (bit for bit); the active-set enumeration of the internal-force
QP against HiGHS (`casadi.conic`); the closed-form weak-equilibrium decision against the LP; the block-diagonal
LP against one LP per strip; the batched leg and path sweeps against the single computation on the whole
terrain; the plan file against the writer it replaced.
"""

import json
import math

import numpy as np
import pytest

from models import Contact, Wrench, WrenchBox
from models import equilibrium, internal_force, motion_geometry as sweep
from models.contact_modes import (mode_exclusions, mode_exclusions_of, strong_decisions, strong_margin, strong_margins,
                                  strongly_balanced)
from models.equilibrium import equilibrium_multipliers, feasible_region, feasible_regions, in_equilibrium
from models.internal_force import required_internal_force, required_internal_forces
from tests.models.test_strong_equilibrium import _random_stance, _structured_stance
from tests.models.test_motion_geometry import clipped, random_point, random_terrain

BOX = WrenchBox((-0.05, 0.05), (-0.02, 0.02))
WRENCHES = BOX.vertices() + [Wrench(), Wrench.from_box_point(0.4, -0.2)]


def _stances(seed, count=120):
    """Seeded (contacts, com, radius of gyration) of 1..3 contacts, random and degenerate on purpose."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        contacts, com, _, _, rho = (_random_stance if i % 3 else _structured_stance)(rng)
        out.append((contacts, com, rho))
    return out


def _same(a, b):
    return a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b))


# ------------------------------------------------------------------ contact modes: arrays = floats, bit for bit

def test_strong_margins_are_the_floats_of_one_call_each():
    stances = _stances(101)
    assert {len(c) for c, _, _ in stances} == {1, 2, 3}
    batch = strong_margins(stances, WRENCHES)
    for (contacts, com, rho), row in zip(stances, batch):
        for wrench, got in zip(WRENCHES, row):
            one = strong_margin(contacts, com, wrench, rho)
            assert got.mode == one.mode and _same(got.margin, one.margin) and _same(got.degenerate, one.degenerate)
            assert all(_same(x, y) for x, y in zip(got.acceleration, one.acceleration))


def test_mode_exclusions_of_are_the_floats_of_one_call_each():
    stances = _stances(102)
    for (contacts, com, rho), row in zip(stances, mode_exclusions_of(stances, WRENCHES)):
        for wrench, got in zip(WRENCHES, row):
            assert all(_same(x, y) for x, y in zip(got, mode_exclusions(contacts, com, wrench, rho)))


def test_strong_decisions_match_the_lp_route():
    stances = _stances(103, count=60)
    outcomes = set()
    for (contacts, com, rho), row in zip(stances, strong_decisions(stances, WRENCHES)):
        for wrench, (margin, strong) in zip(WRENCHES, row):
            assert margin == strong_margin(contacts, com, wrench, rho)
            assert strong == strongly_balanced(contacts, com, wrench, rho)
            # the weak half of the answer by the LP itself
            assert not strong or equilibrium_multipliers(contacts, com, wrench) is not None
            outcomes.add(strong)
    assert outcomes == {True, False}


# ------------------------------------------------------------------ weak equilibrium: closed form = LP

def test_in_equilibrium_matches_the_lp_also_at_the_strip_sides(monkeypatch):
    rng = np.random.default_rng(104)
    asked = []
    original = equilibrium.equilibrium_multipliers
    monkeypatch.setattr(equilibrium, "equilibrium_multipliers", lambda *a: asked.append(a) or original(*a))
    kinds = set()
    for contacts, com, _ in _stances(105, count=150):
        wrench = WRENCHES[int(rng.integers(len(WRENCHES)))]
        strip = feasible_region(contacts, wrench)
        points = [np.array(com)]
        if not strip.is_empty and strip.is_bounded and strip.width > 1e-6:
            lo, hi = strip.interval()
            normal = np.array(strip.normal)
            base = np.array(com) - (np.array(com) @ normal) * normal
            # just inside and just outside both sides, and within the LP's band of one side
            points += [base + (side + offset) * normal for side in (lo, hi) for offset in (-1e-4, 1e-4, -1e-7, 1e-7)]
            points.append(base + (lo + 1e-9) * normal)
        for point in points:
            expected = original(contacts, tuple(point), wrench) is not None
            assert in_equilibrium(contacts, tuple(point), wrench) == expected, (contacts, point, wrench)
            kinds.add(expected)
    assert kinds == {True, False} and asked      # both answers occur, and the band was handed to the LP


# ------------------------------------------------------------------ internal force: enumeration = HiGHS

def _random_contact(rng):
    angle = rng.uniform(-0.6 * math.pi, 0.6 * math.pi)
    return Contact(rng.uniform(-1.0, 1.0, 2), (math.sin(angle), math.cos(angle)), rng.uniform(0.1, 1.2))


def test_projection_enumeration_matches_highs():
    rng = np.random.default_rng(106)
    compared = 0
    for _ in range(300):
        contacts = [_random_contact(rng) for _ in range(int(rng.integers(2, 4)))]
        com = rng.uniform(-1.0, 1.0, 2)
        size, G, A, U, sigma, Vt, rank = internal_force._grasps([(contacts, com)])
        wrench = Wrench.from_box_point(*rng.uniform(-0.3, 0.3, 2))
        b = -np.array([[wrench.force[0], wrench.force[1], wrench.torque / size[0]]])
        f_star, solvable = internal_force._minimum_norm(G, U, sigma, Vt, rank, b)
        slack = A[0] @ f_star[0]
        if not solvable[0] or slack.min() >= 0.0:
            continue
        B = A[0] @ Vt[0, int(rank[0]):].T
        z, found = internal_force._projections(B[None], -slack[None])
        highs = internal_force._highs_projection(B, -slack)
        assert found[0] == (highs is not None)
        if highs is None:
            continue
        compared += 1
        assert np.min(B @ z[0] + slack) >= -1e-12                      # feasible
        # the exact minimum: never longer than HiGHS's optimum, and equal to its tolerance
        assert np.linalg.norm(z[0]) <= np.linalg.norm(highs) + 1e-12
        assert np.linalg.norm(z[0]) == pytest.approx(np.linalg.norm(highs), rel=1e-7, abs=1e-12)
    assert compared >= 40


def test_required_internal_forces_are_one_call_each():
    rng = np.random.default_rng(107)
    stances = [([_random_contact(rng) for _ in range(int(rng.integers(1, 4)))], rng.uniform(-1.0, 1.0, 2))
               for _ in range(150)]
    kinds = set()
    for (contacts, com), row in zip(stances, required_internal_forces(stances, WRENCHES, weight=4.0)):
        for wrench, got in zip(WRENCHES, row):
            one = required_internal_force(contacts, com, wrench, weight=4.0)
            assert (got is None) == (one is None)
            if one is not None:
                assert got == pytest.approx(one, rel=1e-12, abs=1e-14)
                kinds.add("zero" if one == 0 else "positive")
            else:
                kinds.add("none")
    assert kinds == {"none", "zero", "positive"}


# ------------------------------------------------------------------ strips: one block LP = one LP each

def test_feasible_regions_match_one_lp_each():
    problems = [(contacts, WRENCHES[i % len(WRENCHES)]) for i, (contacts, _, _) in enumerate(_stances(108, 80))]
    feasible = [(c, w) for c, w in problems if not feasible_region(c, w).is_empty and feasible_region(c, w).is_bounded]
    for batch in (feasible, problems):      # all optimal: one HiGHS call; with empty or unbounded ones: each alone
        for (contacts, wrench), got in zip(batch, feasible_regions(batch)):
            one = feasible_region(contacts, wrench)
            assert got.is_empty == one.is_empty
            for a, b in ((got.tau_min, one.tau_min), (got.tau_max, one.tau_max)):
                assert a == b or abs(a - b) <= 1e-9 * (1.0 + abs(b))
    assert len(feasible) >= 30 and len(feasible) < len(problems)
    assert feasible_regions([]) == []


# ------------------------------------------------------------------ sweeps: near segments = whole terrain

def _whole_terrain_leg_sweep(terrain, b0, b1, p0, p1):
    """`leg_sweep`'s computation on every segment of the terrain (no culling)."""
    g = sweep._geometry(terrain)
    b0, b1, p0, p1 = (np.asarray(v, dtype=float) for v in (b0, b1, p0, p1))
    return sweep._worst_crossing(g, terrain, b0, b1 - b0, p0, p1 - p0, sweep.PAD_TOLERANCE)


def test_leg_sweeps_match_the_whole_terrain():
    rng = np.random.default_rng(109)
    motions, terrains = [], []
    for case in range(160):
        terrain = random_terrain(rng)
        if case % 2 == 0:                 # a loaded pad on its foothold
            k = int(rng.integers(terrain.segment_count))
            p0 = p1 = np.array(terrain.point(k, rng.uniform(0.05, terrain.length(k) - 0.05)))
        else:
            p0 = random_point(rng, terrain, above=0.0)
            p1 = clipped(terrain, p0 + rng.uniform(-0.8, 0.8, 2))
        b0 = clipped(terrain, p0 + rng.uniform([-1.2, -0.6], [1.2, 1.0]))
        b1 = clipped(terrain, b0 + rng.uniform(-0.8, 0.8, 2))
        motions.append((b0, b1, p0, p1))
        terrains.append(terrain)
    crossing = 0
    for terrain, motion in zip(terrains, motions):
        batch = sweep.leg_sweeps(terrain, [motion, motion])
        whole = _whole_terrain_leg_sweep(terrain, *motion)
        assert batch[0] == batch[1] == sweep.leg_sweep(terrain, *motion) == whole, motion
        crossing += whole.crosses
    assert 20 <= crossing <= len(motions) - 20


def test_path_clearances_match_one_call_each():
    rng = np.random.default_rng(110)
    kinds = set()
    for _ in range(60):
        terrain = random_terrain(rng)
        paths = []
        for _ in range(6):
            start = random_point(rng, terrain)
            end = clipped(terrain, start + rng.uniform(-1.0, 1.0, 2))
            paths.append((start, end, *rng.uniform(0.0, 0.3, 2)))
        k = int(rng.integers(terrain.segment_count))     # a pad leaving its foothold along the normal
        foot = np.array(terrain.point(k, 0.5 * terrain.length(k)))
        paths.append((foot, foot + 0.3 * np.array(terrain.normal(k)), 0.0, 0.1))
        for path, got in zip(paths, sweep.path_clearances(terrain, paths)):
            assert got == sweep.path_clearance(terrain, *path)
            kinds.add(got.slack > 0)
    assert kinds == {True, False}


def test_nearest_sample_time_is_the_first_argmin():
    from planner.verify.timing import _nearest

    rng = np.random.default_rng(111)
    for _ in range(2000):
        times = np.unique(np.round(rng.uniform(0.0, 10.0, int(rng.integers(1, 20))), 1))     # increasing
        t = float(rng.choice([rng.uniform(-1.0, 11.0), *times, *(times + 0.05), *(times - 0.05)]))
        assert _nearest(times, t) == int(np.argmin(np.abs(times - t))), (times, t)


def test_samples_by_phase_are_the_scans_of_each_phase():
    from planner.verify.timing import _by_phase

    rng = np.random.default_rng(112)
    for _ in range(300):
        phases = rng.integers(0, 7, int(rng.integers(0, 60)))
        expected = [(p, np.flatnonzero(phases == p)) for p in sorted(set(phases.tolist()))]
        got = _by_phase(phases)
        assert [p for p, _ in got] == [p for p, _ in expected]
        assert all(np.array_equal(a, b) for (_, a), (_, b) in zip(got, expected))
