"""Strong equilibrium (Pang & Trinkle): hand cases, first-principles checks, an independent enumeration.

The independent route (`_enumerated_modes`) writes each mode in a different
parametrisation (split accelerations a = a+ - a-, cone-edge multipliers for
sticking, slack variables for the allowed contact accelerations, SI units, no
scaling) as {A x = b, x >= 0} and decides "some solution has a != 0" by brute
force over every basis with numpy: the polyhedron is the hull of its vertices
plus the cone of its extreme rays, so a non-zero acceleration exists iff some
vertex or extreme ray has one. No LP solver, no code of the module.
"""

import itertools
import math

import numpy as np
import pytest

from models import Contact, ModelInputError, Wrench
from models.strong_equilibrium import MODES, strong_equilibrium

G = 9.81
TOL = 1e-9


def _perp(v):
    return np.array([-v[1], v[0]])


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


# ------------------------------------------------------- first principles

def _check_mode_motion(contacts, com, wrench, mass, inertia, motion):
    """Every condition of the reported mode, from scratch, to 1e-9 (relative to M g and g)."""
    weight = mass * G
    a = np.array(motion.acceleration)
    rho = math.sqrt(inertia / mass)
    assert np.max(np.abs(a * np.array([1.0, 1.0, rho]))) > 1e-8 * G, "the example motion must be non-zero"
    force = weight * np.array(wrench.force)
    torque = weight * wrench.torque
    for contact, kind, (fn, ft) in zip(contacts, motion.mode, motion.forces):
        n = np.array(contact.normal)
        t = _perp(n)
        r = np.array(contact.point) - np.array(com)
        acc = a[:2] + a[2] * _perp(r)
        cn, ct = acc @ n, acc @ t
        f = fn * n + ft * t
        force = force + f
        torque = torque + _cross(r, f)
        assert kind in MODES
        if kind == "separate":
            assert abs(fn) <= TOL * weight and abs(ft) <= TOL * weight
            assert cn >= -TOL * G
        else:
            assert abs(cn) <= TOL * G
            assert fn >= -TOL * weight
            if kind == "stick":
                assert abs(ct) <= TOL * G
                assert abs(ft) <= contact.mu * fn + TOL * weight
            elif kind == "slide+":
                assert ct >= -TOL * G
                assert abs(ft + contact.mu * fn) <= TOL * weight
            else:
                assert ct <= TOL * G
                assert abs(ft - contact.mu * fn) <= TOL * weight
    # Newton-Euler: M a_lin = sum f + f_ext, I alpha = sum r x f + tau_ext.
    assert np.all(np.abs(mass * a[:2] - force) <= TOL * weight)
    assert abs(inertia * a[2] - torque) <= TOL * weight * rho


# ------------------------------------------------- independent enumeration

def _mode_system(contacts, com, wrench, mass, inertia, mode):
    """{A x = b, x >= 0} of one mode; x = (a+, a-, per-contact variables). Returns A, b."""
    cols = 6 + sum(1 if kind == "separate" else 2 for kind in mode)
    rows = []
    b = []
    newton = np.zeros((3, cols))
    newton[0, 0], newton[1, 1], newton[2, 2] = mass, mass, inertia
    newton[0, 3], newton[1, 4], newton[2, 5] = -mass, -mass, -inertia
    b_newton = mass * G * np.array([wrench.force[0], wrench.force[1], wrench.torque])
    col = 6
    for contact, kind in zip(contacts, mode):
        n = np.array(contact.normal)
        t = _perp(n)
        r = np.array(contact.point) - np.array(com)
        # contact acceleration (normal, tangential) = J a, a = a+ - a-
        jn = np.array([n[0], n[1], _cross(r, n)])
        jt = np.array([t[0], t[1], _cross(r, t)])
        row_n = np.concatenate([jn, -jn, np.zeros(cols - 6)])
        row_t = np.concatenate([jt, -jt, np.zeros(cols - 6)])
        if kind == "separate":
            row_n[col] = -1.0                   # c_n = s >= 0, no force
            rows.append(row_n), b.append(0.0)
            col += 1
            continue
        if kind == "stick":
            edges = (n + contact.mu * t, n - contact.mu * t)
            for j, e in enumerate(edges):
                newton[0:2, col + j] = -e
                newton[2, col + j] = -_cross(r, e)
            rows.append(row_n), b.append(0.0)
            rows.append(row_t), b.append(0.0)
        else:
            sign = 1.0 if kind == "slide+" else -1.0
            f = n - sign * contact.mu * t           # per unit normal force
            newton[0:2, col] = -f
            newton[2, col] = -_cross(r, f)
            row_t[col + 1] = -sign              # c_t = sign * s, s >= 0
            rows.append(row_n), b.append(0.0)
            rows.append(row_t), b.append(0.0)
        col += 2
    A = np.vstack([newton] + [np.array(rows).reshape(-1, cols)])
    return A, np.concatenate([b_newton, np.array(b)])


def _admits_motion(A, b, mass, inertia, tol=1e-7):
    """Whether {A x = b, x >= 0} has a point with a = x[:3] - x[3:6] != 0 (vertices and extreme rays)."""
    U, S, Vt = np.linalg.svd(A)
    rank = int(np.sum(S > 1e-10 * S[0]))
    Ar = U[:, :rank].T @ A
    br = U[:, :rank].T @ b
    if np.linalg.norm(U[:, rank:].T @ b) > 1e-9 * (1.0 + np.linalg.norm(b)):
        return False                            # inconsistent equalities
    n = A.shape[1]
    scale = np.array([1.0, 1.0, math.sqrt(inertia / mass)])
    combos = np.array(list(itertools.combinations(range(n), rank)))
    B = np.transpose(Ar[:, combos], (1, 0, 2))       # (N, rank, rank)
    det = np.linalg.det(B)
    keep = np.abs(det) > 1e-9 * np.prod(np.linalg.norm(B, axis=1), axis=1)
    combos, B = combos[keep], B[keep]
    if len(B) == 0:
        return False
    inv = np.linalg.inv(B)
    xb = inv @ br
    feasible = np.all(xb >= -1e-9 * (1.0 + np.abs(xb).max(axis=1, keepdims=True)), axis=1)
    if not np.any(feasible):
        return False
    motion_scale = G

    def motion(x):
        return np.max(np.abs((x[:3] - x[3:6]) * scale))

    for basis, values in zip(combos[feasible], xb[feasible]):
        x = np.zeros(n)
        x[basis] = values
        if motion(x) > tol * motion_scale:
            return True
    # Extreme rays of {x >= 0 : A x = 0}: a basis plus one entering column with d >= 0.
    for basis, Binv in zip(combos, inv):
        for j in set(range(n)) - set(basis):
            d = np.zeros(n)
            d[j] = 1.0
            d[basis] = -Binv @ Ar[:, j]
            if np.all(d >= -1e-9 * np.abs(d).max()) and motion(d) > tol * np.abs(d).max():
                return True
    return False


def _enumerated_modes(contacts, com, wrench, mass, inertia):
    return {mode for mode in itertools.product(MODES, repeat=len(contacts))
            if _admits_motion(*_mode_system(contacts, com, wrench, mass, inertia, mode), mass, inertia)}


def _weak_enumerated(contacts, com, wrench):
    """Static forces exist: the all-stick system with a = 0 (a+ = a- = 0 columns dropped) is feasible."""
    A, b = _mode_system(contacts, com, wrench, 1.0, 1.0, ("stick",) * len(contacts))
    A = A[:3, 6:]                                # Newton-Euler rows on the edge multipliers
    b = b[:3]
    for size in range(1, min(3, A.shape[1]) + 1):
        for basis in itertools.combinations(range(A.shape[1]), size):
            x, *_ = np.linalg.lstsq(A[:, basis], b, rcond=None)
            if np.all(x >= -1e-10) and np.linalg.norm(A[:, basis] @ x - b) <= 1e-9 * (1 + np.linalg.norm(b)):
                return True
    return False


# ------------------------------------------------------------- hand cases

FLOOR = [Contact((-1.0, 0.0), (0.0, 1.0), 0.5), Contact((1.0, 0.0), (0.0, 1.0), 0.5)]


def _wall(point, angle_deg, mu, side):
    """A contact on a wall whose inward normal makes angle_deg with the horizontal (+ up)."""
    a = math.radians(angle_deg)
    return Contact(point, (side * math.cos(a), math.sin(a)), mu)


def test_block_on_floor_com_between_is_strong():
    result = strong_equilibrium(FLOOR, (0.2, 1.0), mass=3.0, radius_of_gyration=0.7)
    assert result.weak and result.strong and result.modes == ()
    fn = [f[0] for f in result.static_forces]
    assert sum(fn) == pytest.approx(3.0 * G) and min(fn) > 0


def test_block_on_floor_com_outside_tips():
    result = strong_equilibrium(FLOOR, (1.5, 1.0), mass=3.0, radius_of_gyration=0.7)
    assert not result.weak and not result.strong and result.static_forces is None
    assert ("separate", "stick") in result.mode_names            # tips about the right contact
    tip = result.modes[result.mode_names.index(("separate", "stick"))]
    assert tip.acceleration[2] < 0                               # clockwise
    _check_mode_motion(FLOOR, (1.5, 1.0), Wrench(), 3.0, 3.0 * 0.49, tip)


def test_slot_widening_downward_weak_but_falls():
    # Steep walls whose normals point 10 degrees below horizontal: friction (mu = 1) holds the
    # body only by squeezing, yet free fall separates from both walls: weak, not strong.
    slot = [_wall((-1.0, 0.0), -10.0, 1.0, +1), _wall((1.0, 0.0), -10.0, 1.0, -1)]
    result = strong_equilibrium(slot, (0.0, 0.0))
    assert result.weak and not result.strong
    assert ("separate", "separate") in result.mode_names
    fall = result.modes[result.mode_names.index(("separate", "separate"))]
    assert np.allclose(fall.acceleration, (0.0, -G, 0.0), atol=1e-9)
    assert min(f[0] for f in result.static_forces) > 0.5 * G    # static forces need squeezing


def test_v_wedge_weak_but_slides_out():
    # A V narrowing downward, steep walls (normals 10 degrees above horizontal), mu = 1, contacts
    # at different heights: static forces exist only with internal squeezing, and the body can
    # also slide down both walls while rotating (the wedging ambiguity of Trinkle et al. 1997).
    wedge = [_wall((-1.0, 0.0), 10.0, 1.0, +1), _wall((1.0, 0.6), 10.0, 1.0, -1)]
    com = (0.0, 1.0)
    result = strong_equilibrium(wedge, com, mass=2.0, radius_of_gyration=0.8)
    assert result.weak and not result.strong
    assert ("slide-", "slide+") in result.mode_names
    for motion in result.modes:
        _check_mode_motion(wedge, com, Wrench(), 2.0, 2.0 * 0.64, motion)
    assert set(result.mode_names) == _enumerated_modes(wedge, com, Wrench(), 2.0, 2.0 * 0.64)
    # The same V with equal contact heights and the COM low is strong.
    level = [_wall((-1.0, 0.0), 10.0, 1.0, +1), _wall((1.0, 0.0), 10.0, 1.0, -1)]
    assert strong_equilibrium(level, (0.0, 0.5)).strong


def test_single_contact():
    # Decision: a single contact is strong exactly when the wrench line passes through it (a
    # balanced pivot, within motion_tol) inside the cone; any offset rolls about the pad.
    pad = [Contact((0.0, 0.0), (0.0, 1.0), 0.5)]
    assert strong_equilibrium(pad, (0.0, 1.0)).strong
    tilted = Wrench.from_box_point(0.3, 0.0)                 # line through the pad, inside the cone
    assert strong_equilibrium(pad, (-0.3 * 2.0, 2.0), tilted).strong
    too_steep = Wrench.from_box_point(0.7, 0.0)              # through the pad, outside the cone
    result = strong_equilibrium(pad, (-0.7 * 2.0, 2.0), too_steep)
    assert not result.weak and not result.strong and result.modes
    off = strong_equilibrium(pad, (0.1, 1.0), radius_of_gyration=0.5)
    assert not off.weak and not off.strong
    assert ("stick",) in off.mode_names                          # rolls about the sticking pad
    roll = off.modes[off.mode_names.index(("stick",))]
    assert roll.acceleration[2] < 0                              # COM right of the pad: clockwise
    _check_mode_motion(pad, (0.1, 1.0), Wrench(), 1.0, 0.25, roll)
    # A torque exactly balancing the offset puts the wrench line through the pad again.
    assert strong_equilibrium(pad, (0.1, 1.0), Wrench.from_box_point(0.0, 0.1)).strong


def test_frictionless_slope_slides_with_the_exact_acceleration():
    # Non-homogeneous: one solution, sliding at g sin(theta) < any fixed normalisation bound.
    theta = math.radians(3.0)
    n = (-math.sin(theta), math.cos(theta))
    t = (-n[1], n[0])                       # Contact.tangent: (-cos, -sin), downhill
    slope = [Contact((-math.cos(theta), -math.sin(theta)), n, 0.0), Contact((math.cos(theta), math.sin(theta)), n, 0.0)]
    com = (0.5 * n[0], 0.5 * n[1])
    result = strong_equilibrium(slope, com, mass=2.0)
    assert not result.weak
    sliding = [m for m in result.modes if m.mode == ("slide+", "slide+")]
    assert sliding
    acc = np.array(sliding[0].acceleration)
    assert acc[:2] @ np.array(t) == pytest.approx(G * math.sin(theta), abs=1e-9)
    assert acc[2] == pytest.approx(0.0, abs=1e-9)


# ---------------------------------------------------------- random stances

def _random_stance(rng):
    k = int(rng.integers(1, 4))
    contacts = []
    for _ in range(k):
        angle = rng.uniform(-0.3, math.pi + 0.3)
        contacts.append(Contact(tuple(rng.uniform(-1.0, 1.0, 2)), (math.cos(angle), math.sin(angle)),
                                float(rng.choice([0.0, rng.uniform(0.1, 1.5)], p=[0.15, 0.85]))))
    com = tuple(rng.uniform(-1.0, 1.0, 2) + np.array([0.0, 0.8]))
    if rng.random() < 0.3:
        wrench = Wrench()
    else:
        wrench = Wrench.from_box_point(rng.uniform(-0.6, 0.6), rng.uniform(-0.4, 0.4))
    return contacts, com, wrench, float(rng.uniform(0.5, 3.0)), float(rng.uniform(0.2, 1.2))


def _outcomes_against_enumeration(stance, seed, count=60):
    """Check ``count`` seeded stances of the factory ``stance`` against the brute-force enumeration; returns the
    outcome (weak, strong) of each."""
    rng = np.random.default_rng(seed)
    outcomes = []
    for _ in range(count):
        contacts, com, wrench, mass, rho = stance(rng)
        inertia = mass * rho * rho
        result = strong_equilibrium(contacts, com, wrench, mass=mass, inertia=inertia)
        # (2) every reported mode satisfies its conditions, from first principles
        for motion in result.modes:
            _check_mode_motion(contacts, com, wrench, mass, inertia, motion)
        # (1) the mode sets agree with the brute-force enumeration, so strong => no motion at all
        expected = _enumerated_modes(contacts, com, wrench, mass, inertia)
        assert set(result.mode_names) == expected, (contacts, com, wrench, mass, rho)
        assert result.weak == _weak_enumerated(contacts, com, wrench)
        if result.strong:
            assert not expected and result.weak
        outcomes.append((result.weak, result.strong))
    return outcomes


def test_random_stances_match_independent_enumeration():
    outcomes = _outcomes_against_enumeration(_random_stance, 20261215)
    counts = {kind: outcomes.count(kind) for kind in ((True, True), (True, False), (False, False))}
    assert all(v >= 3 for v in counts.values()), counts     # the sample exercises every outcome


def test_hand_cases_match_enumeration():
    cases = [(FLOOR, (0.2, 1.0)), (FLOOR, (1.5, 1.0)),
             ([_wall((-1.0, 0.0), -10.0, 1.0, +1), _wall((1.0, 0.0), -10.0, 1.0, -1)], (0.0, 0.0)),
             ([Contact((0.0, 0.0), (0.0, 1.0), 0.5)], (0.1, 1.0))]
    for contacts, com in cases:
        result = strong_equilibrium(contacts, com, radius_of_gyration=0.6)
        assert set(result.mode_names) == _enumerated_modes(contacts, com, Wrench(), 1.0, 0.36)


def test_bad_inputs():
    with pytest.raises(ModelInputError):
        strong_equilibrium(FLOOR, (0.0, 1.0), mass=0.0)
    with pytest.raises(ModelInputError):
        strong_equilibrium(FLOOR, (0.0, 1.0), inertia=1.0, radius_of_gyration=1.0)
    with pytest.raises(ModelInputError):
        strong_equilibrium(FLOOR, (0.0, 1.0), inertia=-1.0)
    with pytest.raises(ModelInputError):
        strong_equilibrium(FLOOR * 2, (0.0, 1.0))
    with pytest.raises(ModelInputError):
        strong_equilibrium(FLOOR, (math.nan, 1.0))
    with pytest.raises(ModelInputError):
        strong_equilibrium([Contact((0.0, 1.0), (0.0, 1.0), 0.5)], (0.0, 1.0))   # no default rho
    with pytest.raises(ModelInputError):
        strong_equilibrium(FLOOR, (0.0, 1.0), wrench=(0.0, -1.0))


def _structured_stance(rng):
    """Degenerate structure on purpose: contacts on one flat floor, or on two walls of one slot / V."""
    k = int(rng.integers(1, 4))
    if rng.random() < 0.5:
        contacts = [Contact((float(x), 0.0), (0.0, 1.0), float(rng.uniform(0.0, 1.0))) for x in rng.uniform(-1, 1, k)]
    else:
        angle, mu = math.degrees(rng.uniform(-0.4, 0.4)), float(rng.uniform(0.2, 2.0))
        contacts = [_wall((float(side), float(rng.uniform(-0.5, 0.5))), angle, mu, -side)
                    for side in rng.choice([-1, 1], k)]
    com = tuple(rng.uniform(-1.2, 1.2, 2) + np.array([0.0, 0.6]))
    wrench = Wrench() if rng.random() < 0.5 else Wrench.from_box_point(rng.uniform(-0.5, 0.5), rng.uniform(-0.3, 0.3))
    return contacts, com, wrench, 1.5, float(rng.uniform(0.2, 1.0))


def test_structured_stances_match_independent_enumeration():
    assert set(_outcomes_against_enumeration(_structured_stance, 7)) == {(True, True), (True, False), (False, False)}


def test_three_floor_contacts_indeterminate_loads_slide():
    # Statically indeterminate normal loads: the static solution leans on the high-friction pad,
    # but loading only the two slippery pads is consistent too, and then the body slides.
    floor = [Contact((-0.5, 0.0), (0.0, 1.0), 0.05), Contact((0.0, 0.0), (0.0, 1.0), 0.05),
             Contact((0.5, 0.0), (0.0, 1.0), 1.0)]
    com = (-0.25, 0.5)
    push = Wrench.from_box_point(0.1, 0.0)
    result = strong_equilibrium(floor, com, push, mass=2.0, radius_of_gyration=0.5)
    assert result.weak and not result.strong
    assert ("slide-", "slide-", "separate") in result.mode_names
    for motion in result.modes:
        _check_mode_motion(floor, com, push, 2.0, 0.5, motion)
