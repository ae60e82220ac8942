"""Rimon et al. Fig. 10 (viz.figure_maneuver): the 3-2-3 maneuver of the default scenario, drawn from a real
plan: one panel per key posture, each from the plan's own knot, and `climb figures` writes it."""

import dataclasses

import matplotlib.pyplot as plt
import numpy as np

from planner.cli import main
from tests.figure_checks import MIN_DPI, png_dpi, png_size
from tests.planning import solved
from viz import figure_maneuver
from viz.figure_maneuver import maneuver_figure, maneuver_panels


def _expected_postures(plan):
    """Independent of viz: (kind, plan knot) of the paper's postures, from the phases alone."""
    starts = np.cumsum([0] + [len(phase.knots) for phase in plan.phases])
    out = [("stance", 0)]
    for p, phase in enumerate(plan.phases):
        if phase.kind == "swing":
            out += [("liftoff", starts[p]), ("swing", None), ("touchdown", starts[p + 1])]
    return out + [("stance", starts[-1] - 1)]


def test_the_default_scenario_gives_the_papers_eight_panels():
    plan = solved("zigzag_30")[1]
    panels = maneuver_panels(plan)
    assert [p.letter for p in panels] == list("abcdefgh")
    knots = [k for _, _, k in plan.knots]
    for panel, (kind, g) in zip(panels, _expected_postures(plan), strict=True):
        assert panel.kind == kind
        if kind == "swing":
            liftoff, touchdown = panel.knots[0], panel.knots[-1]
            assert knots[liftoff].liftoff and knots[touchdown].touchdown
            assert panel.knots == tuple(range(liftoff, touchdown + 1)) and liftoff < panel.g < touchdown
            assert len(knots[panel.g].contacts) == 2                    # an air knot: two legs carry the robot
        else:
            assert panel.g == g
        assert knots[panel.g].liftoff == (kind == "liftoff") and knots[panel.g].touchdown == (kind == "touchdown")
        assert panel.caption.startswith(f"({panel.letter}) plan knot {panel.g} ")
    assert [p.leg for p in panels if p.kind == "swing"] == [ph.swing_leg for ph in plan.phases if ph.kind == "swing"]


def test_every_panel_draws_the_plans_com_legs_and_swing():
    plan = solved("zigzag_30")[1]
    knots = [k for _, _, k in plan.knots]
    panels = maneuver_panels(plan)
    fig = maneuver_figure(plan)
    try:
        axes = [ax for ax in fig.axes if ax.get_visible()]
        legend = [t.get_text() for t in fig.legends[0].get_texts()]
        assert len(axes) == len(panels)
        for ax, panel in zip(axes, panels):
            knot = knots[panel.g]
            assert ax.get_title(loc="left") == panel.caption
            assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "y [m]"
            com, = [line.get_xydata() for line in ax.lines if line.get_gid() == figure_maneuver.COM]
            np.testing.assert_allclose(com, [knot.com], atol=1e-12)
            legs = [line.get_xydata() for line in ax.lines if line.get_gid() == "pose_leg"]
            np.testing.assert_allclose(legs, [[knot.base, pad] for pad in knot.pads], atol=1e-12)
            dotted = [line.get_linestyle() == ":" for line in ax.lines if line.get_gid() == "pose_leg"]
            assert dotted == [panel.kind == "liftoff" and leg == panel.leg for leg in range(len(knot.pads))]
            paths = [line.get_xydata() for line in ax.lines if line.get_gid() == figure_maneuver.COM_PATH]
            if panel.kind == "swing":
                np.testing.assert_allclose(paths, [[knots[g].com for g in panel.knots]], atol=1e-12)
                assert any(t.get_text().startswith("slide ≤ ") for t in ax.texts)
            else:
                assert paths == []
    finally:
        plt.close(fig)
    for entry in ("leg 0", "leg 1", "leg 2", "COM", "friction cone", "contact force (weight alone)"):
        assert entry in legend
    assert any("E^S" in e for e in legend) and any("A(" in e for e in legend)


def test_climb_figures_plans_the_default_scenario_and_writes_fig10(tmp_path, capsys):
    assert main(["figures", "--only", "rimon_fig10", "-o", str(tmp_path)]) == 0
    path = tmp_path / "rimon_fig10.png"
    streams = capsys.readouterr()
    assert streams.out == "" and streams.err.strip() == f"rimon_fig10 written to {path}"
    assert [p.name for p in tmp_path.iterdir()] == ["rimon_fig10.png"]
    assert png_dpi(path) >= MIN_DPI
    width, height = png_size(path)
    assert width >= 1500 and height >= 1500


def test_a_plan_cut_off_in_a_swing_ends_with_that_swing():
    plan = solved("zigzag_30")[1]
    cut = dataclasses.replace(plan, phases=plan.phases[:2])          # stance, then the first swing
    panels = maneuver_panels(cut)
    assert [p.kind for p in panels] == ["stance", "liftoff", "swing"]
    assert panels[-1].knots[-1] == len(cut.knots) - 1
    plt.close(maneuver_figure(cut))
