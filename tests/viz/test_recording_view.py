"""What a recording shows, read back with rerun's own reader (`rerun.chunk.RrdReader`), blueprint included.

The colour key (static, labelled, shown without hovering, distinct colours, above the drawings), the regions
clipped to the box with the swing's cone apex and half-line top inside it, the blueprint (opens paused at
knot 0 on the plan's timeline, the curvature in its own plot, legends with room, the Ipopt plots apart and
their timeline said), the same leg colours in the world and the lambda plot, cost bars named by term, the
0-based phase panel, and the viewers started with analytics off for their own process only.
"""

import itertools

import numpy as np
import pytest

from models.sliding import sliding_cone, theta_max_from_tolerance
from models.stability import stable_region
from planner.plan.document import MARGINS
from planner.verify.knots import TOL, margin_text
from tests.viz.test_recording import plan, plan_rrd  # noqa: F401  (the module fixtures: the default plan, its .rrd)
from tests.viz.test_recording import blueprint, column, read_chunks, rows_by_time, views
from tests.viz.test_recording_timing import time_rows
from viz import entities as E
from viz import recording, regions, viewer

REGION_COLORS = (recording.ROBUST_COLOR, recording.STRIP_COLOR, recording.STABLE_COLOR, recording.CONE_REGION_COLOR)


def test_colour_key_is_static_labelled_shown_and_distinct(plan_rrd):
    chunks = read_chunks(plan_rrd)
    (chunk,) = chunks[E.LEGEND]
    assert chunk.is_static
    labels = column(chunk, "Points2D:labels")[0]
    assert labels == [label for _, label in recording.LEGEND]
    assert column(chunk, "Points2D:show_labels")[0] == [True]         # visible without hovering
    for label in ("robust region", "frictional strip", "stable region", "sliding cone", "leg 0", "leg 1", "leg 2"):
        assert label in labels
    colors = [color for color, _ in recording.LEGEND]
    assert len(set(colors)) == len(colors)
    for a, b in itertools.combinations(colors, 2):                     # told apart, not just different
        assert np.linalg.norm(np.subtract(a, b)) > 60, (a, b)
    drawn = {recording.ROBUST_COLOR, recording.STRIP_COLOR, recording.STABLE_COLOR, recording.CONE_REGION_COLOR,
             recording.CONE_COLOR, recording.FORCE_COLOR, recording.COM_COLOR, recording.BASE_COLOR,
             *recording.LEG_COLORS}
    assert drawn == set(colors)                                         # every drawing colour has its entry


def test_colour_key_sits_above_the_drawings_inside_the_view(plan, plan_rrd):
    box = regions.region_box(plan)
    (chunk,) = read_chunks(plan_rrd)[E.LEGEND]
    markers = np.array(column(chunk, "Points2D:positions")[0], dtype=float)
    (x_lo, x_hi), (y_lo, y_hi) = (views(blueprint(plan_rrd))["climb (gravity down)"]["bounds"][k]
                                  for k in ("x_range", "y_range"))
    assert np.all(markers[:, 1] > box.ymax)                            # no region line runs through it
    assert np.all((x_lo < markers[:, 0]) & (markers[:, 0] < x_hi))
    assert np.all((y_lo < -markers[:, 1]) & (-markers[:, 1] < y_hi))   # the view's bounds are y-flipped


def test_regions_are_clipped_to_the_box_with_the_cone_apex_and_half_line_top_inside(plan, plan_rrd):
    chunks = read_chunks(plan_rrd)
    box = regions.region_box(plan)
    top = regions.plan_bounds(plan)
    assert box.ymax > top.ymax                                          # raised for the swings' tops
    for entity in (E.ROBUST, E.STRIP, E.STABLE, E.SLIDING_CONE):
        for g, strips in rows_by_time(chunks, entity, E.KNOT_TIMELINE, "LineStrips2D:strips").items():
            for strip in strips or []:
                points = np.array(strip, dtype=float)
                assert np.all(points >= [box.xmin - 1e-5, box.ymin - 1e-5]), (entity, g)
                assert np.all(points <= [box.xmax + 1e-5, box.ymax + 1e-5]), (entity, g)
                for a, b in zip(points[:-1], points[1:]):               # no cut of the clipping is drawn
                    assert not (np.allclose([a[1], b[1]], box.ymax, atol=1e-5)
                                or np.allclose([a[1], b[1]], box.ymin, atol=1e-5)), (entity, g)
    stable = rows_by_time(chunks, E.STABLE, E.KNOT_TIMELINE, "LineStrips2D:strips")
    cones = rows_by_time(chunks, E.SLIDING_CONE, E.KNOT_TIMELINE, "LineStrips2D:strips")
    tolerance = plan.scenario["stability"]["sliding_tolerance"]
    liftoffs = [g for g, (_, _, knot) in enumerate(plan.knots) if knot.liftoff]
    assert len(liftoffs) == 2
    for g in liftoffs:
        knot = plan.knots[g][2]
        contacts = regions.contacts_of(knot)
        y_max = stable_region(contacts).y_max
        (line,) = stable[g]
        assert max(p[1] for p in line) == pytest.approx(y_max, abs=1e-5)   # the half-line's own top, not a cut
        apex = sliding_cone(contacts, knot.com, theta_max_from_tolerance(contacts, knot.com, tolerance)).apex
        (cone,) = cones[g]
        np.testing.assert_allclose(cone[1], apex, atol=1e-5)


def test_blueprint_opens_paused_at_knot_0_with_the_curvature_apart(plan, plan_rrd):
    bp = blueprint(plan_rrd)
    assert bp["time_panel"]["TimePanelBlueprint:play_state"] == [1]            # paused
    assert bp["time_panel"]["TimePanelBlueprint:timeline"] == [E.TIME_TIMELINE]
    chunks = read_chunks(plan_rrd)
    phase_times = rows_by_time(chunks, E.PHASE, E.KNOT_TIMELINE, "TextDocument:text")
    assert min(phase_times) == 0 and phase_times[0][0].startswith("### phase 0 (of 5)")
    shown = views(bp)
    (tabs,) = [entry for entry in bp.values() if entry.get("ContainerBlueprint:active_tab")]
    (active,) = tabs["ContainerBlueprint:active_tab"]
    assert bp[active]["ViewBlueprint:display_name"] == ["margins [-]"]            # the margins on show
    assert shown["liftoff curvature"]["origin"] == E.CURVATURE
    assert shown["margins [-]"]["origin"] == E.MARGINS_EQUILIBRIUM
    assert shown["margins [m]"]["origin"] == E.MARGINS_GEOMETRY
    curvature = {e for e in chunks if e.startswith(E.CURVATURE + "/")}
    assert curvature == {E.KAPPA_G, f"{E.CURVATURE}/liftoff_curvature"}
    assert not any(e.startswith(E.MARGINS) and "curvature" in e for e in chunks)
    plotted = {e.rsplit("/", 1)[1] for e in chunks if e.startswith(E.MARGINS + "/")}
    assert plotted == set(MARGINS) - {"liftoff_curvature"}
    assert set(recording.EQUILIBRIUM_MARGINS) <= set(MARGINS)


@pytest.mark.parametrize("name, origin", [("margins [-]", E.MARGINS_EQUILIBRIUM), ("margins [m]", E.MARGINS_GEOMETRY),
                                          ("liftoff curvature", E.CURVATURE), ("lambdas", E.LAMBDAS),
                                          ("predicted sliding", E.SLIDING), ("inertial p(t) [-]", E.INERTIAL_P)])
def test_plot_ranges_leave_the_legend_room_above_the_data(plan_rrd, name, origin):
    """The legend sits top left; the y range holds every value of the plot below a band of the legend's height."""
    chunks = read_chunks(plan_rrd)
    view = views(blueprint(plan_rrd))[name]
    assert view["origin"] == origin and view["legend"] == 1              # Corner2D LeftTop
    (lo, hi) = view["range"]
    series = [e for e in chunks if e.startswith(origin + "/") and any(not c.is_static for c in chunks[e])]
    values = [v[0] for e in series for v in rows_by_time(chunks, e, E.KNOT_TIMELINE, "Scalars:scalars").values()]
    values += [v[0] for e in series for _, v in time_rows(chunks, e, "Scalars:scalars")]
    assert values
    entries = len(series)
    legend = min(recording.LEGEND_ROW * entries + 0.05, 0.7)
    assert lo <= min(values) and max(values) <= hi - legend * (hi - lo) + 1e-9


def test_leg_colours_are_the_same_in_the_world_and_the_plots(plan_rrd):
    chunks = read_chunks(plan_rrd)
    for leg, color in enumerate(recording.LEG_COLORS):
        (style,) = [c for c in chunks[f"{E.LAMBDAS}/leg{leg}"] if c.is_static]
        rgba = column(style, "SeriesLines:colors")[0][0]
        assert rgba == int.from_bytes(bytes([*color, 255]), "big")
        assert column(style, "SeriesLines:names")[0] == [f"leg {leg}"]
    pads = rows_by_time(chunks, E.PADS, E.KNOT_TIMELINE, "Points2D:colors")
    assert pads[0] == [int.from_bytes(bytes([*c, 255]), "big") for c in recording.LEG_COLORS]


def test_cost_bars_are_named_by_their_terms(plan, plan_rrd):
    chunks = read_chunks(plan_rrd)
    bars = {e.rsplit("/", 1)[1]: chunks[e][0] for e in chunks if e.startswith(E.COST + "/")}
    assert list(bars) == list(plan.cost_terms)
    colors = set()
    for i, (name, term) in enumerate(plan.cost_terms.items()):
        assert bars[name].is_static
        assert np.ravel(column(bars[name], "BarChart:values")[0][0]["buffer"])[0] == pytest.approx(term["weighted"])
        colors.add(column(bars[name], "BarChart:color")[0][0])
    assert len(colors) == len(bars)


def test_phase_panel_counts_from_zero(plan):
    last = len(plan.knots) - 1
    p, i, _ = plan.knots[last]
    text = recording.phase_markdown(plan, last, p, i)
    assert text.startswith(f"### phase {len(plan.phases) - 1} (of {len(plan.phases)})")
    assert f"knot {i} (of {len(plan.phases[p].knots)}), plan knot {last} (of {len(plan.knots)})" in text
    liftoff = next(g for g, (_, _, k) in enumerate(plan.knots) if k.liftoff)
    text = recording.phase_markdown(plan, liftoff, *plan.knots[liftoff][:2])
    assert "| liftoff_curvature |" in text and "value kappa_G = " in text


def test_viewers_get_analytics_off_for_their_process_only(monkeypatch, tmp_path):
    """Every rerun process we start runs with rerun's own per-process switch (CI set, no FORCE_RERUN_ANALYTICS);
    a real server started so reads and writes no rerun configuration under the user's home."""
    monkeypatch.setenv("FORCE_RERUN_ANALYTICS", "1")
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    env = viewer.viewer_environment()
    assert env["CI"] == "1" and "FORCE_RERUN_ANALYTICS" not in env
    with viewer.WebViewer() as server:
        assert server.url.startswith(f"http://{viewer.HOST}:")
    assert list(tmp_path.iterdir()) == []


def test_series_break_where_their_value_does_not_apply(plan, plan_rrd):
    """A margin that is null at a knot, and a swinging leg's lambda, are cleared there (a gap in the plot, not
    a line drawn across the swing)."""
    chunks = read_chunks(plan_rrd)
    for entity, applies in ((f"{E.LAMBDAS}/leg0", lambda k: 0 in [c.leg for c in k.contacts]),
                            (f"{E.MARGINS_EQUILIBRIUM}/three_leg_lambda",
                             lambda k: k.margins["three_leg_lambda"] is not None)):
        cleared = set(rows_by_time(chunks, entity, E.KNOT_TIMELINE, "Clear:is_recursive"))
        valued = set(rows_by_time(chunks, entity, E.KNOT_TIMELINE, "Scalars:scalars"))
        expected = {g for g, (_, _, knot) in enumerate(plan.knots) if applies(knot)}
        assert valued == expected and cleared == set(range(len(plan.knots))) - expected, entity
        assert cleared                                          # the default plan swings leg 0


def test_summary_panel_reads_the_smallest_margin_as_the_cli_summary_does(plan):
    worst = plan.worst_margin()
    line = next(line for line in recording.summary_markdown(plan).splitlines() if line.startswith("smallest margin"))
    assert line.startswith(f"smallest margin: {worst['name']} {margin_text(worst['value'])} ")
    assert ("0 at its bound" in line) == (abs(worst["value"]) <= TOL)
