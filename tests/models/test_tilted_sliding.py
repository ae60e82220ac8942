"""Bounded sliding under the inertial wrench (`models.sliding.tilted_excursion`) against the stratum's potential.

The oracle rolls the body itself: two round pads (centres fixed in the body) on two straight segments; for a
body rotation t, the translation that keeps both centres at the pad radius from their segment lines solves two
linear equations. The COM follows, and the potential of the constant wrench (force W (p, -1) at the COM, torque
W q) is U(t) / W = c_y(t) - p c_x(t) - q t. Its minimum (a dense grid refined by golden sections) is the new
equilibrium; the other root of U(t) = U(0) is the far end of the swing from rest. No code of `models.sliding`
is used by the oracle.
"""

import math

import numpy as np
import pytest

from models import Contact
from models.sliding import exact_excursion, sliding_cone, tilted_cone_margins, tilted_excursion


def _stance(rng):
    """(contacts, com, pad radius): a V of two segments with round pads, the COM near its equilibrium line."""
    left, right = rng.uniform(0.25, 0.8), rng.uniform(0.25, 0.8)              # slopes [rad]
    radius = rng.uniform(0.3, 2.5)
    points = [np.array([0.0, 0.0]), np.array([rng.uniform(0.6, 1.4), rng.uniform(-0.2, 0.2)])]
    normals = [np.array([math.sin(left), math.cos(left)]), np.array([-math.sin(right), math.cos(right)])]
    contacts = [Contact(tuple(x), tuple(n), 0.5, 1.0 / radius) for x, n in zip(points, normals)]
    # the apex of the normal lines, and the COM below the top of the stable half-line
    a = np.column_stack([normals[0], -normals[1]])
    t = np.linalg.solve(a, points[1] - points[0])
    apex = points[0] + t[0] * normals[0]
    centres = [x + radius * n for x, n in zip(points, normals)]
    q_y = _centre_lines_y(centres, normals)
    com = np.array([apex[0] + rng.uniform(-0.05, 0.05), min(apex[1], q_y) - rng.uniform(0.2, 0.8)])
    return contacts, com, radius, points, normals


def _centre_lines_y(centres, normals):
    """y of the intersection of the lines through the pad centres parallel to the segments."""
    a = np.array(normals, dtype=float)
    b = np.array([n @ c for n, c in zip(normals, centres)])
    return float(np.linalg.solve(a, b)[1])


def _potential(points, normals, radius, com, p, q):
    """U(t) / W of the oracle, vectorised over rotations t."""
    centres = [x + radius * n for x, n in zip(points, normals)]

    def com_at(t):
        c, s = np.cos(t), np.sin(t)
        moved = []
        for centre in centres:
            r = centre - com
            moved.append(np.stack([com[0] + c * r[0] - s * r[1], com[1] + s * r[0] + c * r[1]], axis=-1))
        # translation d with n_i . (moved_i + d - x_i) = radius for both pads
        a = np.array(normals)
        b = np.stack([radius - (moved[i] - points[i]) @ normals[i] for i in (0, 1)], axis=-1)
        d = np.linalg.solve(a, b[..., None])[..., 0]
        return com + d

    def u(t):
        c = com_at(np.asarray(t, dtype=float))
        return c[..., 1] - p * c[..., 0] - q * np.asarray(t)
    return u


def _oracle(u):
    """(theta_eq, theta_far) of the potential ``u`` near t = 0."""
    grid = np.linspace(-0.6, 0.6, 24001)
    values = u(grid)
    i = int(np.argmin(values))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    golden = (math.sqrt(5) - 1) / 2
    for _ in range(100):
        a, b = hi - golden * (hi - lo), lo + golden * (hi - lo)
        if u(a) < u(b):
            hi = b
        else:
            lo = a
    theta_eq = 0.5 * (lo + hi)
    start = float(u(0.0))
    side = np.sign(theta_eq)
    t = np.linspace(0.0, side * 0.6, 60001)[1:]
    above = np.flatnonzero(u(t) - start >= 0.0)
    j = above[np.argmax(np.abs(t[above]) > abs(theta_eq))]
    lo, hi = t[j - 1], t[j]
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if u(mid) - start < 0 else (lo, mid)
    return theta_eq, 0.5 * (lo + hi)


def test_the_tilted_excursion_is_the_extremum_and_the_turning_point_of_the_rolling_potential():
    rng = np.random.default_rng(20261222)
    for _ in range(60):
        contacts, com, radius, points, normals = _stance(rng)
        p, q = rng.uniform(-0.06, 0.06), rng.uniform(-0.03, 0.03)
        got = tilted_excursion(contacts, com, p, q)
        theta_eq, theta_far = _oracle(_potential(points, normals, radius, com, p, q))
        assert got.theta_eq == pytest.approx(theta_eq, abs=1e-7)
        assert got.theta_far == pytest.approx(theta_far, abs=1e-7)


def test_the_first_order_shift_and_stiffness_are_the_potentials_derivatives():
    """A - q = dx + p (c_y - P_y) - q is U'(0) / W and K is U''(0) / W: central differences of the oracle."""
    rng = np.random.default_rng(7)
    h = 1e-4
    for _ in range(40):
        contacts, com, radius, points, normals = _stance(rng)
        p, q = rng.uniform(-0.06, 0.06), rng.uniform(-0.03, 0.03)
        u = _potential(points, normals, radius, com, p, q)
        got = tilted_excursion(contacts, com, p, q)
        assert got.shift == pytest.approx((u(h) - u(-h)) / (2 * h), abs=1e-7)
        assert got.stiffness == pytest.approx((u(h) - 2 * u(0.0) + u(-h)) / h ** 2, rel=1e-5)


def test_without_a_wrench_it_is_the_quasi_static_excursion_and_cone():
    rng = np.random.default_rng(3)
    for _ in range(20):
        contacts, com, *_ = _stance(rng)
        got, still = tilted_excursion(contacts, com, 0.0, 0.0), exact_excursion(contacts, com)
        assert got.theta_eq == pytest.approx(still.theta_eq, abs=1e-12)
        assert got.theta_far == pytest.approx(still.theta_far, abs=1e-12)
        line = (float(com[0] - got.shift), float(com[1]))           # the COM moved onto the equilibrium line
        cone = sliding_cone(contacts, line, 0.1)
        assert got.cone_margin(0.1) == pytest.approx(cone.margin((got.shift, 0.0)), abs=1e-12)


def test_a_push_that_tilts_gravity_towards_the_shift_doubles_the_rotation():
    """The issue's case in miniature: the inertial wrench can take a stance the quasi-static cone accepts outside
    it. A horizontal push p with the COM below the apex acts like an extra shift p (c_y - P_y)."""
    rng = np.random.default_rng(11)
    contacts, com, *_ = _stance(rng)
    still = tilted_excursion(contacts, com, 0.0, 0.0)
    theta_max = 2.2 * abs(still.theta_eq)
    assert abs(still.theta_far) <= theta_max
    pushed = min((tilted_excursion(contacts, com, p, 0.0) for p in (-0.05, 0.05)), key=lambda e: -abs(e.theta_far))
    assert abs(pushed.theta_far) > theta_max and pushed.cone_margin(theta_max) < 0


def test_the_batched_cone_margins_are_each_samples_tilted_excursion():
    """`tilted_cone_margins` (what climb verify evaluates at every sample of a swing) is, sample by sample, the cone
    margin of `tilted_excursion`, which the tests above check against the rolling potential."""
    rng = np.random.default_rng(11)
    for _ in range(20):
        contacts, com, *_ = _stance(rng)
        coms = com + rng.normal(scale=0.02, size=(30, 2))
        p, q = rng.uniform(-0.05, 0.05, 30), rng.uniform(-0.02, 0.02, 30)
        theta_max = rng.uniform(0.02, 0.2)
        batched = tilted_cone_margins(contacts, com, coms, p, q, theta_max)
        for c, pi, qi, margin in zip(coms, p, q, batched):
            one = tilted_excursion(contacts, c, pi, qi, line_x=com[0]).cone_margin(theta_max)
            assert margin == pytest.approx(one, abs=1e-12)
