"""The matplotlib picture of a plan: a valid PNG, with one robust region per liftoff drawn from `models`."""

import struct

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon

from models.equilibrium import robust_region
from tests.planning import solved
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
    finally:
        plt.close(fig)
    liftoffs = [k for _, _, k in plan.knots if k.liftoff]
    assert len(patches) == len(liftoffs) == 2
    box = regions.box_of(plan)
    for patch, knot in zip(patches, liftoffs):
        region = robust_region(regions.contacts_of(knot), box)
        corners = patch.get_xy()[:-1]
        assert np.all(region.contains(corners, tol=1e-6))    # drawn polygon lies in the model's region
        assert region.contains(knot.com)                     # and the liftoff COM is robust
