"""Terrain geometry against independent constructions (dense sampling, point-in-polygon)."""

import math

import numpy as np
import pytest
from matplotlib.path import Path as PolygonPath

from models import ModelInputError, Terrain


def zigzag():
    return Terrain.from_segments([(1.0, math.radians(30)), (1.0, math.radians(-30))] * 3, mu=[0.5, 0.4] * 3)


def test_from_segments_lays_segments_end_to_end():
    terrain = Terrain.from_segments([(2.0, 0.0), (1.0, math.pi / 2), (3.0, 0.0)], mu=0.3, start=(1.0, -1.0))
    np.testing.assert_allclose(terrain.vertices, [[1, -1], [3, -1], [3, 0], [6, 0]], atol=1e-12)
    assert [terrain.length(i) for i in range(3)] == pytest.approx([2.0, 1.0, 3.0])
    assert terrain.mu(1) == 0.3


def test_normals_point_up_out_of_left_to_right_ground():
    terrain = zigzag()
    for i in range(terrain.segment_count):
        nx, ny = terrain.normal(i)
        dx, dy = terrain.direction(i)
        assert ny > 0 and nx * dx + ny * dy == pytest.approx(0.0, abs=1e-15)
        assert math.hypot(nx, ny) == pytest.approx(1.0)
    assert terrain.normal(0) == pytest.approx((-0.5, math.sqrt(3) / 2))


def test_point_and_arc_parameter_agree():
    terrain = zigzag()
    assert terrain.point(1, 0.25) == pytest.approx(terrain.point_at_arc(1.25))
    assert terrain.point_at_arc(0.0) == pytest.approx(tuple(terrain.vertices[0]))
    assert terrain.point_at_arc(6.0) == pytest.approx(tuple(terrain.vertices[-1]))


def test_height_interpolates_each_segment():
    terrain = zigzag()
    for x in np.linspace(0.0, terrain.vertices[-1, 0], 37):
        index = min(int(x // math.cos(math.radians(30))), 5)
        x0, y0 = terrain.vertices[index]
        slope = math.tan(terrain.angle(index))
        assert terrain.height(x) == pytest.approx(y0 + slope * (x - x0), abs=1e-12)


def test_signed_distance_matches_dense_sampling_and_point_in_polygon():
    terrain = zigzag()
    rng = np.random.default_rng(7)
    points = rng.uniform([0.0, -1.0], [terrain.vertices[-1, 0], 1.5], size=(400, 2))  # within the span: beyond its ends "below" is undefined
    walk = np.concatenate([np.linspace(a, b, 4001) for a, b in zip(terrain.vertices[:-1], terrain.vertices[1:])])
    brute = np.min(np.linalg.norm(points[:, None, :] - walk[None], axis=2), axis=1)
    # The ground is the polygon below the polyline; the body side is outside it.
    ground = PolygonPath(np.vstack([terrain.vertices, [[terrain.vertices[-1, 0], -50.0], [terrain.vertices[0, 0], -50.0]]]))
    below = ground.contains_points(points)
    distance = terrain.signed_distance(points)
    clear = brute > 1e-3
    np.testing.assert_allclose(np.abs(distance), brute, atol=2e-4)
    assert np.all((distance[clear] < 0) == below[clear])


def test_signed_distance_of_single_point_is_a_float():
    terrain = Terrain([(0, 0), (1, 0)], mu=0.5)
    assert terrain.signed_distance((0.5, 0.2)) == pytest.approx(0.2)
    assert terrain.signed_distance((0.5, -0.3)) == pytest.approx(-0.3)


def test_contact_of_a_round_pad_on_a_segment():
    terrain = zigzag()
    contact = terrain.contact(0, 0.5, pad_radius=2.5)
    assert contact.point == pytest.approx(terrain.point(0, 0.5))
    assert contact.normal == pytest.approx(terrain.normal(0))
    assert contact.pad_curvature == pytest.approx(0.4) and contact.mu == 0.5
    assert math.isinf(terrain.contact(0, 0.5).pad_curvature)


@pytest.mark.parametrize("build, argument", [
    (lambda: Terrain([(0, 0)], 0.5), "Terrain.vertices"),
    (lambda: Terrain([(0, 0), (0, 0)], 0.5), "segment 0"),
    (lambda: Terrain([(0, 0), (1, math.nan)], 0.5), "Terrain.vertices[1]"),
    (lambda: Terrain([(0, 0), (1, 0)], -0.1), "Terrain.mu[0]"),
    (lambda: Terrain([(0, 0), (1, 0)], [0.1, 0.2]), "Terrain.mu"),
    (lambda: Terrain.from_segments([(-1.0, 0.0)], 0.5), "Terrain.segments[0]"),
    (lambda: zigzag().point(9, 0.0), "segment index"),
    (lambda: zigzag().point(0, 1.5), "s must lie on segment 0"),
    (lambda: zigzag().height(99.0), "x = 99.0"),
    (lambda: Terrain(None, 0.5), "Terrain.vertices"),
    (lambda: Terrain([(0, 0), (1, 0)], "0.5"), "Terrain.mu"),
    (lambda: Terrain.from_segments(None, 0.5), "Terrain.segments"),
    (lambda: zigzag().signed_distance("here"), "points"),
    (lambda: zigzag().signed_distance([[0.0, 1.0], [2.0]]), "points"),
])
def test_bad_terrain_input_names_the_argument(build, argument):
    with pytest.raises(ModelInputError, match=argument.replace("[", r"\[").replace("]", r"\]")):
        build()
