"""Douglas-Peucker simplification of measured profiles (models/profile.py).

The error bound is checked by an independent route: the distance of every raw point to the nearest segment
of the simplified polyline, computed here in complex numbers (each segment mapped onto [0, 1] of the real
axis), not with the code of models.profile.
"""

import math
import time

import numpy as np
import pytest

from models.errors import ModelInputError
from models.profile import douglas_peucker, segment_friction, simplification_error


def distance_to_polyline(points, vertices):
    """[m] per point, the distance to the nearest segment of the polyline through ``vertices``."""
    z, corners = points[:, 0] + 1j * points[:, 1], vertices[:, 0] + 1j * vertices[:, 1]
    nearest = np.full(len(points), np.inf)
    for a, b in zip(corners[:-1], corners[1:]):
        w = (z - a) / (b - a)                        # the segment is [0, 1] of the real axis, scaled by |b - a|
        nearest = np.minimum(nearest, abs(w - np.clip(w.real, 0, 1)) * abs(b - a))
    return nearest


def noisy_profile(seed, count=300):
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.uniform(0.01, 0.05, count))
    y = np.cumsum(rng.normal(0, 0.03, count)) + rng.normal(0, 0.005, count)
    return np.column_stack([x, y])


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("tolerance", [0.005, 0.02, 0.1])
def test_every_raw_point_is_within_the_tolerance_of_the_simplified_polyline(seed, tolerance):
    points = noisy_profile(seed)
    kept = douglas_peucker(points, tolerance)
    assert kept[0] == 0 and kept[-1] == len(points) - 1 and list(kept) == sorted(set(kept))
    assert 2 < len(kept) < len(points)                     # it simplifies, and not to nothing
    distances = distance_to_polyline(points, points[list(kept)])
    assert distances.max() <= tolerance                    # every removed point (kept ones are at 0)
    error = simplification_error(points, kept)
    assert error <= tolerance
    assert error == pytest.approx(distances.max(), rel=1e-9)


def test_a_hand_computed_case():
    """(0,0) (1,0.3) (2,0) (3,1) (4,0) at tolerance 0.5: the chord (0,0)-(4,0) is 1 from (3,1), farthest, so it is
    kept; (0,0)-(3,1) has (2,0) at 2/sqrt(10) = 0.632 > 0.5, kept; then (1,0.3) is 0.3 from (0,0)-(2,0), dropped."""
    points = [(0, 0), (1, 0.3), (2, 0), (3, 1), (4, 0)]
    assert douglas_peucker(points, 0.5) == (0, 2, 3, 4)
    assert simplification_error(points, (0, 2, 3, 4)) == pytest.approx(0.3)
    assert douglas_peucker(points, 0.65) == (0, 3, 4)      # 0.632 < 0.65: (2,0) goes too
    assert simplification_error(points, (0, 3, 4)) == pytest.approx(2 / math.sqrt(10))
    assert douglas_peucker(points, 1.0) == (0, 4)
    assert douglas_peucker(points, 0.29) == (0, 1, 2, 3, 4)


def test_a_straight_line_keeps_its_two_ends():
    x = np.linspace(0, 10, 1001)
    points = np.column_stack([x, 0.3 * x - 1])
    assert douglas_peucker(points, 1e-9) == (0, 1000)
    assert simplification_error(points, (0, 1000)) < 1e-12


def test_tolerance_zero_keeps_every_point_off_the_chords():
    points = noisy_profile(7, 50)
    assert douglas_peucker(points, 0.0) == tuple(range(50))
    assert douglas_peucker([(0, 0), (1, 1), (2, 2), (3, 0)], 0.0) == (0, 2, 3)   # (1,1) lies on (0,0)-(2,2)


def test_distances_are_to_the_chord_segment_not_its_line():
    """A point beyond a chord's end lies near the chord's line but far from the segment: it is kept."""
    points = [(0, 0), (3, 0.05), (1, 0.0), (2, 0)]                   # not a function of x: models takes any polyline
    assert 1 in douglas_peucker(points, 0.1)


def test_ten_thousand_points_are_fast_and_need_no_recursion():
    points = noisy_profile(3, 10_000)
    began = time.perf_counter()
    kept = douglas_peucker(points, 0.01)
    assert time.perf_counter() - began < 5.0
    assert len(kept) > 1000                        # deep splitting: a recursive version would nest far


def test_the_result_is_deterministic():
    points = noisy_profile(11, 2000)
    assert douglas_peucker(points, 0.02) == douglas_peucker(points.copy(), 0.02)


def test_a_segment_has_the_least_friction_of_the_pieces_it_replaces():
    mu = [0.7, 0.6, 0.8, 0.5, 0.9, 0.75]
    assert segment_friction(mu, (0, 2, 5)) == (0.6, 0.5)          # points 0-2, points 2-5 (both ends included)
    assert segment_friction(mu, (0, 1, 5)) == (0.6, 0.5)


@pytest.mark.parametrize("points, tolerance", [
    ([(0, 0)], 0.1), ([(0, 0), (1, math.nan)], 0.1), ([(0, 0, 0), (1, 1, 1)], 0.1), ([(0, 0), (1, 1)], -0.1),
    ([(0, 0), (1, 1)], math.inf), ("abc", 0.1)])
def test_bad_input_is_a_model_input_error(points, tolerance):
    with pytest.raises(ModelInputError):
        douglas_peucker(points, tolerance)


def test_kept_must_be_increasing_indices():
    with pytest.raises(ModelInputError, match="increasing"):
        simplification_error([(0, 0), (1, 0), (2, 0)], (0, 0, 2))
