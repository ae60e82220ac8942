"""The matplotlib picture of a plan: a valid PNG, with one robust region per liftoff drawn from `models`."""

import struct

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon

from models.equilibrium import equilibrium_multipliers, robust_region
from tests.planning import assert_drawn_robust_region, solved
from viz import regions
from viz.plan_figure import draw_plan, write_plan_figure


def test_figure_is_a_valid_png(tmp_path):
    path = write_plan_figure(solved("zigzag_30")[1], tmp_path / "plan.png")
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    width, height = struct.unpack(">II", data[16:24])
    assert width > 600 and height > 300
    assert [p.name for p in tmp_path.iterdir()] == ["plan.png"]     # no temporary file left


def test_one_robust_region_per_liftoff_inside_its_region():
    plan = solved("zigzag_30")[1]
    fig, ax = plt.subplots()
    try:
        draw_plan(plan, ax)
        patches = [p for p in ax.patches if isinstance(p, Polygon) and p.get_gid() == "robust"]
        ax_limits = (ax.get_xlim(), ax.get_ylim())
    finally:
        plt.close(fig)
    liftoffs = [k for _, _, k in plan.knots if k.liftoff]
    assert len(patches) == len(liftoffs) == 2
    box = regions.box_of(plan)
    for patch, knot in zip(patches, liftoffs):
        contacts = regions.contacts_of(knot)
        region = robust_region(contacts, box)
        corners = patch.get_xy()[:-1]
        assert np.all(region.contains(corners, tol=1e-6))    # drawn polygon lies in the model's region
        assert patch.get_path().contains_point(knot.com)     # and holds the liftoff COM
        # an independent route: at each drawn corner (nudged inside), every box vertex has an equilibrium (LP)
        centre = corners.mean(axis=0)
        for corner in corners:
            point = corner + 1e-6 * (centre - corner)
            assert all(equilibrium_multipliers(contacts, point, w) is not None for w in box.vertices()), corner
        # and it is the whole robust region inside the axes, point by point (LP only, the plan's own box)
        assert_drawn_robust_region(corners, knot, plan.disturbance, (*ax_limits[0], *ax_limits[1]))
