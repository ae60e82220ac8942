"""models.sliding (Lemmas 6.1-6.2) against the exact rolling of circular pads on two straight segments.

The exact model never calls the code under test: with the body frame at p (axes = world at the
nominal stance), pad centre c_i must keep n_i . (R(theta) c_i + d) = n_i . c_i, so the
double-contact stratum is d(theta) = N^-T b(theta) with b_i = n_i . (c_i - R(theta) c_i), exactly,
and the potential is U(theta) = e . (R(theta) g + d(theta)).
"""

import math

import numpy as np
import pytest

from models import Contact, ModelInputError
from models.sliding import (SlidingCone, delta_theta_function, equilibrium_shift, sliding_cone,
                            sliding_lever_arms, sliding_margin_function, theta_max_from_tolerance)
from models.stability import contact_arrays, normal_intersection, stable_region


def rot(theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


J = np.array([[0.0, -1.0], [1.0, 0.0]])


class FlatStance:
    """Two circular pads (radii r_i, 0 = point) on two straight segments, exact stratum."""

    def __init__(self, rng):
        a1, a2 = rng.uniform(0.2, 1.1, size=2)
        self.n = np.array([[math.sin(a1), math.cos(a1)], [-math.sin(a2), math.cos(a2)]])
        self.x = np.array([[rng.uniform(-2, -0.4), rng.uniform(-0.4, 0.4)],
                           [rng.uniform(0.4, 2), rng.uniform(-0.4, 0.4)]])
        self.r = np.array([0.0 if rng.random() < 0.2 else rng.uniform(0.05, 0.6) for _ in range(2)])
        self.contacts = [Contact(tuple(x), tuple(n), 0.3, math.inf if r == 0 else 1 / r, 0.0)
                         for x, n, r in zip(self.x, self.n, self.r)]
        # own intersection of the normal lines: x_1 + s n_1 = x_2 + t n_2
        s, _ = np.linalg.solve(np.column_stack([self.n[0], -self.n[1]]), self.x[1] - self.x[0])
        self.p = self.x[0] + s * self.n[0]
        self.c = self.x + self.r[:, None] * self.n - self.p      # pad centres, body frame at p

    def d(self, theta, order=0):
        """Body origin displacement on the stratum and its theta-derivatives (exact)."""
        rc = np.array([rot(theta) @ ci for ci in self.c])
        if order == 0:
            b = np.einsum("ij,ij->i", self.n, self.c - rc)
        elif order == 1:
            b = -np.einsum("ij,ij->i", self.n, rc @ J.T)
        else:
            b = np.einsum("ij,ij->i", self.n, rc)
        return np.linalg.solve(self.n, b)

    def potential(self, g, theta, order=0):
        rg = rot(theta) @ g
        body = [rg, J @ rg, -rg][order]
        return (body + self.d(theta, order))[1]

    def equilibrium(self, g, guess=0.0):
        """Root of U'(theta) = 0 near ``guess`` (Newton, exact derivatives)."""
        theta = guess
        for _ in range(50):
            step = self.potential(g, theta, 1) / self.potential(g, theta, 2)
            theta -= step
            if abs(step) < 1e-16:
                break
        return theta

    def stable_com(self, rng, depth=(0.3, 1.5)):
        y_max = stable_region(self.contacts).y_max
        return np.array([self.p[0], y_max - rng.uniform(*depth)])

    def contact_point(self, theta, i):
        centre = rot(theta) @ self.c[i] + self.d(theta) + self.p
        return centre - self.r[i] * self.n[i]


def slope(xs, ys):
    return np.polyfit(np.log(xs), np.log(ys), 1)[0]


@pytest.mark.parametrize("seed", range(8))
def test_lemma_6_1_delta_theta_error_scaling(seed):
    """eq. (25) against the exact new equilibrium (root of U'(theta) on the exact stratum).

    The error is at most O(shift^2); keeping dy in the denominator, as (25) does, it is O(shift^3)
    here: for round pads on straight segments c_i is parallel to n_i, so b_i = n_i . c_i (1 - cos theta)
    and U'(theta) = dx cos(theta) - (com_y - y_max) sin(theta) exactly: tan(theta*) = dx / (com_y - y_max),
    and (25) is its first-order Taylor term. Dropping dy (strict linearisation) leaves O(shift^2).
    """
    rng = np.random.default_rng(seed)
    st = FlatStance(rng)
    com0 = st.stable_com(rng)
    y_max = stable_region(st.contacts).y_max
    direction = rng.normal(size=2)
    direction /= np.linalg.norm(direction)
    sizes = np.array([1e-3, 2e-3, 4e-3, 8e-3, 1.6e-2])
    errors, linear_errors = [], []
    for size in sizes:
        shift = size * direction
        g = com0 - st.p + shift
        exact = st.equilibrium(g)
        assert exact == pytest.approx(math.atan(shift[0] / (com0[1] + shift[1] - y_max)), abs=1e-14)
        dtheta, dd = equilibrium_shift(st.contacts, com0, shift)
        assert math.copysign(1, dtheta) == math.copysign(1, -shift[0])   # turns back under p (stable)
        assert abs(exact - dtheta) <= 5.0 * size ** 2                      # O(shift^2) at worst
        errors.append(abs(exact - dtheta))
        linear_errors.append(abs(exact - shift[0] / (com0[1] - y_max)))
        # delta_d: the exact displacement is d(theta*) = -N^-T kappa (1 - cos theta*)
        assert np.linalg.norm(np.asarray(dd) - st.d(exact)) <= (1e-3 + exact ** 2) * np.linalg.norm(st.d(exact)) + 1e-15
    assert 2.7 < slope(sizes, errors) < 3.3
    assert 1.8 < slope(sizes, linear_errors) < 2.2


def test_lemma_6_1_unstable_com_turns_the_other_way():
    rng = np.random.default_rng(42)
    st = FlatStance(rng)
    y_max = stable_region(st.contacts).y_max
    com0 = np.array([st.p[0], y_max + 0.8])
    shift = np.array([2e-3, 1e-3])
    dtheta, _ = equilibrium_shift(st.contacts, com0, shift)
    exact = st.equilibrium(com0 - st.p + shift)
    assert dtheta > 0 and exact == pytest.approx(dtheta, rel=0.02)


@pytest.mark.parametrize("seed", range(5))
def test_lemma_6_2_cone_boundary_gives_theta_max_swing(seed):
    """A shift on the boundary of A(theta_max): released at theta_0, the body swings to theta_max."""
    rng = np.random.default_rng(20 + seed)
    st = FlatStance(rng)
    com0 = st.stable_com(rng)
    theta_max = 0.02
    cone = sliding_cone(st.contacts, com0, theta_max)
    dy = rng.uniform(-0.3, 0.1)
    dx = cone.slope * (cone.apex[1] - com0[1] - dy) * rng.choice([-1, 1])
    shift = np.array([dx, dy])
    assert cone.margin(shift) == pytest.approx(0.0, abs=1e-12) and cone.contains(shift * [0.99, 1])
    assert not cone.contains(shift * [1.01, 1])
    g = com0 - st.p + shift
    target = st.potential(g, 0.0)
    # far end of the energy well {U(theta) <= U(0)}: bisection beyond the new equilibrium
    mid = st.equilibrium(g)
    lo, hi = mid, 4 * mid
    assert st.potential(g, hi) > target
    for _ in range(200):
        m = 0.5 * (lo + hi)
        lo, hi = (m, hi) if st.potential(g, m) <= target else (lo, m)
    assert abs(lo) == pytest.approx(theta_max, rel=0.03)


def test_cone_geometry_and_margin_sign():
    rng = np.random.default_rng(5)
    st = FlatStance(rng)
    com0 = st.stable_com(rng)
    cone = sliding_cone(st.contacts, com0, 0.1)
    region = stable_region(st.contacts)
    assert cone.apex == pytest.approx((region.x_interval[0], region.y_max))
    assert cone.apex_shift == pytest.approx((0.0, region.y_max - com0[1]))
    assert cone.contains((0, 0)) and cone.margin((0, 0)) > 0
    assert not cone.contains((0, cone.apex_shift[1] + 0.1))          # above the apex: unstable, outside
    assert not cone.contains((0.001, cone.apex_shift[1] + 0.5))
    assert cone.margin((0.0, -1.0)) == pytest.approx(0.05 * (cone.apex_shift[1] + 1.0))
    assert isinstance(cone, SlidingCone)
    assert cone.delta_theta((0.01, 0.0)) == pytest.approx(equilibrium_shift(st.contacts, com0, (0.01, 0))[0])


@pytest.mark.parametrize("seed", range(5))
def test_theta_max_from_tolerance_bounds_the_footprint(seed):
    rng = np.random.default_rng(50 + seed)
    st = FlatStance(rng)
    com0 = st.stable_com(rng)
    tol = 0.01
    theta_max = theta_max_from_tolerance(st.contacts, com0, tol)
    arms = sliding_lever_arms(st.contacts)
    rho = np.einsum("ij,ij->i", st.p - st.x, st.n)
    assert arms == pytest.approx(np.abs(rho - st.r))
    for theta in (theta_max, -theta_max):
        moves = [np.linalg.norm(st.contact_point(theta, i) - st.x[i]) for i in range(2)]
        assert max(moves) == pytest.approx(tol, rel=0.02)


def test_bad_inputs_name_the_argument():
    rng = np.random.default_rng(1)
    st = FlatStance(rng)
    com0 = st.stable_com(rng)
    with pytest.raises(ModelInputError, match="com0"):
        equilibrium_shift(st.contacts, com0 + [0.01, 0], (0.01, 0))
    with pytest.raises(ModelInputError, match="theta_max"):
        sliding_cone(st.contacts, com0, 0.0)
    with pytest.raises(ModelInputError, match="com0"):
        sliding_cone(st.contacts, com0 + [0, 10.0], 0.1)
    with pytest.raises(ModelInputError, match="tolerance_m"):
        theta_max_from_tolerance(st.contacts, com0, -1)
    with pytest.raises(ModelInputError, match="shift"):
        equilibrium_shift(st.contacts, com0, (math.nan, 0))
    with pytest.raises(ModelInputError, match="contacts"):
        sliding_cone(st.contacts[:1], com0, 0.1)
    cone = sliding_cone(st.contacts, com0, 0.1)
    with pytest.raises(ModelInputError, match="shift"):
        cone.delta_theta((0.01, cone.apex_shift[1]))
    same_side = [Contact((-1, 0), (0.3, 1), 0), Contact((1, 0), (0.6, 1), 0)]
    with pytest.raises(ModelInputError, match="contacts"):
        sliding_cone(same_side, (0, 0), 0.1)


def test_sliding_twins_match_numeric():
    rng = np.random.default_rng(9)
    f, g = sliding_margin_function(), delta_theta_function()
    assert f.name_in() == ["points", "normals", "pad_curvature", "terrain_curvature", "com0", "com", "theta_max"]
    assert f.name_out() == ["margin", "delta_theta", "margin_sides", "y_max"]
    assert g.name_out() == ["delta_theta"]
    for _ in range(60):
        st = FlatStance(rng)
        contacts = st.contacts
        if rng.random() < 0.5:     # curved terrain too (the twin takes general curvatures)
            contacts = [Contact(c.point, c.normal, 0.3, c.pad_curvature, rng.uniform(-0.3, 0.5)) for c in contacts]
        region = stable_region(contacts)
        if region.kind != "half_line":
            continue
        com0 = np.array([region.x_interval[0], region.y_max - rng.uniform(0.2, 1.0)])
        shift = rng.uniform(-0.1, 0.1, size=2)
        theta_max = rng.uniform(0.01, 0.3)
        cone = sliding_cone(contacts, com0, theta_max)
        pts, nrm, kb, ka = contact_arrays(contacts)
        out = f(points=pts, normals=nrm, pad_curvature=kb, terrain_curvature=ka, com0=com0,
                com=com0 + shift, theta_max=theta_max)
        assert float(out["margin"]) == pytest.approx(cone.margin(shift), abs=1e-12)
        sides = out["margin_sides"].full().ravel()
        assert min(sides) == pytest.approx(cone.margin(shift), abs=1e-12)
        dtheta = equilibrium_shift(contacts, com0, shift)[0]
        assert float(out["delta_theta"]) == pytest.approx(dtheta, rel=1e-10)
        assert float(g(pts, nrm, kb, ka, com0, com0 + shift)) == pytest.approx(dtheta, rel=1e-10)
        assert float(out["y_max"]) == pytest.approx(region.y_max, abs=1e-12)
        assert normal_intersection(contacts)[0][0] == pytest.approx(com0[0])
