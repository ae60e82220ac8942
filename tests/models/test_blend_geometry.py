"""models.blend.polygon_enters_terrain and its batch polygons_enter_terrain (the fly-through blends' leg-in-terrain
test) against dense sampling."""

from types import SimpleNamespace

import numpy as np

from models.blend import CHUNK, INSIDE, convex_hull, polygon_enters_terrain, polygons_enter_terrain


def _depth_inside(polygon, points):
    """(n,) how deep each point is inside the convex ccw ``polygon`` [m] (negative: outside)."""
    edges = np.roll(polygon, -1, axis=0) - polygon
    normals = np.column_stack([edges[:, 1], -edges[:, 0]])
    normals /= np.hypot(normals[:, 0], normals[:, 1])[:, None]
    return np.min(np.einsum("kj,kj->k", normals, polygon)[None, :] - points @ normals.T, axis=1)


def test_a_terrain_enters_a_polygon_exactly_when_dense_samples_of_it_are_inside_by_more_than_the_margin():
    rng = np.random.default_rng(5)
    decided = {True: 0, False: 0}
    for _ in range(400):
        polygon = convex_hull(rng.uniform(-1.0, 1.0, size=(rng.integers(3, 7), 2)))
        if len(polygon) < 3:
            continue
        x = np.sort(rng.uniform(-2.0, 2.0, rng.integers(2, 6)))
        terrain = SimpleNamespace(vertices=np.column_stack([x, rng.uniform(-1.5, 1.5, len(x))]))
        samples = np.concatenate([a + np.linspace(0.0, 1.0, 2001)[:, None] * (b - a)
                                  for a, b in zip(terrain.vertices[:-1], terrain.vertices[1:])])
        depth = _depth_inside(polygon, samples).max()
        if abs(depth - INSIDE) < 1e-3:           # at the margin: dense sampling cannot decide
            continue
        assert polygon_enters_terrain(terrain, polygon) == (depth > INSIDE), depth
        decided[depth > INSIDE] += 1
    assert decided[True] > 50 and decided[False] > 50, decided


def test_a_segment_or_a_point_has_no_interior_to_enter():
    terrain = SimpleNamespace(vertices=np.array([[-1.0, 0.0], [1.0, 0.0]]))
    assert not polygon_enters_terrain(terrain, np.array([[0.0, -1.0], [0.0, 1.0]]))


def test_a_batch_of_polygons_spread_along_a_long_terrain_is_decided_as_dense_samples_decide_each():
    """More polygons than one chunk, of 1 to 6 vertices, spread along the terrain: each chunk sees only the terrain
    segments near it, pads its polygons to one edge count, and must still decide every polygon as sampling does."""
    rng = np.random.default_rng(8)
    x = np.linspace(0.0, 40.0, 161)
    terrain = SimpleNamespace(vertices=np.column_stack([x, 0.4 * np.sin(x) + rng.uniform(-0.2, 0.2, len(x))]))
    samples = np.concatenate([a + np.linspace(0.0, 1.0, 401)[:, None] * (b - a)
                              for a, b in zip(terrain.vertices[:-1], terrain.vertices[1:])])
    centres = rng.uniform(0.0, 40.0, 3 * CHUNK + 7)
    polygons = [convex_hull([c, 0.4 * np.sin(c) + rng.uniform(-0.6, 0.6)]
                            + rng.uniform(-0.4, 0.4, (rng.integers(1, 7), 2))) for c in centres]
    batch = polygons_enter_terrain(terrain, polygons)
    decided = {True: 0, False: 0}
    for polygon, enters in zip(polygons, batch):
        if len(polygon) < 3:
            assert not enters
            continue
        depth = _depth_inside(polygon, samples).max()
        if abs(depth - INSIDE) < 2e-2:           # at the margin: 401 samples a segment cannot decide
            continue
        assert enters == (depth > INSIDE), depth
        decided[bool(enters)] += 1
    assert decided[True] > 20 and decided[False] > 20, decided
