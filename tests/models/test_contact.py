"""Contacts, wrenches and boxes: cone edges from their definition, and every bad input."""

import math

import pytest

from models import Contact, ModelInputError, Wrench, WrenchBox


def test_cone_edges_make_the_friction_angle_with_the_normal():
    contact = Contact((1.0, 2.0), (0.0, 3.0), mu=0.4)
    assert contact.normal == (0.0, 1.0)
    ccw, cw = contact.edges
    for edge in (ccw, cw):
        assert math.hypot(*edge) == pytest.approx(1.0)
        assert math.acos(edge[1]) == pytest.approx(math.atan(0.4))
    assert ccw[0] < 0 < cw[0]  # counter-clockwise from the upward normal is to the left


def test_point_pad_is_the_default_and_radius_is_reported():
    assert Contact((0, 0), (0, 1), 0.5).pad_radius == 0.0
    assert Contact((0, 0), (0, 1), 0.5, pad_curvature=0.4).pad_radius == pytest.approx(2.5)
    assert Contact((0, 0), (0, 1), 0.5, pad_curvature=0.0, terrain_curvature=0.5).pad_radius == math.inf


def test_box_vertices_are_the_four_corners():
    box = WrenchBox(p=(-0.3, 0.2), q=(0.0, 0.1))
    corners = [(w.force[0], w.torque) for w in box.vertices()]
    assert corners == [(-0.3, 0.0), (-0.3, 0.1), (0.2, 0.0), (0.2, 0.1)]
    assert all(w.force[1] == -1.0 for w in box.vertices())


@pytest.mark.parametrize("build, argument", [
    (lambda: Contact((0, 0), (0, 0), 0.5), "Contact.normal"),
    (lambda: Contact((0, 0), (math.nan, 1), 0.5), "Contact.normal"),
    (lambda: Contact((0, math.inf), (0, 1), 0.5), "Contact.point"),
    (lambda: Contact((0, 0), (0, 1), -0.5), "Contact.mu"),
    (lambda: Contact((0, 0), (0, 1), math.nan), "Contact.mu"),
    (lambda: Contact((0, 0), (0, 1), "high"), "Contact.mu"),
    (lambda: Contact((0, 0, 0), (0, 1), 0.5), "Contact.point"),
    (lambda: Contact("00", (0, 1), 0.5), "Contact.point"),
    (lambda: Contact((0, 0), (0, 1), "0.5"), "Contact.mu"),
    (lambda: Contact((0, 0), (0, 1), 0.5, pad_curvature=-2.0), "pad_curvature"),
    (lambda: Wrench(force=(0.0, 0.0)), "Wrench.force"),
    (lambda: Wrench(torque=math.inf), "Wrench.torque"),
    (lambda: WrenchBox(p=(0.3, -0.3)), "WrenchBox.p"),
    (lambda: WrenchBox(q=(0.0, math.nan)), "WrenchBox.q"),
])
def test_bad_input_raises_value_error_naming_the_argument(build, argument):
    with pytest.raises(ModelInputError, match=argument) as info:
        build()
    assert isinstance(info.value, ValueError)
