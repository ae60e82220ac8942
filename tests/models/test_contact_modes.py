"""Closed-form contact modes (`models.contact_modes`) against the LP enumeration and first principles.

Three independent routes: `models.strong_equilibrium` (4^k mode LPs) decides which modes move;
numpy rebuilds each consistent mode's contact forces from Newton-Euler (scaled units: identity
mass matrix, ``a = w + sum J_i^T f_i``) with Jacobians written here from `Contact`; and a numpy
soft-min checks the CasADi twin. The seeded stances come from `tests.models.test_strong_equilibrium`.
"""

import math
from functools import lru_cache

import numpy as np
import pytest

from models import Contact, ModelInputError, Wrench
from models import contact_modes
from models.contact_modes import (SOFTMIN_SHARPNESS, mode_candidates, mode_count, strong_mode_function,
                                  strong_margin, strongly_balanced)
from models.strong_equilibrium import strong_equilibrium
from tests.models.test_strong_equilibrium import FLOOR, _random_stance, _structured_stance, _wall

TOL = 1e-9


def _scaled(contacts, com, wrench, rho):
    """(normals, arms, mus, wrench) in the scaled units of `mode_candidates`."""
    arms = [((c.point[0] - com[0]) / rho, (c.point[1] - com[1]) / rho) for c in contacts]
    return ([c.normal for c in contacts], arms, [c.mu for c in contacts],
            (wrench.force[0], wrench.force[1], wrench.torque / rho))


def _rows(contact, com, rho):
    """Scaled Jacobian rows (Jn, Jt): contact acceleration / g along (normal, tangent) of a = (a, alpha rho) / g."""
    r = (np.array(contact.point) - np.array(com)) / rho
    n, t = np.array(contact.normal), np.array(contact.tangent)
    return (np.array([n[0], n[1], r[0] * n[1] - r[1] * n[0]]), np.array([t[0], t[1], r[0] * t[1] - r[1] * t[0]]))


def _closed(sm):
    return sm.degenerate > 1e-6 and abs(sm.margin) > 1e-7


@lru_cache(maxsize=None)
def _sample():
    """240 seeded stances (random and structured), each with its closed form and LP reference (computed once)."""
    out = []
    for factory, seed, count in ((_random_stance, 20270101, 160), (_structured_stance, 20270102, 80)):
        rng = np.random.default_rng(seed)
        for _ in range(count):
            contacts, com, wrench, _, rho = factory(rng)
            out.append((contacts, com, wrench, rho, strong_margin(contacts, com, wrench, rho),
                        mode_candidates(*_scaled(contacts, com, wrench, rho)),
                        strong_equilibrium(contacts, com, wrench, radius_of_gyration=rho)))
    return out


def _moving(candidates):
    return {c.mode for c in candidates if min(c.conditions) >= 0 and max(map(abs, c.acceleration)) > 1e-7}


# --------------------------------------------------------- (1) against the LP enumeration

def test_moving_modes_match_lp_enumeration():
    closed = 0
    for contacts, com, wrench, rho, sm, candidates, ref in _sample():
        assert len(candidates) == mode_count(len(contacts))
        if not _closed(sm):
            continue
        closed += 1
        assert _moving(candidates) == set(ref.mode_names), (contacts, com, wrench, rho)
        # a unique solution: the LP's example motion is the closed form's, and strong_margin reports it in SI
        for motion in ref.modes:
            c = next(c for c in candidates if c.mode == motion.mode)
            a = np.array(c.acceleration) * 9.81 * np.array([1.0, 1.0, 1.0 / rho])
            assert np.allclose(motion.acceleration, a, rtol=1e-6, atol=1e-6), motion
            if motion.mode == sm.mode:
                assert np.allclose(sm.acceleration, motion.acceleration, rtol=1e-6, atol=1e-6)
        worst = min(candidates, key=lambda c: -min(c.conditions))
        assert sm.mode == worst.mode and sm.margin == pytest.approx(-min(worst.conditions))
        assert (sm.margin < 0) == bool(ref.modes)
    assert closed >= 200


def test_strongly_balanced_matches_lp_reference(monkeypatch):
    calls = []

    def counting(*args, **kwargs):
        calls.append(args)
        return strong_equilibrium(*args, **kwargs)

    monkeypatch.setattr(contact_modes, "strong_equilibrium", counting)
    outcomes, fallbacks = set(), 0
    for contacts, com, wrench, rho, sm, _, ref in _sample():
        before = len(calls)
        assert strongly_balanced(contacts, com, wrench, rho) == ref.strong, (contacts, com, wrench, rho, sm)
        assert len(calls) - before == (0 if _closed(sm) else 1)      # the LPs decide exactly the unclear cases
        fallbacks += not _closed(sm)
        outcomes.add((ref.weak, ref.strong))
    assert outcomes == {(True, True), (True, False), (False, False)} and fallbacks >= 5, (outcomes, fallbacks)


# --------------------------------------------------------- (2) first principles

def _check_mode(contacts, com, wrench, rho, candidate):
    """The mode's kinematics hold for its acceleration, and Newton-Euler gives admissible contact forces."""
    a = np.array(candidate.acceleration)
    w = np.array([wrench.force[0], wrench.force[1], wrench.torque / rho])
    tol = TOL * (1.0 + np.abs(a).max() + np.abs(w).max())
    columns, kinds = [], []
    for contact, kind in zip(contacts, candidate.mode):
        jn, jt = _rows(contact, com, rho)
        if kind == "separate":
            assert jn @ a >= -tol
            continue
        assert abs(jn @ a) <= tol
        if kind == "stick":
            assert abs(jt @ a) <= tol
            columns += [jn, jt]
        else:
            s = 1.0 if kind == "slide+" else -1.0
            assert s * (jt @ a) >= -tol
            columns.append(jn - s * contact.mu * jt)       # friction opposes the sliding: f_t = -s mu f_n
        kinds.append((kind, contact.mu))
    if not columns:
        assert np.allclose(a, w, atol=tol)
        return
    B = np.array(columns).T
    f, *_ = np.linalg.lstsq(B, a - w, rcond=None)
    assert np.abs(B @ f - (a - w)).max() <= 1e-7 * (1.0 + np.abs(a).max() + np.abs(w).max())
    col = 0
    for kind, mu in kinds:
        assert f[col] >= -1e-7
        if kind == "stick":
            assert abs(f[col + 1]) <= mu * f[col] + 1e-7
            col += 1
        col += 1


def test_consistent_modes_obey_newton_euler_and_their_kinematics():
    checked = 0
    for contacts, com, wrench, rho, sm, candidates, _ in _sample():
        for c in candidates:
            if min(c.conditions) >= 0 and c.denominator != 0:
                _check_mode(contacts, com, wrench, rho, c)
                checked += 1
    assert checked >= 150


# --------------------------------------------------------- (3) the CasADi twin

def _bounds(contacts, com, wrench, rho):
    k = len(contacts)
    args = (np.array([c.point for c in contacts]).T, np.array([c.normal for c in contacts]).T,
            np.array([[c.mu for c in contacts]]), np.array(com), rho * rho,
            np.array([wrench.force[0], wrench.force[1], wrench.torque]))
    return np.array([float(strong_mode_function(k, m)(*args)) for m in range(mode_count(k))])


def test_casadi_twin_is_a_soft_min_upper_bound():
    excluded = 0
    for contacts, com, wrench, rho, sm, candidates, ref in _sample():
        bounds = _bounds(contacts, com, wrench, rho)
        assert bounds.shape == (mode_count(len(contacts)),)
        for bound, c in zip(bounds, candidates):
            cond = np.array(c.conditions, dtype=float)
            low, scale = cond.min(), 1.0 + np.abs(cond).max()
            weights = np.exp(-SOFTMIN_SHARPNESS * (cond - low))
            assert bound == pytest.approx(weights @ cond / weights.sum(), abs=1e-9 * scale)
            # max of x exp(-beta x) is 1 / (beta e): the bound overshoots the min by at most that per condition
            assert low - 1e-12 * scale <= bound <= low + (len(cond) - 1) / (SOFTMIN_SHARPNESS * math.e) + 1e-12 * scale
            gaps = np.sort(cond)[1:] - low if len(cond) > 1 else np.array([np.inf])
            # the other conditions weigh at most exp(-beta gap) each against the smallest one
            assert bound - low <= (len(cond) - 1) * np.ptp(cond) * math.exp(-SOFTMIN_SHARPNESS * gaps.min()) + 1e-12
            if bound < 0 and _closed(sm):
                assert c.mode not in ref.mode_names
        if np.all(bounds <= -1e-3) and ref.weak:
            assert ref.strong, (contacts, com, wrench, rho)
            excluded += 1
    assert excluded >= 20


# --------------------------------------------------------- (4) hand cases

def _consistent(contacts, com, wrench, rho):
    return [c for c in mode_candidates(*_scaled(contacts, com, wrench, rho)) if min(c.conditions) >= 0]


def test_block_on_floor():
    between = strong_margin(FLOOR, (0.2, 1.0), Wrench(), 0.7)
    assert between.margin > 1e-3 and strongly_balanced(FLOOR, (0.2, 1.0), Wrench(), 0.7)
    outside = strong_margin(FLOOR, (1.5, 1.0), Wrench(), 0.7)
    assert outside.margin < -1e-3 and not strongly_balanced(FLOOR, (1.5, 1.0), Wrench(), 0.7)
    tip = {c.mode: c for c in _consistent(FLOOR, (1.5, 1.0), Wrench(), 0.7)}
    assert ("separate", "stick") in tip and tip[("separate", "stick")].acceleration[2] < 0   # clockwise about x = 1
    assert set(tip) == set(strong_equilibrium(FLOOR, (1.5, 1.0), radius_of_gyration=0.7).mode_names)


def test_frictionless_slope_slides_at_g_sin_theta():
    theta = math.radians(20.0)
    n = (-math.sin(theta), math.cos(theta))
    pad = [Contact((0.0, 0.0), n, 0.0)]
    com = (0.4 * n[0], 0.4 * n[1])                     # on the normal line: no rotation
    modes = _consistent(pad, com, Wrench(), 0.5)
    assert [c.mode for c in modes] == [("slide+",)]     # Contact.tangent points downhill
    a = np.array(modes[0].acceleration)
    assert a[:2] @ np.array(pad[0].tangent) == pytest.approx(math.sin(theta)) and a[2] == pytest.approx(0.0, abs=1e-12)
    assert strong_equilibrium(pad, com, radius_of_gyration=0.5).mode_names == (("slide+",),)
    assert not strongly_balanced(pad, com, Wrench(), 0.5)


def test_v_wedge_agrees_with_lp():
    # As in test_strong_equilibrium: contacts at different heights slide out while rotating; level ones hold.
    wedge = [_wall((-1.0, 0.0), 10.0, 1.0, +1), _wall((1.0, 0.6), 10.0, 1.0, -1)]
    sm = strong_margin(wedge, (0.0, 1.0), Wrench(), 0.8)
    ref = strong_equilibrium(wedge, (0.0, 1.0), radius_of_gyration=0.8)
    assert _closed(sm) and ref.weak and not ref.strong and ("slide-", "slide+") in ref.mode_names
    assert {c.mode for c in _consistent(wedge, (0.0, 1.0), Wrench(), 0.8)} == set(ref.mode_names)
    assert not strongly_balanced(wedge, (0.0, 1.0), Wrench(), 0.8)
    level = [_wall((-1.0, 0.0), 10.0, 1.0, +1), _wall((1.0, 0.0), 10.0, 1.0, -1)]
    assert strong_margin(level, (0.0, 0.5), Wrench(), 1.1).margin > 1e-3
    assert strongly_balanced(level, (0.0, 0.5), Wrench(), 1.1)
    assert strong_equilibrium(level, (0.0, 0.5), radius_of_gyration=1.1).strong


def test_single_pad_balanced_pivot_is_strong():
    # the pivot's unique solution is at rest (a = 0): static, not a motion (the LPs decide)
    pad = [Contact((0.0, 0.0), (0.0, 1.0), 0.5)]
    assert strong_equilibrium(pad, (0.0, 1.0), radius_of_gyration=0.5).strong
    assert strongly_balanced(pad, (0.0, 1.0), Wrench(), 0.5)


# --------------------------------------------------------- (5) bad inputs

@pytest.mark.parametrize("contacts, rho, wrench", [([], 0.5, Wrench()), (FLOOR * 2, 0.5, Wrench()),
                                                   (FLOOR, -1.0, Wrench()),     # rho = 0 is a point mass
                                                   (FLOOR, math.nan, Wrench()), (FLOOR, 0.5, (0.0, -1.0, 0.0))])
def test_bad_inputs(contacts, rho, wrench):
    with pytest.raises(ModelInputError):
        strong_margin(contacts, (0.0, 1.0), wrench, rho)
    with pytest.raises(ModelInputError):
        strongly_balanced(contacts, (0.0, 1.0), wrench, rho)
