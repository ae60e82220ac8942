"""Simplifying a measured terrain profile to a polyline within a stated tolerance.

A laser scan gives hundreds of points a few centimetres apart; the planner wants a polyline of
segments long enough to hold a pad. `douglas_peucker` keeps the fewest points its greedy splitting
finds such that every raw point lies within ``tolerance`` of the polyline through the kept ones
(Douglas & Peucker 1973); `simplification_error` measures that distance independently, and
`segment_friction` gives each simplified segment the friction it may rely on.
"""

import numpy as np

from .errors import ModelInputError
from .geometry import finite_scalar


def _as_points(points):
    """``points`` as a finite (n, 2) float array with n >= 2, or raise."""
    try:
        array = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise ModelInputError(f"profile points must be (x, y) pairs of numbers, got {points!r:.60}") from None
    if array.ndim != 2 or array.shape[1] != 2 or len(array) < 2:
        raise ModelInputError(f"profile points must be at least 2 (x, y) pairs, got shape {array.shape}")
    if not np.isfinite(array).all():
        raise ModelInputError("profile points must be finite")
    return array


def _distances_to_segment(points, a, b):
    """[m] distance of every row of ``points`` to the segment from ``a`` to ``b`` (a point if a == b)."""
    d = b - a
    length2 = float(d @ d)
    t = np.zeros(len(points)) if length2 == 0.0 else np.clip((points - a) @ d / length2, 0.0, 1.0)
    return np.hypot(*(points - (a + t[:, None] * d)).T)


def douglas_peucker(points, tolerance):
    """Indices of the points kept by Douglas-Peucker simplification at ``tolerance`` [m], in increasing order.

    Douglas, D. H. and Peucker, T. K. (1973), "Algorithms for the reduction of the number of points required
    to represent a digitized line or its caricature", The Canadian Cartographer 10(2), 112-122: keep the
    first and last point; if the point between them farthest from the chord is farther than ``tolerance``,
    keep it and simplify both halves the same way. Distances are to the chord *segment* (not its line), so
    every dropped point lies within ``tolerance`` of the simplified polyline. The halves wait on an explicit
    stack (no recursion: 10^4 points stay far from Python's recursion limit); ties keep the first farthest
    point, so the result is deterministic.

    Parameters
    ----------
    points : sequence of (x, y)   # [m] at least 2, finite
    tolerance : float             # [m] >= 0; 0 keeps every point off the chords (all non-collinear ones)
    """
    array = _as_points(points)
    tolerance = finite_scalar(tolerance, "tolerance", minimum=0.0)
    kept = {0, len(array) - 1}
    stack = [(0, len(array) - 1)]
    while stack:
        first, last = stack.pop()
        if last - first < 2:
            continue
        distances = _distances_to_segment(array[first + 1:last], array[first], array[last])
        farthest = int(np.argmax(distances))
        if distances[farthest] > tolerance:
            split = first + 1 + farthest
            kept.add(split)
            stack.append((split, last))
            stack.append((first, split))
    return tuple(sorted(kept))


def simplification_error(points, kept):
    """[m] the largest distance of a raw point to the polyline through ``points[kept]``.

    Each raw point's distance is to the *nearest* segment of the simplified polyline (any segment, not
    the one that replaced it), so this checks a simplification without trusting how it was made.
    """
    array = _as_points(points)
    kept = np.asarray(kept, dtype=int)
    if len(kept) < 2 or np.any(np.diff(kept) <= 0) or kept[0] < 0 or kept[-1] >= len(array):
        raise ModelInputError(f"kept must be at least 2 increasing indices into the {len(array)} points")
    vertices = array[kept]
    nearest = np.full(len(array), np.inf)
    for a, b in zip(vertices[:-1], vertices[1:]):       # O(points x segments) time, O(points) memory
        nearest = np.minimum(nearest, _distances_to_segment(array, a, b))
    return float(nearest.max())


def segment_friction(point_mu, kept):
    """[-] the friction of every simplified segment: the least of the raw pieces it replaces.

    The raw piece between points i and i + 1 has friction min(mu_i, mu_i+1); a simplified segment from
    point kept[k] to kept[k + 1] gets the minimum over its pieces, i.e. over ``point_mu[kept[k]:kept[k + 1] + 1]``.
    Conservative: a pad may rest anywhere on the segment, so it may rely only on the worst piece.
    """
    mu = np.asarray(point_mu, dtype=float)
    return tuple(float(mu[a:b + 1].min()) for a, b in zip(kept[:-1], kept[1:]))
