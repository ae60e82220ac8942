"""One palette: the colours the PNG figures draw with (read from their matplotlib artists) and the colours the .rrd
recording holds (read back with `rerun.chunk.RrdReader`, its pictures decoded by matplotlib) are the same for
the same thing, and no colour stands for two things across them (the robust region was yellow in the plan figure
and blue in rerun; reddish purple was the COM path in one and the stable region in the other).
"""

import io

import matplotlib
import matplotlib.image
import numpy as np
import pytest
from matplotlib.colors import to_rgba

from tests.viz.test_recording import plan, plan_rrd  # noqa: F401  (the module fixtures: the default plan, its .rrd)
from tests.viz.test_recording import column, read_chunks, rows_by_time
from viz import entities as E
from viz import figure_maneuver, plan_figure

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rgba(packed):
    """rerun's packed 0xRRGGBBAA colour as a matplotlib RGBA tuple in 0-1."""
    return tuple(b / 255 for b in packed.to_bytes(4, "big"))


def picture_colors(blob):
    """The distinct RGBA colours (0-1) of the non-transparent pixels of a PNG picture logged in the recording."""
    pixels = matplotlib.image.imread(io.BytesIO(bytes(blob)), format="png").reshape(-1, 4)
    return {tuple(np.round(p, 3)) for p in pixels[pixels[:, 3] > 0]}


def recording_colors(plan, chunks):
    """``{thing: {RGBA}}``: every colour the recording draws each thing with, at the knots where it is drawn."""
    def rows(entity, component, timeline=E.KNOT_TIMELINE):
        return [v for v in rows_by_time(chunks, entity, timeline, component).values() if v]

    def strokes(entity, component="LineStrips2D:colors"):
        return {rgba(c) for row in rows(entity, component) for c in row}

    def fills(entity):
        return set().union(*(picture_colors(row[0]) for row in rows(f"{entity}/{E.FILL}", "EncodedImage:blob")))
    loaded = rows_by_time(chunks, E.LEGS, E.KNOT_TIMELINE, "LineStrips2D:colors")[0]       # knot 0: no swing
    (terrain,) = chunks[E.TERRAIN]
    (ground,) = [c for c in chunks[E.GROUND] if "EncodedImage:blob" in c.to_record_batch().schema.names]
    return {"robust fill": fills(E.ROBUST), "robust outline": strokes(E.ROBUST),
            "stable fill": fills(E.STABLE), "stable outline": strokes(E.STABLE),
            "sliding cone fill": fills(E.SLIDING_CONE), "sliding cone outline": strokes(E.SLIDING_CONE),
            "friction cones": strokes(E.CONES), "forces": strokes(E.FORCES, "Arrows2D:colors"),
            "COM": strokes(E.COM, "Points2D:colors") | strokes(E.COM_PATH),
            "base": strokes(E.BASE, "Boxes2D:colors") | strokes(E.BASE_PATH),
            **{f"leg {leg}": {rgba(c)} for leg, c in enumerate(loaded)},
            **{f"terrain segment {int(i)}": {rgba(c)} for i, c in zip(column(terrain, "LineStrips2D:class_ids")[0],
                                                                      column(terrain, "LineStrips2D:colors")[0])},
            "ground": picture_colors(column(ground, "EncodedImage:blob")[0][0])}


def by_gid(fig, gid):
    return [a for ax in fig.axes for a in ax.get_children() if a.get_gid() == gid]


def rounded(color, alpha=None):
    return tuple(np.round(to_rgba(color, alpha), 3))


def figure_colors(plan):
    """``{thing: {RGBA}}``: every colour the plan figure and Fig. 10 draw each thing with (their artists)."""
    figure, ax = plt.subplots()
    maneuver = figure_maneuver.maneuver_figure(plan)
    try:
        plan_figure.draw_plan(plan, ax)
        robust = by_gid(figure, plan_figure.ROBUST)
        poses = by_gid(figure, plan_figure.POSE_LEG)
        stable = by_gid(maneuver, figure_maneuver.STABLE_REGION)
        cone = by_gid(maneuver, figure_maneuver.SLIDING_CONE)
        legs = len(plan.knots[0][2].pads)
        things = {"robust fill": {rounded(p.get_facecolor()) for p in robust},
                  "robust outline": {rounded(p.get_edgecolor()) for p in robust},
                  "stable fill": {rounded(p.get_facecolor()) for p in stable if hasattr(p, "get_facecolor")},
                  "stable outline": {rounded(p.get_edgecolor() if hasattr(p, "get_edgecolor") else p.get_color())
                                     for p in stable},
                  "sliding cone fill": {rounded(p.get_facecolor()) for p in cone},
                  "sliding cone outline": {rounded(p.get_edgecolor()) for p in cone},
                  "friction cones": {rounded(p.get_edgecolor()) for p in by_gid(maneuver, figure_maneuver.FRICTION_CONE)},
                  "forces": {rounded(a.arrow_patch.get_edgecolor()) for a in by_gid(maneuver, figure_maneuver.FORCE)},
                  "COM": {rounded(line.get_color()) for line in by_gid(figure, plan_figure.COM_PATH)}
                  | {rounded(line.get_color()) for line in by_gid(maneuver, figure_maneuver.COM_PATH)}
                  | {rounded(line.get_markerfacecolor()) for line in by_gid(maneuver, figure_maneuver.COM)},
                  "base": {rounded(line.get_markeredgecolor(), 1.0) for line in by_gid(figure, plan_figure.POSE_BASE)}
                  | {rounded(line.get_color(), 1.0) for line in by_gid(figure, plan_figure.BASE_PATH)},
                  **{f"leg {leg}": {rounded(line.get_color(), 1.0) for line in poses[leg::legs]}
                     for leg in range(legs)},
                  **{f"terrain segment {i}": {rounded(line.get_color())}
                     for i, line in enumerate(by_gid(figure, plan_figure.TERRAIN))},
                  "ground": {rounded(p.get_facecolor()) for p in by_gid(figure, plan_figure.GROUND)}}
    finally:
        plt.close(figure)
        plt.close(maneuver)
    return things


@pytest.fixture(scope="module")
def colors(plan, plan_rrd):
    return recording_colors(plan, read_chunks(plan_rrd)), figure_colors(plan)


def test_the_figures_and_the_recording_draw_each_thing_in_one_and_the_same_colour(colors):
    """The terrain segments compared are those in the rerun view's frame (the figure draws the whole terrain)."""
    logged, drawn = colors
    segments = {thing for thing in logged if thing.startswith("terrain")}
    assert segments and segments <= drawn.keys()
    assert logged.keys() == drawn.keys() - ({thing for thing in drawn if thing.startswith("terrain")} - segments)
    for thing in logged:
        assert len(logged[thing]) == 1 and len(drawn[thing]) == 1, (thing, logged[thing], drawn[thing])
        np.testing.assert_allclose(*logged[thing], *drawn[thing], atol=2.5 / 255, err_msg=thing)


def test_no_colour_stands_for_two_things(colors):
    """Across both pictures a colour (RGB, whatever its opacity) names one thing, a region's fill and outline
    being one thing; the terrain's segments share the friction scale."""
    def kind(thing):
        return "terrain" if thing.startswith("terrain") else thing.replace(" fill", "").replace(" outline", "")
    meaning = {}
    for pictures in colors:
        for thing, found in pictures.items():
            for color in found:
                meaning.setdefault(tuple(np.round(color[:3], 2)), set()).add(kind(thing))
    shared = {color: things for color, things in meaning.items() if len(things) > 1}
    assert not shared, shared
