"""The matplotlib picture of a plan: a valid PNG, with one robust region per liftoff drawn from `models`, the
swing paths, base path and ghost legs of the motion between knots (checked against the plan's own knots),
and long plans drawn in rows that cover them."""

import struct

import pytest

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon

from models.equilibrium import equilibrium_multipliers, robust_region
from tests.planning import assert_drawn_robust_region, solved
from tests.figure_checks import MIN_DPI, png_dpi
from viz import plan_figure, regions
from viz.plan_figure import draw_plan, write_plan_figure


OKABE_ITO = ("#E69F00", "#56B4E9", "#009E73")    # legs 0, 1, 2: orange, sky blue, bluish green (Okabe-Ito), as in the viewer


def test_figure_is_a_valid_png(tmp_path):
    path = write_plan_figure(solved("zigzag_30")[1], tmp_path / "plan.png")
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    width, height = struct.unpack(">II", data[16:24])
    assert width > 600 and height > 300
    assert png_dpi(path) >= MIN_DPI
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


def _swings_from_phases(plan):
    """Independent of viz: per swing phase, (leg, liftoff knot, touchdown knot, the swinging pad at every knot of
    the phase and then at the first knot of the next phase) -- the motion model's swing path."""
    out = []
    for p, phase in enumerate(plan.phases):
        if phase.kind == "swing":
            leg, touchdown = phase.swing_leg, plan.phases[p + 1].knots[0]
            path = np.array([k.pads[leg] for k in phase.knots] + [touchdown.pads[leg]], dtype=float)
            bases = np.array([k.base for k in phase.knots] + [touchdown.base], dtype=float)
            out.append((leg, phase.knots[0], touchdown, path, bases))
    return out


def _lines(ax, gid):
    return [line for line in ax.lines if line.get_gid() == gid]


def _distance_to_polyline(point, vertices):
    a, b = vertices[:-1], vertices[1:]
    t = np.clip(np.einsum("ij,ij->i", point - a, b - a) / np.maximum(np.einsum("ij,ij->i", b - a, b - a), 1e-300), 0, 1)
    return float(np.min(np.hypot(*(a + t[:, None] * (b - a) - point).T)))


def test_swing_paths_base_path_and_ghost_legs_follow_the_motion_model():
    plan = solved("zigzag_30")[1]
    fig, ax = plt.subplots()
    try:
        draw_plan(plan, ax)
        swing_lines = [line.get_xydata() for line in _lines(ax, "swing_path")]
        colors = [line.get_color() for line in _lines(ax, "swing_path")]
        base_lines = [line.get_xydata() for line in _lines(ax, "base_path")]
        ghosts = [line.get_xydata() for line in _lines(ax, "ghost_leg")]
        labels = ax.get_legend_handles_labels()[1]
    finally:
        plt.close(fig)
    swings = _swings_from_phases(plan)
    footholds = np.array([f["point"] for f in plan.footholds], dtype=float)
    assert len(swing_lines) == len(swings) == 2
    for line, color, (leg, liftoff, touchdown, path, _) in zip(swing_lines, colors, swings):
        assert liftoff.liftoff and touchdown.touchdown
        assert len(path) == len(line) >= 3                                  # both footholds and the air knots
        np.testing.assert_allclose(line, path, atol=1e-12)
        assert np.min(np.hypot(*(footholds - path[0]).T)) < 1e-9          # starts at the old foothold
        assert np.min(np.hypot(*(footholds - path[-1]).T)) < 1e-9         # ends at the new one
        assert np.hypot(*(path[-1] - path[0])) > 0.1                      # which is another one
        assert matplotlib.colors.to_hex(color).upper() == OKABE_ITO[leg]
    bases = np.array([k.base for _, _, k in plan.knots], dtype=float)
    assert len(base_lines) == 1
    np.testing.assert_allclose(base_lines[0], bases, atol=1e-12)
    assert "base path" in labels and any(label.startswith("swing path") for label in labels)
    # ghosts: the swinging leg at the midpoint of every interval of every swing (straight lines, common t) ...
    ends = [np.asarray(g, dtype=float) for g in ghosts]
    for leg, _, _, path, swing_bases in swings:
        for j in range(len(path) - 1):
            base, pad = (swing_bases[j] + swing_bases[j + 1]) / 2, (path[j] + path[j + 1]) / 2
            assert any(np.allclose(g, [base, pad], atol=1e-12) for g in ends), (leg, j)
    # ... and every ghost leg runs from a point of the base path to a foothold or a point of a swing path
    assert len(ends) > 2 * len(swings)
    for base, pad in ends:
        assert _distance_to_polyline(base, bases) < 1e-9
        assert (np.min(np.hypot(*(footholds - pad).T)) < 1e-9
                or min(_distance_to_polyline(pad, path) for *_, path, _ in swings) < 1e-9)


@pytest.mark.filterwarnings("error")          # e.g. constrained layout giving up under a legend wider than the figure
def test_a_wide_plan_is_drawn_in_rows_that_cover_it(tmp_path, monkeypatch):
    plan = solved("zigzag_30")[1]
    assert len(plan_figure.row_windows(plan)) == 1
    monkeypatch.setattr(plan_figure, "ROW_ASPECT", 0.8)
    windows = plan_figure.row_windows(plan)
    assert len(windows) >= 3
    bounds = regions.plan_bounds(plan)
    assert windows[0][0][0] == bounds.xmin and windows[-1][0][1] == bounds.xmax
    assert all(a[0][1] > b[0][0] for a, b in zip(windows, windows[1:]))    # consecutive rows overlap
    for _, _, knot in plan.knots:
        for x, y in (knot.com, knot.base, *knot.pads):
            assert any(x0 <= x <= x1 and y0 < y < y1 for (x0, x1), (y0, y1) in windows), (x, y)
    path = plan_figure.write_plan_figure(plan, tmp_path / "rows.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _drawn(plan):
    fig, ax = plt.subplots(figsize=(12, 5))
    draw_plan(plan, ax)
    fig.canvas.draw()
    return fig, ax


def test_legend_names_the_legs_the_dotted_lifting_leg_and_the_base():
    plan = solved("zigzag_30")[1]
    fig, ax = _drawn(plan)
    try:
        entries = {text.get_text(): handle for text, handle in zip(ax.get_legend().get_texts(),
                                                                   ax.get_legend().legend_handles)}
        poses = [line for line in ax.lines if line.get_gid() == plan_figure.POSE_LEG]
    finally:
        plt.close(fig)
    for leg, color in enumerate(OKABE_ITO):
        assert matplotlib.colors.to_hex(entries[f"leg {leg}"].get_color()).upper() == color
    dotted, = [h for label, h in entries.items() if label.startswith("lifting leg")]
    assert dotted.get_linestyle() == ":"
    base, = [h for label, h in entries.items() if label.startswith("base:")]
    assert base.get_marker() == "s"
    # the dotted legs drawn are exactly the lifting legs at the liftoff knots
    lifting = [(tuple(k.base), tuple(k.pads[plan.phases[p].swing_leg])) for p, _, k in plan.knots if k.liftoff]
    drawn = [tuple(map(tuple, line.get_xydata())) for line in poses if line.get_linestyle() == ":"]
    assert sorted(drawn) == sorted(lifting) and len(drawn) == 2


def _check_lift_labels(fig, axes, liftoffs):
    """Every liftoff is labelled once in some row, inside its axes, above the robot, no two labels overlapping."""
    renderer = fig.canvas.get_renderer()
    labels = []
    for ax in axes:
        frame = ax.get_window_extent(renderer)
        for text in ax.texts:
            if text.get_gid() == plan_figure.LIFT_LABEL:
                box = text.get_window_extent(renderer)
                assert frame.x0 <= box.x0 and box.x1 <= frame.x1 and box.y1 <= frame.y1, text.get_text()
                for line in ax.lines:                  # the robot's legs, paths and COM lie below the labels
                    if line.get_gid() in (plan_figure.POSE_LEG, plan_figure.SWING_PATH, plan_figure.BASE_PATH):
                        drawn = line.get_transform().transform_path(line.get_path())
                        assert not drawn.intersects_bbox(box, filled=False), (text.get_text(), line.get_gid())
                labels.append((ax, box, text.get_text()))
    for i, (ax, box, _) in enumerate(labels):
        assert not any(ax is other and box.overlaps(b) for other, b, _ in labels[i + 1:])
    assert sorted({t for _, _, t in labels}) == sorted({f"lift leg {leg}" for leg in liftoffs})


def test_lift_labels_are_readable_above_the_robot():
    plan = solved("zigzag_30")[1]
    fig, ax = _drawn(plan)
    try:
        _check_lift_labels(fig, [ax], [plan.phases[p].swing_leg for p, _, k in plan.knots if k.liftoff])
    finally:
        plt.close(fig)


@pytest.mark.slow
def test_a_long_plan_is_thinned_to_liftoff_poses(tmp_path):
    plan = solved("long_zigzag")[1]
    assert not plan_figure.is_detailed(plan)
    liftoffs = [g for g, (_, _, k) in enumerate(plan.knots) if k.liftoff]
    assert [g for g, _, _ in plan_figure.key_poses(plan)] == [0, *liftoffs, len(plan.knots) - 1]
    windows = plan_figure.row_windows(plan)
    fig, axes = plt.subplots(len(windows), 1, figsize=(10, 3.5 * len(windows)), squeeze=False)
    try:
        for ax, (xlim, ylim) in zip(axes[:, 0], windows):
            draw_plan(plan, ax, xlim, ylim, legend=False)
        fig.canvas.draw()
        bases = [line.get_xydata()[0] for line in axes[0, 0].lines if line.get_gid() == plan_figure.POSE_BASE]
        ghosts = [line for line in axes[0, 0].lines if line.get_gid() == "ghost_leg"]
        _check_lift_labels(fig, axes[:, 0], [plan.phases[plan.knots[g][0]].swing_leg for g in liftoffs])
    finally:
        plt.close(fig)
    assert len(bases) == len(liftoffs) + 2
    air_knots = sum(len(phase.knots) - 1 for phase in plan.phases if phase.kind == "swing")
    assert len(ghosts) == air_knots                  # only the swinging leg, at its air knots
    path = write_plan_figure(plan, tmp_path / "long.png")
    assert png_dpi(path) >= MIN_DPI
