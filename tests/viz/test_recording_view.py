"""What a recording shows, read back with rerun's own reader (`rerun.chunk.RrdReader`), blueprint included.

The colour key and the friction bar (static, labelled in dark text shown without hovering, distinct colours,
right of the frame), every shown label readable (WCAG contrast), the view framing the robot and the terrain,
the regions clipped to the frame and closed on it, the blueprint (opens paused at knot 0 on the plan's timeline,
the curvature in its own plot, legends with room, the Ipopt plots apart and their timeline said), the same leg
colours in the world and the lambda plot, cost bars named by term, the 0-based phase panel, and the viewers
started with analytics off for their own process only. The fills and the palette: tests/viz/test_palette.py.
"""

import itertools

import numpy as np
import pytest

from models.stability import stable_region
from planner.plan.document import MARGINS
from planner.verify.knots import TOL, margin_text
from tests.viz.test_recording import plan, plan_rrd  # noqa: F401  (the module fixtures: the default plan, its .rrd)
from tests.viz.test_recording import blueprint, column, read_chunks, rows_by_time, views
from tests.viz.test_recording_timing import time_rows
from viz import entities as E
from viz import recording, regions, viewer



def test_colour_key_is_static_labelled_shown_and_distinct(plan_rrd):
    chunks = read_chunks(plan_rrd)
    (chunk,) = chunks[E.LEGEND]
    assert chunk.is_static
    assert column(chunk, "Points2D:labels")[0] == [label for _, label in recording.LEGEND]
    (names,) = chunks[E.LEGEND_LABELS]                                  # the names, in dark text, shown
    labels = column(names, "Points2D:labels")[0]
    assert labels == [label for _, label in recording.LEGEND]
    assert column(names, "Points2D:show_labels")[0] == [True]          # visible without hovering
    assert contrast(unpack(column(names, "Points2D:colors")[0][0])) >= 7.0
    for label in ("robust region", "frictional strip", "stable region", "sliding cone", "leg 0", "leg 1", "leg 2"):
        assert label in labels
    colors = [unpack(c) for c in column(chunk, "Points2D:colors")[0]]
    assert colors == [color for color, _ in recording.LEGEND]
    for a, b in itertools.combinations(colors, 2):                     # told apart, not just different
        assert np.linalg.norm(np.subtract(a, b)) > 60, (a, b)


def unpack(rgba):
    """(r, g, b) of rerun's packed 0xRRGGBBAA colour."""
    return tuple(rgba.to_bytes(4, "big")[:3])


def luminance(rgb):
    """WCAG 2 relative luminance of an sRGB colour (0-255)."""
    c = np.asarray(rgb, dtype=float) / 255.0
    c = np.where(c <= 0.03928, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return float(c @ [0.2126, 0.7152, 0.0722])


LABEL_BACKGROUND = (239, 239, 239)      # rerun 0.41 light label box, as measured on its screenshots


def contrast(rgb, background=LABEL_BACKGROUND):
    """WCAG 2 contrast ratio of text ``rgb`` on ``background`` (4.5 is enough for small text, 7 is good)."""
    lighter, darker = sorted((luminance(rgb), luminance(background)), reverse=True)
    return (lighter + 0.05) / (darker + 0.05)


def test_every_label_shown_in_the_world_reads_on_its_box(plan_rrd):
    """A label takes its entity's colour: every entity of the world view that shows its labels (the key's names,
    the friction bar's values, the COM, the pads' "leg i (swinging)") has text of WCAG contrast 4.5 or more."""
    chunks = read_chunks(plan_rrd)
    checked = set()
    for entity, group in chunks.items():
        if not entity.startswith(E.WORLD + "/"):
            continue
        for chunk in group:
            names = chunk.to_record_batch().schema.names
            kind = next((n.split(":")[0] for n in names if n.endswith(":labels")), None)
            hidden = f"{kind}:show_labels" in names and column(chunk, f"{kind}:show_labels")[0] == [False]
            if kind is None or hidden:
                continue
            for row in column(chunk, f"{kind}:colors"):
                for rgba in row or []:
                    assert contrast(unpack(rgba)) >= 4.5, (entity, unpack(rgba))
            checked.add(entity)
    assert {E.LEGEND_LABELS, E.FRICTION_TICKS, E.COM, E.PADS} <= checked


def test_colour_key_and_friction_bar_sit_right_of_the_frame_inside_the_view(plan, plan_rrd):
    box = recording.view_box(plan)
    chunks = read_chunks(plan_rrd)
    (x_lo, x_hi), (y_lo, y_hi) = (views(blueprint(plan_rrd))["climb (gravity down)"]["bounds"][k]
                                  for k in ("x_range", "y_range"))
    markers = np.array(column(chunks[E.LEGEND][0], "Points2D:positions")[0], dtype=float)
    bar = np.concatenate([np.array(s, dtype=float) for s in column(chunks[E.FRICTION_KEY][0], "LineStrips2D:strips")[0]])
    for points in (markers, bar):
        assert np.all(points[:, 0] > box.xmax)                        # no region or terrain runs through it
        assert np.all((x_lo < points[:, 0]) & (points[:, 0] < x_hi))
        assert np.all((y_lo < -points[:, 1]) & (-points[:, 1] < y_hi))   # the view's bounds are y-flipped
    (frame,) = column(chunks[E.FRAME][0], "LineStrips2D:strips")[0]
    frame = np.array(frame, dtype=float)
    np.testing.assert_allclose(frame.min(axis=0), [box.xmin, box.ymin], atol=1e-5)
    np.testing.assert_allclose(frame.max(axis=0), [box.xmax, box.ymax], atol=1e-5)
    (terrain,) = chunks[E.TERRAIN]
    for strip in column(terrain, "LineStrips2D:strips")[0]:           # the terrain stops at the frame
        points = np.array(strip, dtype=float)
        assert np.all((points[:, 0] >= box.xmin - 1e-5) & (points[:, 0] <= box.xmax + 1e-5))


def test_friction_bar_marks_the_terrain_values_in_the_terrain_colours(plan, plan_rrd):
    """The bar's colours run from the ice colour to the grip colour; the terrain's friction values are marked by
    dark ticks across the bar (a run of close values by one at each end), each at the height where the bar has
    the colour of the terrain's segments, and named by a label."""
    chunks = read_chunks(plan_rrd)
    (bar,) = chunks[E.FRICTION_KEY]
    strips = [np.array(s, dtype=float) for s in column(bar, "LineStrips2D:strips")[0]]
    colors = [unpack(c) for c in column(bar, "LineStrips2D:colors")[0]]
    steps = [(s, c) for s, c in zip(strips, colors) if len(s) == 2 and s[0, 0] == s[1, 0]]   # the bar's pieces
    ticks = [(a, b) for s in strips for a, b in zip(s[:-1], s[1:]) if a[1] == b[1]]           # across it
    assert steps and ticks
    (terrain,) = chunks[E.TERRAIN]
    segment_colors = [unpack(c) for c in column(terrain, "LineStrips2D:colors")[0]]
    for a, _ in ticks:
        (step_color,) = [c for s, c in steps if min(s[:, 1]) <= a[1] <= max(s[:, 1])][:1]
        closest = min(segment_colors, key=lambda c: np.linalg.norm(np.subtract(c, step_color)))
        assert np.linalg.norm(np.subtract(closest, step_color)) < 12, (a, step_color, closest)
    mu = plan.scenario["terrain"]["mu"]
    labels = column(chunks[E.FRICTION_TICKS][0], "Points2D:labels")[0]
    assert any(f"mu {min(mu):g}" in label for label in labels)


def test_close_friction_values_share_one_label():
    assert recording.mu_groups([0.485, 0.5, 0.55, 0.6, 0.765, 0.8, 0.95]) == [[0.485, 0.5, 0.55, 0.6], [0.765, 0.8],
                                                                              [0.95]]


def test_regions_are_clipped_to_the_frame_and_closed_on_it(plan, plan_rrd):
    """Every region's outline lies in the frame and draws no cut of the clipping (the frame, drawn, closes the
    region there); the stable half-line at a liftoff keeps its own top when that is inside the frame."""
    chunks = read_chunks(plan_rrd)
    box = recording.view_box(plan)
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
    liftoffs = [g for g, (_, _, knot) in enumerate(plan.knots) if knot.liftoff]
    assert len(liftoffs) == 2
    for g in liftoffs:
        (line,) = stable[g]
        top = stable_region(regions.contacts_of(plan.knots[g][2])).y_max
        assert max(p[1] for p in line) == pytest.approx(min(top, box.ymax), abs=1e-5)


def test_view_frames_the_robot_and_the_terrain_under_it(plan, plan_rrd):
    """The frame holds every body of every knot with at most its margin of air above the highest one (no empty
    sky), and the view's bounds hold the frame and the key with little to spare."""
    box = recording.view_box(plan)
    bodies = np.array([p for _, _, k in plan.knots for p in (k.com, k.base, *k.pads)], dtype=float)
    assert np.all(bodies >= [box.xmin, box.ymin]) and np.all(bodies <= [box.xmax, box.ymax])
    assert box.ymax - bodies[:, 1].max() <= 0.4 + 1e-9
    vertices = np.array(plan.scenario["terrain"]["vertices"], dtype=float)
    lowest = np.interp(np.linspace(box.xmin, box.xmax, 200), *vertices.T).min()
    assert 0 < lowest - box.ymin <= 0.2                                 # a strip of ground, not half the view
    (x_lo, x_hi), (y_lo, y_hi) = (views(blueprint(plan_rrd))["climb (gravity down)"]["bounds"][k]
                                  for k in ("x_range", "y_range"))
    assert x_lo <= box.xmin and -y_hi <= box.ymin and box.ymax <= -y_lo
    assert (x_hi - x_lo) <= 1.5 * (box.xmax - box.xmin) and (y_hi - y_lo) <= 1.1 * (box.ymax - box.ymin)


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
    """Each leg's line in the world has the colour of its lambda series; its pad the same hue, darker."""
    chunks = read_chunks(plan_rrd)
    legs = rows_by_time(chunks, E.LEGS, E.KNOT_TIMELINE, "LineStrips2D:colors")[0]       # knot 0: all loaded
    pads = rows_by_time(chunks, E.PADS, E.KNOT_TIMELINE, "Points2D:colors")[0]
    for leg, (line, pad) in enumerate(zip(legs, pads)):
        (style,) = [c for c in chunks[f"{E.LAMBDAS}/leg{leg}"] if c.is_static]
        assert column(style, "SeriesLines:colors")[0][0] == line
        assert column(style, "SeriesLines:names")[0] == [f"leg {leg}"]
        line_rgb, pad_rgb = np.array(unpack(line), dtype=float), np.array(unpack(pad), dtype=float)
        assert np.linalg.norm(pad_rgb / pad_rgb.sum() - line_rgb / line_rgb.sum()) < 0.02     # the same hue
        assert luminance(pad_rgb) < luminance(line_rgb)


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


def logged_picture(chunks, entity, g=None):
    """``(alpha (height, width) in 0-1, pixel -> world)`` of the picture at ``entity`` (at knot ``g``, or static),
    placed by the entity's own static transform as rerun places it: pixel (u, v) at translation + scale (u, v)."""
    import io

    import matplotlib.image

    static = [c for c in chunks[entity] if c.is_static]
    (placed,) = [c for c in static if "Transform3D:translation" in c.to_record_batch().schema.names]
    translation = np.ravel(column(placed, "Transform3D:translation")[0])[:2].astype(float)
    scale = np.ravel(column(placed, "Transform3D:scale")[0])[:2].astype(float)
    if g is None:
        (chunk,) = [c for c in static if "EncodedImage:blob" in c.to_record_batch().schema.names]
        blob = column(chunk, "EncodedImage:blob")[0][0]
    else:
        blob = rows_by_time(chunks, entity, E.KNOT_TIMELINE, "EncodedImage:blob")[g][0]
    alpha = matplotlib.image.imread(io.BytesIO(bytes(blob)), format="png")[..., 3]
    return alpha, lambda u, v: translation + scale * np.array([u, v], dtype=float)


def clear_pixels(alpha, step=7, margin=2):
    """``[(u, v, opaque)]`` on a coarse grid of pixel centres, leaving out those within ``margin`` pixels of an edge of
    the picture's shape (whose cell straddles the region's boundary)."""
    out = []
    for v in range(margin, alpha.shape[0] - margin, step):
        for u in range(margin, alpha.shape[1] - margin, step):
            around = alpha[v - margin:v + margin + 1, u - margin:u + margin + 1] > 0
            if around.all() or not around.any():
                out.append((u, v, bool(around.all())))
    return out


def test_robust_fill_covers_the_points_the_lp_holds_against_the_whole_box(plan, plan_rrd):
    """The robust region's fill, as rerun lays it out, is the robust region of the knot's stance: each clearly
    filled or clearly empty point agrees with the equilibrium LP at the four box vertices (no region code)."""
    from models import Contact, WrenchBox
    from models.equilibrium import equilibrium_multipliers

    chunks = read_chunks(plan_rrd)
    wrenches = WrenchBox(tuple(plan.disturbance["p"]), tuple(plan.disturbance["q"])).vertices()
    for g in (0, 4, 9):                                        # three-leg stance, liftoff, touchdown
        knot = plan.knots[g][2]
        contacts = [Contact(c.point, c.normal, c.mu, np.inf if c.pad_curvature is None else c.pad_curvature)
                    for c in knot.contacts]
        alpha, world = logged_picture(chunks, f"{E.ROBUST}/{E.FILL}", g)
        points = clear_pixels(alpha, step=23)
        assert sum(opaque for *_, opaque in points) >= 10 and sum(not o for *_, o in points) >= 10, g
        for u, v, opaque in points:
            x = world(u + 0.5, v + 0.5)
            held = all(equilibrium_multipliers(contacts, x, w) is not None for w in wrenches)
            assert held == opaque, (g, x, held)


def test_ground_covers_exactly_what_lies_under_the_terrain(plan, plan_rrd):
    """The opaque ground picture hides the regions below the surface and nothing above it."""
    alpha, world = logged_picture(read_chunks(plan_rrd), E.GROUND)
    vertices = np.array(plan.scenario["terrain"]["vertices"], dtype=float)
    points = clear_pixels(alpha)
    assert {opaque for *_, opaque in points} == {True, False}
    for u, v, opaque in points:
        x, y = world(u + 0.5, v + 0.5)
        assert (y < np.interp(x, *vertices.T)) == opaque, (x, y)
