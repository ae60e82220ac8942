"""models.motion_geometry against independent brute force: dense sampling of t (and of the leg) with
`Terrain.signed_distance`, a Cramer's-rule segment intersection at sampled instants, and
hand-derived numbers. The code under test is never used to build an expected value.
"""

import math

import numpy as np
import pytest

from models import ModelInputError, Terrain
from models.motion_geometry import LegSweep, PathClearance, leg_sweep, min_distance_along, path_clearance

ZIGZAG = Terrain.from_segments([(1.0, math.radians(30)), (1.0, math.radians(-30))] * 3, mu=0.5)
RIDGE = np.array([math.cos(math.radians(30)), 0.5])        # vertex 1 of ZIGZAG, a ridge
LEDGE = Terrain([[0.0, 0.0], [1.0, 0.0], [1.1, 0.8], [2.0, 0.8]], mu=0.5)
COS30 = math.cos(math.radians(30))


# --------------------------------------------------------------------------- brute force

def sampled_slack(terrain, start, end, c0, c1, n=20001):
    """(min, argmin t, all values) of sd(P(t)) - c(t) on n samples of t."""
    t = np.linspace(0.0, 1.0, n)
    start, end = np.asarray(start, float), np.asarray(end, float)
    values = terrain.signed_distance(start + t[:, None] * (end - start)) - ((1 - t) * c0 + t * c1)
    return values.min(), t[values.argmin()], values


def sampled_leg_margin(terrain, b0, b1, p0, p1, exclude=0.0, nt=121, nl=81):
    """Per sampled t: min over sampled leg points of the signed distance, leaving out the pad end
    (and the last ``exclude`` metres of the leg before it)."""
    t = np.linspace(0.0, 1.0, nt)[:, None, None]
    base = b0 + t * (b1 - b0)
    pad = p0 + t * (p1 - p0)
    length = np.linalg.norm(pad - base, axis=2, keepdims=True)
    top = 1.0 - exclude / length if exclude > 0 else np.ones_like(length)
    lam = np.linspace(0.0, 1.0, nl)[None, :, None] * top
    if exclude == 0:
        lam = lam[:, :-1]
    points = base + lam * (pad - base)
    return terrain.signed_distance(points.reshape(-1, 2)).reshape(points.shape[:2]).min(axis=1)


def sampled_static_hits(terrain, b0, b1, p0, p1, nt=2001):
    """Per sampled t: does the leg meet a terrain segment at leg parameter < 1 - 1e-6 (Cramer's rule)?"""
    t = np.linspace(0.0, 1.0, nt)[:, None]
    base = b0 + t * (b1 - b0)
    leg = (p0 + t * (p1 - p0)) - base
    w = terrain.vertices[:-1]
    d = terrain.vertices[1:] - w
    # base + lam leg = w + mu d  ->  [leg, -d] (lam, mu) = w - base
    rhs = w[None] - base[:, None]
    det = leg[:, None, 0] * -d[None, :, 1] - leg[:, None, 1] * -d[None, :, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = (rhs[..., 0] * -d[None, :, 1] - rhs[..., 1] * -d[None, :, 0]) / det
        mu = (leg[:, None, 0] * rhs[..., 1] - leg[:, None, 1] * rhs[..., 0]) / det
    hit = (det != 0) & (lam >= 0) & (lam <= 1 - 1e-6) & (mu >= 0) & (mu <= 1)
    return hit.any(axis=1)


def random_terrain(rng):
    """A random simple polyline laid out left to right: zigzag, random walk or steps."""
    kind = rng.integers(3)
    if kind == 0:
        angle = math.radians(rng.uniform(10, 50))
        lengths = rng.uniform(0.4, 1.0, size=rng.integers(4, 8))
        return Terrain.from_segments([(ell, angle * (-1) ** i) for i, ell in enumerate(lengths)], mu=0.5)
    if kind == 1:
        count = rng.integers(3, 8)
        x = np.concatenate([[0.0], np.cumsum(rng.uniform(0.3, 1.0, count))])
        y = np.concatenate([[0.0], np.cumsum(rng.uniform(-0.6, 0.6, count))])
        return Terrain(np.column_stack([x, y]), mu=0.5)
    vertices = [(0.0, 0.0)]
    for i in range(rng.integers(3, 7)):
        x, y = vertices[-1]
        vertices.append((x + rng.uniform(0.3, 0.8), y) if i % 2 == 0 else
                        (x + rng.uniform(0.02, 0.1), y + rng.choice([-1, 1]) * rng.uniform(0.3, 0.8)))
    return Terrain(vertices, mu=0.5)


def random_point(rng, terrain, above=None):
    """A point within the terrain's x span, in a band around it (or above it by ``above``)."""
    v = terrain.vertices
    for _ in range(1000):
        p = rng.uniform([v[0, 0] + 0.02, v[:, 1].min() - 0.6], [v[-1, 0] - 0.02, v[:, 1].max() + 0.9])
        if above is None or terrain.signed_distance(p) > above:
            return p
    raise AssertionError("no point found")


def clipped(terrain, p):
    v = terrain.vertices
    return np.array([min(max(p[0], v[0, 0] + 0.02), v[-1, 0] - 0.02), p[1]])


# --------------------------------------------------------------------------- path_clearance

def assert_matches_sampling(terrain, start, end, c0, c1):
    result = path_clearance(terrain, start, end, c0, c1)
    best, _, values = sampled_slack(terrain, start, end, c0, c1)
    resolution = (np.linalg.norm(np.subtract(end, start)) + abs(c1 - c0)) / 20000
    assert result.slack <= values.min() + 1e-12
    assert result.slack >= best - resolution
    # the reported instant attains the slack, and the segment is a nearest one there
    point = np.asarray(start) + result.t * (np.asarray(end) - np.asarray(start))
    at_t = terrain.signed_distance(point) - ((1 - result.t) * c0 + result.t * c1)
    assert at_t == pytest.approx(result.slack, abs=1e-9)
    nearest = np.abs(terrain.signed_distance(point))
    seg_start, seg_end = terrain.vertices[result.segment], terrain.vertices[result.segment + 1]
    s = np.clip((point - seg_start) @ (seg_end - seg_start) / np.sum((seg_end - seg_start) ** 2), 0, 1)
    assert np.linalg.norm(point - seg_start - s * (seg_end - seg_start)) == pytest.approx(nearest, abs=1e-9)
    return result, best, resolution


def test_random_paths_match_dense_sampling():
    rng = np.random.default_rng(2024)
    signs = {"negative": 0, "positive": 0}
    for case in range(200):
        terrain = random_terrain(rng)
        if case % 5 == 0:        # lift-off from a foothold: clearance 0 at the start, on the terrain
            k = int(rng.integers(terrain.segment_count))
            start = np.array(terrain.point(k, rng.uniform(0.05, 0.95) * terrain.length(k)))
            end = clipped(terrain, start + rng.uniform(-0.8, 0.8, 2))
            c0, c1 = 0.0, rng.uniform(0.0, 0.2)
        else:
            start = random_point(rng, terrain)
            end = clipped(terrain, start + rng.uniform(-1.5, 1.5, 2))
            c0, c1 = (0.0, 0.0) if case % 7 == 0 else rng.uniform(0.0, 0.3, 2)
        result, best, resolution = assert_matches_sampling(terrain, start, end, c0, c1)
        if abs(best) > 2 * resolution:
            assert (result.slack < 0) == (best < 0)
            signs["negative" if best < 0 else "positive"] += 1
    assert min(signs.values()) >= 40, signs


def test_pad_path_clipping_a_ridge_is_negative_and_lifted_clears():
    # y = 0.45 under the ridge vertex (0.866, 0.5) of the 30 deg zigzag: deepest right under the
    # vertex, 0.05 below it, i.e. 0.05 cos 30 from both walls.
    clearance = 0.05
    start, end = (0.3, 0.45), (1.4, 0.45)
    result = path_clearance(ZIGZAG, start, end, clearance, clearance)
    assert result.slack == pytest.approx(-(0.05 * COS30 + clearance), abs=1e-12)
    assert result.t == pytest.approx((RIDGE[0] - 0.3) / 1.1, abs=1e-9)
    assert result.segment in (0, 1)
    # lifted to y = 0.65: the nearest terrain point is the ridge vertex, 0.15 below
    lifted = path_clearance(ZIGZAG, (0.3, 0.65), (1.4, 0.65), clearance, clearance)
    assert lifted.slack == pytest.approx(0.15 - clearance, abs=1e-12)
    assert lifted.t == pytest.approx((RIDGE[0] - 0.3) / 1.1, abs=1e-9)
    # just grazing: 1e-9 below the vertex is negative, 1e-9 above (with no clearance) positive
    assert path_clearance(ZIGZAG, (0.3, 0.5 - 1e-9), (1.4, 0.5 - 1e-9), 0.0, 0.0).slack < 0
    assert path_clearance(ZIGZAG, (0.3, 0.5 + 1e-9), (1.4, 0.5 + 1e-9), 0.0, 0.0).slack > 0
    for args in [(start, end, clearance, clearance), ((0.3, 0.65), (1.4, 0.65), clearance, clearance)]:
        assert_matches_sampling(ZIGZAG, *args)


@pytest.mark.parametrize("segment, s", [(1, 0.4), (2, 0.7), (0, 0.0), (1, 0.0), (2, 0.0), (5, 1.0)])
def test_lift_off_along_the_normal_is_zero_not_negative(segment, s):
    foothold = np.array(ZIGZAG.point(segment, s))
    if 0.0 < s < 1.0:
        normal = np.array(ZIGZAG.normal(segment))
    else:                                   # at a vertex: straight up (the bisector of ridges/valleys)
        normal = np.array([0.0, 1.0])
    end = foothold + 0.2 * normal
    result = path_clearance(ZIGZAG, foothold, end, 0.0, 0.1)
    assert 0.0 <= result.slack <= 1e-12
    assert result.t == pytest.approx(0.0, abs=1e-12)
    # landing on the foothold is the same motion reversed
    assert 0.0 <= path_clearance(ZIGZAG, end, foothold, 0.1, 0.0).slack <= 1e-12
    # a shallow lift-off (10 deg above the segment) with a small enough clearance also holds
    if 0.0 < s < 1.0:
        d = np.array(ZIGZAG.direction(segment))
        up = math.cos(math.radians(10)) * d + math.sin(math.radians(10)) * normal
        shallow = path_clearance(ZIGZAG, foothold, foothold + 0.15 * up, 0.0, 0.02)
        assert 0.0 <= shallow.slack <= 1e-12


def test_leaving_a_foothold_into_the_ground_is_negative():
    foothold = np.array(ZIGZAG.point(1, 0.5))
    normal, d = np.array(ZIGZAG.normal(1)), np.array(ZIGZAG.direction(1))
    # straight down 0.1 with clearance growing to 0.05: deepest at the end, 0.1 under segment 1
    down = path_clearance(ZIGZAG, foothold, foothold - 0.1 * normal, 0.0, 0.05)
    assert down.slack == pytest.approx(-0.15, abs=1e-12)
    assert down.t == pytest.approx(1.0)
    # 1 degree below the segment, no clearance: still negative, depth 0.3 sin 1 deg
    dip = foothold + 0.3 * (math.cos(math.radians(1)) * d - math.sin(math.radians(1)) * normal)
    shallow = path_clearance(ZIGZAG, foothold, dip, 0.0, 0.0)
    assert shallow.slack == pytest.approx(-0.3 * math.sin(math.radians(1)), abs=1e-12)
    # sliding along the segment: on the terrain throughout, so slack is -c (0 when c = 0)
    along = foothold + 0.3 * d
    assert 0.0 <= path_clearance(ZIGZAG, foothold, along, 0.0, 0.0).slack <= 1e-12
    assert path_clearance(ZIGZAG, foothold, along, 0.0, 0.04).slack == pytest.approx(-0.04, abs=1e-12)
    for end, c1 in [(foothold - 0.1 * normal, 0.05), (dip, 0.0), (along, 0.04)]:
        assert_matches_sampling(ZIGZAG, foothold, end, 0.0, c1)


def test_path_through_the_ground_reports_the_deepest_penetration():
    # a horizontal path at y = 0.3 across the ledge's wall and under its top: inside the ground
    # from the wall (x = 1.0375) to the end; deepest at the end, 0.5 under the top (or nearer
    # the wall, whichever is closer: at x = 1.9 the top is nearest).
    result = path_clearance(LEDGE, (0.5, 0.3), (1.9, 0.3), 0.1, 0.1)
    assert result.slack == pytest.approx(-(0.5 + 0.1), abs=1e-12)
    assert result.t == pytest.approx(1.0)
    assert result.segment == 2
    assert_matches_sampling(LEDGE, (0.5, 0.3), (1.9, 0.3), 0.1, 0.1)
    # a point path (start == end) under the terrain
    still = path_clearance(LEDGE, (1.5, 0.6), (1.5, 0.6), 0.0, 0.05)
    assert still.slack == pytest.approx(-0.25, abs=1e-12)


def test_path_clearance_rejects_bad_input():
    with pytest.raises(ModelInputError, match="start"):
        path_clearance(ZIGZAG, (math.nan, 0.0), (1.0, 1.0), 0.0, 0.0)
    with pytest.raises(ModelInputError, match="end"):
        path_clearance(ZIGZAG, (0.0, 0.0), (1.0, 1.0, 2.0), 0.0, 0.0)
    with pytest.raises(ModelInputError, match="clearance_start"):
        path_clearance(ZIGZAG, (0.0, 1.0), (1.0, 1.0), -0.1, 0.0)
    with pytest.raises(ModelInputError, match="clearance_end"):
        path_clearance(ZIGZAG, (0.0, 1.0), (1.0, 1.0), 0.0, math.inf)
    with pytest.raises(ModelInputError, match="terrain"):
        path_clearance([[0, 0], [1, 0]], (0.0, 1.0), (1.0, 1.0), 0.0, 0.0)
    assert isinstance(path_clearance(ZIGZAG, (0.5, 1.0), (1.0, 1.0), 0.0, 0.0), PathClearance)


# --------------------------------------------------------------------------- leg_sweep

def test_loaded_leg_cutting_the_ledge_corner_crosses():
    pad = (1.5, 0.8)                               # on the ledge's top, segment 2
    result = leg_sweep(LEDGE, (0.5, 1.2), (0.5, 0.4), pad, pad)
    assert result.crosses
    # The leg passes through the corner (1.1, 0.8) when the base is at y = 0.8 (t = 0.5); below
    # that the corner pokes through, most at t = 1: its distance from the line (0.5, 0.4)-(1.5, 0.8).
    assert result.t == pytest.approx(1.0, abs=1e-6)
    assert result.depth == pytest.approx(abs(0.6 * 0.4 - 0.4 * 1.0) / math.hypot(1.0, 0.4), abs=1e-9)
    assert result.vertex == 2
    # up to just before t = 0.5 the leg is clear; ending exactly at t = 0.5 it touches the corner
    assert not leg_sweep(LEDGE, (0.5, 1.2), (0.5, 0.8 + 1e-9), pad, pad).crosses
    touch = leg_sweep(LEDGE, (0.5, 1.2), (0.5, 0.8), pad, pad)
    assert touch.crosses and touch.t == 1.0 and touch.depth == 0.0
    # the same base motion kept above the corner height is clear
    clear = leg_sweep(LEDGE, (0.5, 1.2), (0.5, 0.85), pad, pad)
    assert clear == LegSweep(crosses=False, t=None, depth=0.0, vertex=None)
    top, pad = np.array([0.5, 1.2]), np.array(pad)
    assert not sampled_static_hits(LEDGE, top, np.array([0.5, 0.85]), pad, pad).any()
    assert sampled_static_hits(LEDGE, top, np.array([0.5, 0.4]), pad, pad)[-1]


def test_loaded_leg_with_the_base_going_behind_a_ridge_crosses():
    # pad on segment 1, which descends from the ridge: the ridge pokes through the leg once the
    # base is below the extension of segment 1 (left of the ridge).
    pad = np.array(ZIGZAG.point(1, 0.5))
    b0, b1 = np.array([0.2, 1.2]), np.array([0.4, 0.5])
    result = leg_sweep(ZIGZAG, b0, b1, pad, pad)
    assert result.crosses and result.vertex == 1
    line = lambda x: 0.5 - (x - RIDGE[0]) * math.tan(math.radians(30))      # segment 1 extended
    # base(t) = b0 + t (b1 - b0) meets that line at t* (solve the linear equation by hand)
    t_star = (b0[1] - line(b0[0])) / ((b0[1] - b1[1]) + (b1[0] - b0[0]) * -math.tan(math.radians(30)))
    assert not leg_sweep(ZIGZAG, b0, b0 + (t_star - 1e-6) * (b1 - b0), pad, pad).crosses
    assert leg_sweep(ZIGZAG, b0, b0 + (t_star + 1e-6) * (b1 - b0), pad, pad).crosses
    e = pad - b1
    assert result.depth == pytest.approx(abs(e[0] * (RIDGE - b1)[1] - e[1] * (RIDGE - b1)[0]) / np.linalg.norm(e),
                                         abs=1e-9)
    assert result.t == pytest.approx(1.0, abs=1e-6)
    # the base passing over the ridge to the right side, high enough, is clear
    assert not leg_sweep(ZIGZAG, (0.3, 1.2), (1.2, 0.8), pad, pad).crosses
    assert not sampled_static_hits(ZIGZAG, np.array([0.3, 1.2]), np.array([1.2, 0.8]), pad, pad).any()


def test_leg_crossing_only_between_the_knots_is_found():
    # A spike on a hill; base and pad translate right together so that the spike passes under
    # the leg from its pad end (t = 0) to its base end (t = 1). The leg's height over the apex
    # x = 1 is h(t) = 0.8 - 2t + 2t^2 (hand-derived): under the apex (0.6) for
    # t in ((1 - sqrt 0.6) / 2, (1 + sqrt 0.6) / 2), deepest at t = 0.5, 0.3 below it.
    terrain = Terrain([(-1.0, -1.2), (0.9, 0.0), (1.0, 0.6), (1.1, 0.0), (3.0, -1.2)], mu=0.5)
    b0, b1, p0, p1 = map(np.array, ([0.0, -0.2], [1.0, 0.8], [1.0, 0.8], [2.0, -0.2]))
    result = leg_sweep(terrain, b0, b1, p0, p1)
    assert result.crosses and result.vertex == 2
    assert result.t == pytest.approx(0.5, abs=1e-6)
    assert result.depth == pytest.approx(0.3, abs=1e-9)
    # both knots are clear on their own (a knot-only check would pass this motion)
    assert not leg_sweep(terrain, b0, b0, p0, p0).crosses
    assert not leg_sweep(terrain, b1, b1, p1, p1).crosses
    hits = sampled_static_hits(terrain, b0, b1, p0, p1)
    assert not hits[0] and not hits[-1] and hits[1000]
    lo, hi = (1 - math.sqrt(0.6)) / 2, (1 + math.sqrt(0.6)) / 2
    for t_end, crosses in [(lo - 1e-6, False), (lo + 1e-6, True)]:
        part = leg_sweep(terrain, b0, b0 + t_end * (b1 - b0), p0, p0 + t_end * (p1 - p0))
        assert part.crosses == crosses
    for t_start, crosses in [(hi + 1e-6, False), (hi - 1e-6, True)]:
        part = leg_sweep(terrain, b0 + t_start * (b1 - b0), b1, p0 + t_start * (p1 - p0), p1)
        assert part.crosses == crosses
    # lower the apex to 0.3 +- 1e-9: the leg clips it only for |t - 0.5| < 2.2e-5, which sampling
    # would miss; the quadratic vertex event does not
    for lift in (1e-9, -1e-9):
        low = Terrain([(-1.0, -1.2), (0.9, 0.0), (1.0, 0.3 + lift), (1.1, 0.0), (3.0, -1.2)], mu=0.5)
        graze = leg_sweep(low, b0, b1, p0, p1)
        assert not sampled_static_hits(low, b0, b1, p0, p1, nt=2000).any()   # samples straddle 0.5
        if lift > 0:
            assert graze.crosses and graze.vertex == 2
            assert graze.t == pytest.approx(0.5, abs=1e-6)
            assert graze.depth == pytest.approx(1e-9, rel=1e-3)
        else:
            assert graze == LegSweep(crosses=False, t=None, depth=0.0, vertex=None)


def test_degenerate_legs():
    foothold = np.array(ZIGZAG.point(1, 0.5))
    valley = ZIGZAG.vertices[2]
    # a zero-length leg on the terrain: its base touches, which counts
    assert leg_sweep(ZIGZAG, foothold, foothold, foothold, foothold).crosses
    # a zero-length leg in the air does not
    assert not leg_sweep(ZIGZAG, (1.0, 1.5), (2.0, 1.5), (1.0, 1.5), (2.0, 1.5)).crosses
    # a base passing exactly through the terrain surface touches it at that instant
    base_on = np.array(ZIGZAG.point(3, 0.5))
    assert leg_sweep(ZIGZAG, base_on + (0.0, 0.5), base_on, (3.5, 1.5), (3.5, 1.5)).crosses
    # a loaded leg lying along its segment (base on the segment's line) touches the terrain
    d = np.array(ZIGZAG.direction(1))
    assert leg_sweep(ZIGZAG, foothold - 0.3 * d, foothold - 0.3 * d, foothold, foothold).crosses
    # loaded legs standing above their footholds: mid-segment, in a valley, on a ridge
    for pad in (foothold, valley, RIDGE):
        assert not leg_sweep(ZIGZAG, pad + (0.0, 0.4), pad + (0.2, 0.5), pad, pad).crosses
    # a swinging pad dipping into the ground makes the leg cross near (not at) the pad end
    assert leg_sweep(ZIGZAG, (1.6, 1.0), (1.6, 1.0), (1.8, 0.3), (1.8, -0.2)).crosses


def test_random_leg_sweeps_match_sampling():
    rng = np.random.default_rng(77)
    counts = {"crossing": 0, "clear": 0, "near": 0}
    for case in range(220):
        terrain = random_terrain(rng)
        loaded = case % 2 == 0
        if loaded:
            k = int(rng.integers(terrain.segment_count))
            length = terrain.length(k)
            pad = np.array(terrain.point(k, rng.uniform(0.08, length - 0.08)))
            p0 = p1 = pad
        else:
            p0 = random_point(rng, terrain, above=0.0)
            p1 = clipped(terrain, p0 + rng.uniform(-0.8, 0.8, 2))
        for _ in range(100):      # a base path above the terrain (by 5 cm, sampled)
            if case % 4 < 2:
                b0 = clipped(terrain, p0 + rng.uniform([-1.2, -0.1], [1.2, 0.8]))
            else:                 # hugging the terrain away from the pad: often behind a ridge
                x = np.clip(p0[0] + rng.choice([-1, 1]) * rng.uniform(0.5, 1.5), *terrain.vertices[[0, -1], 0])
                b0 = clipped(terrain, (x, terrain.height(x) + rng.uniform(0.1, 0.5)))
            b1 = clipped(terrain, b0 + rng.uniform(-0.8, 0.8, 2))
            if sampled_slack(terrain, b0, b1, 0.0, 0.0, n=401)[0] > 0.05:
                break
        else:
            continue
        result = leg_sweep(terrain, b0, b1, p0, p1)
        # sampled contacts imply the exact answer
        if sampled_static_hits(terrain, b0, b1, p0, p1).any():
            assert result.crosses, case
        if loaded:
            margin = sampled_leg_margin(terrain, b0, b1, p0, p1, exclude=0.05)
            # the last 5 cm of the leg: within 5 cm of the pad only segment k is near, and the leg
            # stays at least 15 deg above it there, for every sampled t
            others = np.delete(np.abs(sampled_distances(terrain, pad)), k)
            t = np.linspace(0.0, 1.0, 121)[:, None]
            legs = pad - (b0 + t * (b1 - b0))
            lengths = np.linalg.norm(legs, axis=1)
            steep = np.all(-legs @ np.array(terrain.normal(k)) >= math.sin(math.radians(15)) * lengths)
            near_pad_clear = steep and others.min() > 0.06 and lengths.min() > 0.1
        else:
            margin = sampled_leg_margin(terrain, b0, b1, p0, p1)
            near_pad_clear = True
        if margin.min() < -0.03:
            assert result.crosses, case
            assert result.depth > 0.0
            counts["crossing"] += 1
        elif margin.min() > 0.03 and near_pad_clear:
            assert not result.crosses, case
            counts["clear"] += 1
        else:
            counts["near"] += 1
        if result.crosses:
            # the reported instant is one where the leg meets the terrain (sampled leg, fine)
            assert result.t is not None and 0.0 <= result.t <= 1.0
            base = b0 + result.t * (b1 - b0)
            pad_t = p0 + result.t * (p1 - p0)
            lam = np.linspace(0.0, 1.0, 4001)[:-1, None]
            sd = terrain.signed_distance(base + lam * (pad_t - base))
            assert sd.min() <= 2e-4 * np.linalg.norm(pad_t - base) + 1e-9
        else:
            assert result.t is None and result.depth == 0.0 and result.vertex is None
    assert counts["crossing"] >= 40 and counts["clear"] >= 40, counts


def sampled_distances(terrain, point):
    """Distances of ``point`` to every terrain segment (closest point by clipping)."""
    w = terrain.vertices[:-1]
    d = terrain.vertices[1:] - w
    s = np.clip(np.sum((point - w) * d, axis=1) / np.sum(d * d, axis=1), 0.0, 1.0)
    return np.linalg.norm(point - w - s[:, None] * d, axis=1)


def test_leg_sweep_rejects_bad_input():
    with pytest.raises(ModelInputError, match="base0"):
        leg_sweep(ZIGZAG, (math.nan, 1.0), (0.0, 1.0), (0.5, 0.5), (0.5, 0.5))
    with pytest.raises(ModelInputError, match="pad1"):
        leg_sweep(ZIGZAG, (0.0, 1.0), (0.0, 1.0), (0.5, 0.5), "pad")
    with pytest.raises(ModelInputError, match="pad_tolerance"):
        leg_sweep(ZIGZAG, (0.0, 1.0), (0.0, 1.0), (0.5, 0.5), (0.5, 0.5), pad_tolerance=-1.0)


# --------------------------------------------------------------------------- min_distance_along

def test_min_distance_along_matches_sampling():
    rng = np.random.default_rng(5)
    t = np.linspace(0.0, 1.0, 20001)[:, None]
    for _ in range(200):
        a0, a1, b0, b1 = rng.uniform(-2, 2, size=(4, 2))
        if rng.random() < 0.1:
            b1 = b0 + (a1 - a0)                    # parallel motion: constant distance
        distance, at = min_distance_along(a0, a1, b0, b1)
        gaps = np.linalg.norm((a0 + t * (a1 - a0)) - (b0 + t * (b1 - b0)), axis=1)
        speed = np.linalg.norm((a1 - a0) - (b1 - b0))
        assert distance <= gaps.min() + 1e-12
        assert distance >= gaps.min() - speed / 20000 - 1e-12
        point = np.linalg.norm((a0 + at * (a1 - a0)) - (b0 + at * (b1 - b0)))
        assert point == pytest.approx(distance, abs=1e-12)
        assert gaps.max() == pytest.approx(max(gaps[0], gaps[-1]))   # outer bound at a knot


def test_min_distance_along_hand_cases():
    # two points passing each other 1 m apart at mid-interval
    assert min_distance_along((0, 0), (2, 0), (2, 1), (0, 1)) == pytest.approx((1.0, 0.5))
    # parallel motion: the distance never changes, t = 0 is reported
    assert min_distance_along((0, 0), (1, 1), (3, 4), (4, 5)) == pytest.approx((5.0, 0.0))
    # moving apart: closest at the start
    assert min_distance_along((0, 0), (-1, 0), (1, 0), (2, 0)) == pytest.approx((1.0, 0.0))
    with pytest.raises(ModelInputError, match="b1"):
        min_distance_along((0, 0), (1, 0), (0, 1), (math.inf, 0))
