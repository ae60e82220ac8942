"""The exact bounded-sliding excursion (round pads on straight segments) against a brute-force rolling simulation.

The simulation knows nothing of p, q or the closed forms: for every body angle theta it
solves the two tangency conditions ``n_i . (R(theta) c_i + T - x_i) = r`` for the translation
T, evaluates the COM height on a dense grid of angles, finds the equilibrium as the minimum
and the far end of the swing released at rest as the root of ``U(theta) = U(0)``, and reads the
footprints off the tangency points.
"""

import math

import numpy as np
import pytest

from models import Contact
from models.errors import ModelInputError
from models.sliding import (exact_excursion, footprint_excursion_function, footprint_travel, sliding_lever_arms,
                            travel_extent)
from models.stability import equilibrium_region

RNG_SEED = 20261215


def _stance(rng):
    """Two contacts leaning towards each other, a pad radius, and a COM on the stable half-line, shifted."""
    a1, a2 = np.radians(rng.uniform(8, 60)), np.radians(rng.uniform(8, 60))
    x1 = np.array([rng.uniform(-1.0, -0.2), rng.uniform(-0.3, 0.3)])
    x2 = np.array([rng.uniform(0.2, 1.0), rng.uniform(-0.3, 0.3)])
    radius = float(rng.choice([0.0, 0.3, 1.0, 2.5]))
    curvature = math.inf if radius == 0.0 else 1.0 / radius
    contacts = [Contact(tuple(x1), (math.sin(a1), math.cos(a1)), 0.5, curvature),
                Contact(tuple(x2), (-math.sin(a2), math.cos(a2)), 0.5, curvature)]
    region = equilibrium_region(contacts)
    p_x = region.x_interval[0]
    y_max = _y_max(contacts)
    com0 = np.array([p_x, y_max - rng.uniform(0.3, 1.5)])
    shift = np.array([rng.uniform(-0.15, 0.15), rng.uniform(-0.1, 0.1)])
    return contacts, radius, com0 + shift


def _y_max(contacts):
    from models.stability import stable_region
    return stable_region(contacts).y_max


def _pose(contacts, radius, theta):
    """(R, T) keeping both pads tangent to their lines at body angle theta (body = world at theta = 0)."""
    rot = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    normals = np.array([c.normal for c in contacts])
    centres = np.array([np.array(c.point) + radius * np.array(c.normal) for c in contacts])
    rhs = np.array([n @ (np.array(c.point)) + radius - n @ (rot @ cen)
                    for n, c, cen in zip(normals, contacts, centres)])
    return rot, np.linalg.solve(normals, rhs), centres


def _simulate(contacts, radius, com):
    """(theta_eq, theta_far, travel at theta_far, sampled travel extent) by brute force."""
    com = np.asarray(com, dtype=float)

    def height(theta):
        rot, t, _ = _pose(contacts, radius, theta)
        return (rot @ com + t)[1]

    def travel(theta):
        rot, t, centres = _pose(contacts, radius, theta)
        out = []
        for c, cen in zip(contacts, centres):
            foot = rot @ cen + t - radius * np.array(c.normal)
            direction = np.array([c.normal[1], -c.normal[0]])
            out.append(direction @ (foot - np.array(c.point)))
        return np.array(out)

    grid = np.linspace(-0.6, 0.6, 2401)
    heights = np.array([height(t) for t in grid])
    j = int(np.argmin(heights))
    lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, len(grid) - 1)]
    for _ in range(100):                              # golden section on the bracketed minimum
        a, b = lo + 0.382 * (hi - lo), lo + 0.618 * (hi - lo)
        lo, hi = (lo, b) if height(a) < height(b) else (a, hi)
    theta_eq = 0.5 * (lo + hi)
    u0 = height(0.0)
    a, b = theta_eq, 2.5 * theta_eq if theta_eq != 0 else 0.0
    for _ in range(200):                              # bisection of U(theta) = U(0) beyond the minimum
        m = 0.5 * (a + b)
        a, b = (m, b) if height(m) < u0 else (a, m)
    far = 0.5 * (a + b)
    samples = np.array([travel(t) for t in np.linspace(min(0.0, far), max(0.0, far), 801)])
    return theta_eq, far, travel(far), samples.min(axis=0), samples.max(axis=0)


@pytest.mark.parametrize("case", range(24))
def test_exact_excursion_matches_a_brute_force_rolling_simulation(case):
    rng = np.random.default_rng(RNG_SEED + case)
    contacts, radius, com = _stance(rng)
    excursion = exact_excursion(contacts, com)
    theta_eq, far, travel, lo, hi = _simulate(contacts, radius, com)
    assert excursion.theta_eq == pytest.approx(theta_eq, abs=1e-7)
    assert excursion.theta_far == pytest.approx(far, abs=1e-7)
    assert np.allclose(excursion.travel, travel, atol=1e-7)
    assert np.allclose([e[0] for e in excursion.extent], lo, atol=1e-6)
    assert np.allclose([e[1] for e in excursion.extent], hi, atol=1e-6)


def test_first_order_travel_is_the_lever_arm_times_the_rotation():
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(20):
        contacts, _, _ = _stance(rng)
        theta = 1e-7
        arms = sliding_lever_arms(contacts)
        assert np.allclose(np.abs(footprint_travel(contacts, theta)) / theta, arms, rtol=1e-4)


def test_the_centre_lines_meet_at_the_top_of_the_stable_half_line():
    """q_y of the rolling geometry is y_max of eq. (20) (a different route: multipliers and curvatures)."""
    from models.sliding import _rolling_geometry

    rng = np.random.default_rng(RNG_SEED + 1)
    for _ in range(50):
        contacts, _, _ = _stance(rng)
        _, q, _, _, _ = _rolling_geometry(contacts)
        assert q[1] == pytest.approx(_y_max(contacts), abs=1e-9)


def test_twin_equals_the_numeric_excursion():
    twin = footprint_excursion_function()
    rng = np.random.default_rng(RNG_SEED + 2)
    for _ in range(30):
        contacts, _, com = _stance(rng)
        points = np.array([c.point for c in contacts]).T
        normals = np.array([c.normal for c in contacts]).T
        curvature = np.array([[c.pad_curvature for c in contacts]])
        travel, u = twin(points, normals, curvature, com)
        excursion = exact_excursion(contacts, com)
        assert float(u) == pytest.approx(math.tan(excursion.theta_eq), rel=1e-12, abs=1e-14)
        assert np.allclose(np.array(travel).ravel(), excursion.travel, atol=1e-12)


def test_extent_over_a_range_brackets_both_ends():
    rng = np.random.default_rng(RNG_SEED + 3)
    contacts, _, _ = _stance(rng)
    extent = travel_extent(contacts, -0.1, 0.2)
    for theta in np.linspace(-0.1, 0.2, 301):
        for (lo, hi), value in zip(extent, footprint_travel(contacts, theta)):
            assert lo - 1e-12 <= value <= hi + 1e-12


def test_refuses_an_unstable_com_and_curved_terrain():
    rng = np.random.default_rng(RNG_SEED + 4)
    contacts, _, _ = _stance(rng)
    with pytest.raises(ModelInputError, match="below the top of the stable half-line"):
        exact_excursion(contacts, (0.0, _y_max(contacts) + 0.1))
    curved = [Contact(c.point, c.normal, c.mu, c.pad_curvature, terrain_curvature=0.5) for c in contacts]
    with pytest.raises(ModelInputError, match="straight segments"):
        exact_excursion(curved, (0.0, -5.0))
