"""Least internal force of a static stance: hand cases, a two-contact closed form, a KKT enumeration.

Independent routes (numpy only, no code of the module): cones as "between the two
edges" (two cross products), G built here, null(G) by hand for two contacts, and
for three contacts the exact projection of f* onto the polyhedron of static
solutions by enumerating active sets (the projection lies in the relative interior
of one face, so it is the projection onto that face's affine hull).
"""

import itertools
import math

import numpy as np
import pytest

from models import Contact, ModelInputError, Wrench
from models.internal_force import least_internal_forces, required_internal_force

TOL = 1e-7


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def _grasp(contacts, com):
    """3 x 2k G and the 2k x 2 blocks of cone rows: f_i in cone i iff rows_i @ f_i >= 0."""
    G = np.zeros((3, 2 * len(contacts)))
    cones = []
    for i, c in enumerate(contacts):
        r = np.array(c.point) - com
        G[:, 2 * i:2 * i + 2] = [[1, 0], [0, 1], [-r[1], r[0]]]
        ccw, cw = c.edges
        # cross(cw, f) >= 0 and cross(f, ccw) >= 0: f between the edges (mu > 0).
        cones.append(np.array([[-cw[1], cw[0]], [ccw[1], -ccw[0]]]))
    return G, cones


def _rows(contacts, cones):
    A = np.zeros((2 * len(contacts), 2 * len(contacts)))
    for i, rows in enumerate(cones):
        A[2 * i:2 * i + 2, 2 * i:2 * i + 2] = rows
    return A


def _check_forces(contacts, com, wrench, weight, forces):
    """The returned forces are static: cones and Newton-Euler, from first principles."""
    total, torque = weight * np.array(wrench.force), weight * wrench.torque
    for c, f in zip(contacts, forces):
        ccw, cw = c.edges
        assert _cross(cw, f) >= -TOL * weight and _cross(f, ccw) >= -TOL * weight
        total = total + f
        torque += _cross(np.array(c.point) - com, f)
    assert np.all(np.abs(total) <= TOL * weight) and abs(torque) <= TOL * weight


def _random_contact(rng):
    angle = rng.uniform(-0.6 * math.pi, 0.6 * math.pi)
    return Contact(rng.uniform(-1.0, 1.0, 2), (math.sin(angle), math.cos(angle)), rng.uniform(0.1, 1.2))


# ------------------------------------------------------------- hand cases

@pytest.mark.parametrize("mu, c, weight", [(0.5, 0.0, 1.0), (0.3, 0.4, 20.0), (1.5, -0.7, 3.0)])
def test_wedged_between_vertical_walls(mu, c, weight):
    # Walls x = -1, x = 1, contacts at height 0, COM (c, 0), no floor. Torque balance
    # gives f1_y = W (1 - c) / 2, f2_y = W (1 + c) / 2 and f* has no horizontal part;
    # the squeeze s (f1_x = s, f2_x = -s) needs s >= f_y / mu at both walls, and
    # |f - f*| = sqrt(2) s.
    contacts = [Contact((-1.0, 0.0), (1.0, 0.0), mu), Contact((1.0, 0.0), (-1.0, 0.0), mu)]
    expected = math.sqrt(2.0) * weight * (1.0 + abs(c)) / (2.0 * mu)
    assert required_internal_force(contacts, (c, 0.0), weight=weight) == pytest.approx(expected, rel=1e-8)
    forces = least_internal_forces(contacts, (c, 0.0), weight=weight)
    _check_forces(contacts, np.array([c, 0.0]), Wrench(), weight, forces)
    s = weight * (1.0 + abs(c)) / (2.0 * mu)
    assert np.allclose(forces, [(s, weight * (1 - c) / 2), (-s, weight * (1 + c) / 2)], atol=1e-8 * weight)


@pytest.mark.parametrize("mu", [0.2, 0.5, 1.0, 1.3])
def test_coincident_contacts_in_a_corner(mu):
    # Two contacts at one point (rank-2 G), normals at +-45 degrees, COM above. f* puts
    # (0, W/2) on each; the least squeeze v = (v_x, 0) (mirror symmetry) turns f_1 onto
    # the cone's edge at 45 + atan(mu) degrees: v_x = W/2 (1 - mu)/(1 + mu); |f - f*| = sqrt(2) v_x.
    s = 1.0 / math.sqrt(2.0)
    contacts = [Contact((0.0, 0.0), (s, s), mu), Contact((0.0, 0.0), (-s, s), mu)]
    expected = math.sqrt(2.0) * 0.5 * max(0.0, (1.0 - mu) / (1.0 + mu))
    assert required_internal_force(contacts, (0.0, 1.0)) == pytest.approx(expected, abs=1e-9)
    assert required_internal_force(contacts, (0.1, 1.0)) is None  # torque about the corner


def test_floor_needs_no_squeeze():
    contacts = [Contact((-1.0, 0.0), (0.0, 1.0), 0.3), Contact((1.0, 0.0), (0.0, 1.0), 0.3)]
    assert required_internal_force(contacts, (0.3, 0.8)) == 0.0
    assert required_internal_force(contacts, (1.2, 0.8)) is None


def test_one_contact():
    tilted = (math.sin(0.3), math.cos(0.3))
    assert required_internal_force([Contact((0.0, 0.0), tilted, 0.5)], (0.0, 1.0), weight=5.0) == 0.0
    assert required_internal_force([Contact((0.0, 0.0), tilted, 0.2)], (0.0, 1.0)) is None  # too steep
    assert required_internal_force([Contact((0.0, 0.0), (0.0, 1.0), 0.5)], (0.2, 1.0)) is None  # torque
    # A push (0.4, -1): the contact force (-0.4, 1) is 21.8 degrees off the normal, inside a
    # mu = 0.5 cone, and its line through the contact meets the COM at (-0.4, 1).
    push = Wrench.from_box_point(0.4, 0.0)
    assert required_internal_force([Contact((0.0, 0.0), (0.0, 1.0), 0.5)], (-0.4, 1.0), push) == 0.0
    assert required_internal_force([Contact((0.0, 0.0), (0.0, 1.0), 0.3)], (-0.4, 1.0), push) is None


# -------------------------------------------------- two contacts, closed form

def _two_contact_closed_form(contacts, com, wrench):
    """min |f - f*| on f = f_p + s (u, -u): four cone inequalities a + b s >= 0 give [lo, hi]."""
    G, cones = _grasp(contacts, com)
    rhs = -np.array([wrench.force[0], wrench.force[1], wrench.torque])
    f_p = np.linalg.lstsq(G, rhs, rcond=None)[0]
    u = np.array(contacts[1].point) - np.array(contacts[0].point)
    u /= np.linalg.norm(u)
    squeeze = np.concatenate([u, -u])
    assert np.allclose(G @ squeeze, 0.0, atol=1e-12)
    s0 = -(f_p @ squeeze) / 2.0  # f* = f_p + s0 squeeze (|squeeze|^2 = 2)
    A = _rows(contacts, cones)
    a, b = A @ f_p, A @ squeeze
    lo = max([-ai / bi for ai, bi in zip(a, b) if bi > 0], default=-math.inf)
    hi = min([-ai / bi for ai, bi in zip(a, b) if bi < 0], default=math.inf)
    if any(ai < -1e-12 for ai, bi in zip(a, b) if bi == 0.0) or lo > hi:
        return None
    return math.sqrt(2.0) * abs(min(max(s0, lo), hi) - s0)


def test_two_contacts_match_the_closed_form():
    rng = np.random.default_rng(7)
    kinds = set()
    for _ in range(300):
        contacts = [_random_contact(rng), _random_contact(rng)]
        com = rng.uniform(-1.0, 1.0, 2)
        wrench = Wrench.from_box_point(*rng.uniform(-0.3, 0.3, 2))
        expected = _two_contact_closed_form(contacts, com, wrench)
        got = required_internal_force(contacts, com, wrench, weight=2.0)
        if expected is None:
            assert got is None
            kinds.add("none")
        else:
            assert got == pytest.approx(2.0 * expected, abs=1e-7)
            kinds.add("zero" if expected == 0.0 else "positive")
            _check_forces(contacts, com, wrench, 2.0, least_internal_forces(contacts, com, wrench, 2.0))
    assert kinds == {"none", "zero", "positive"}


# ------------------------------------------- three contacts, KKT enumeration

def _enumerated(contacts, com, wrench):
    """Exact min |f - f*|: project f* onto {G f = rhs, rows_S f = 0} for every active set S."""
    G, cones = _grasp(contacts, com)
    A = _rows(contacts, cones)
    rhs = -np.array([wrench.force[0], wrench.force[1], wrench.torque])
    f_star = np.linalg.pinv(G) @ rhs
    best = None
    for size in range(len(A) + 1):
        for active in itertools.combinations(range(len(A)), size):
            M = np.vstack([G, A[list(active)]])
            r = np.concatenate([rhs, np.zeros(size)])
            f = f_star + np.linalg.pinv(M) @ (r - M @ f_star)
            if np.linalg.norm(M @ f - r) < 1e-9 and np.min(A @ f) >= -1e-9:
                d = np.linalg.norm(f - f_star)
                best = d if best is None else min(best, d)
    return best


def test_three_contacts_match_the_enumeration():
    rng = np.random.default_rng(11)
    kinds = set()
    for _ in range(40):
        contacts = [_random_contact(rng) for _ in range(3)]
        com = rng.uniform(-1.0, 1.0, 2)
        wrench = Wrench.from_box_point(*rng.uniform(-0.3, 0.3, 2))
        expected = _enumerated(contacts, com, wrench)
        got = required_internal_force(contacts, com, wrench)
        if expected is None:
            assert got is None
            kinds.add("none")
        else:
            assert got == pytest.approx(expected, abs=1e-7)
            kinds.add("zero" if expected < 1e-12 else "positive")
            _check_forces(contacts, com, wrench, 1.0, least_internal_forces(contacts, com, wrench))
    assert kinds == {"none", "zero", "positive"}


# ------------------------------------------------------------- bad inputs

@pytest.mark.parametrize("kwargs, match", [
    (dict(contacts=[]), "at least one"),
    (dict(contacts=[Contact((0, 0), (0, 1), 0.5)] * 4), "1..3"),
    (dict(com=(0.0, math.nan)), "com"),
    (dict(wrench=(0.0, -1.0, 0.0)), "wrench must be a Wrench"),
    (dict(weight=0.0), "weight"),
    (dict(weight=math.inf), "weight"),
])
def test_bad_inputs_raise(kwargs, match):
    args = dict(contacts=[Contact((0, 0), (0, 1), 0.5)], com=(0.0, 1.0)) | kwargs
    with pytest.raises(ModelInputError, match=match):
        required_internal_force(**args)
    with pytest.raises(ModelInputError, match=match):
        least_internal_forces(**args)
