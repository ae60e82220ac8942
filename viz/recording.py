"""Log a `Plan` to a rerun recording along the `knot` timeline, in the fixed tree of `viz.entities`.

Static: the y-flip of `world` (gravity down the screen), the terrain (friction as colour, segment
ids as labels; a measured profile's points as dots, `TERRAIN_POINTS`) over the solid ground, the frame the
view shows (`view_box`: the robot and the terrain under it), right of it the colour key (`LEGEND`, labelled
markers) and the friction colour bar, the plan summary, the weighted cost terms (a bar per term) and every series' colour and name. Per knot: the robot (base and its
path, legs, pads, COM and its path), during a swing and at its touchdown the swinging pad's whole
path (liftoff foothold, air knots, touchdown foothold; cleared at the other knots), the supporting
contacts' friction cones and nominal forces, the regions of `viz.regions` clipped to the frame
(`view_box`) and filled (`viz.raster`), the margins, lambdas, kappa_G and predicted sliding (a gap where one does
not apply), and a text on the phase (0-based). Paths are polylines through the knots: the
plan's motion model puts every body on a straight line between consecutive knots (planner/plan/motion.py).

A timed plan (``plan.trajectory`` not None) also gets the `time` timeline [s], so playback on it runs
at real speed: the base, legs, pads and COM at every trajectory sample (sent as columns; a leg whose
pad is off its foothold pale, as the swinging leg at the knots), the inertial p(t) and q(t) of the
samples with the disturbance box (and, with an external part, the inertial budget: box minus
external) as constant lines, and every other per-knot entity at its knot's instant (the cumulative
interval durations, `knot_times`). The robot's knot rows stay on `knot` only, so on `time` it has
exactly one row per sample. Untimed plans have no `time` data.
Recordings have log time and log tick disabled, so a plan always gives the same data.
"""

import atexit
import itertools
import os
import uuid
from pathlib import Path

import numpy as np
import rerun as rr

from planner.base.atomic import temporary_beside
from planner.plan.document import MARGINS
from planner.plan.document import margin_text
from planner.plan.timing.summary import motion_text

from . import entities as E
from . import regions as R
from .blueprint import default_blueprint
from .palette import (BASE_COLOR, BLACK, BLUE, BLUISH_GREEN, COM_COLOR, FILL_ALPHA, FORCE_COLOR, FRICTION_CONE_COLOR,
                      GROUND_COLOR, LEG_COLORS, MU_RANGE, STRIP_ALPHA, ORANGE, REDDISH_PURPLE, ROBUST_COLOR, SKY_BLUE,
                      SLIDING_CONE_COLOR, STABLE_COLOR, STRIP_COLOR, TEXT_COLOR, VERMILLION, friction_color, shade)
from .raster import Raster

SERIES_COLORS = (BLUE, VERMILLION, BLUISH_GREEN, REDDISH_PURPLE, ORANGE, SKY_BLUE, BLACK, (170, 150, 0))
INERTIAL_COLOR = BLUE
BOX_COLOR = VERMILLION          # the disturbance box's bounds in the inertial plots
BUDGET_COLOR = ORANGE           # the inertial budget's (box minus external)
PAD_COLORS = tuple(map(shade, LEG_COLORS))     # a pad in its leg's hue, dark enough for its label to read
FRAME_COLOR = (70, 70, 70)
# the colour key drawn in the world view (`log_legend`) and checked in screenshots: (colour, label)
LEGEND = ((ROBUST_COLOR, "robust region"), (STRIP_COLOR, "frictional strip"), (STABLE_COLOR, "stable region"),
          (SLIDING_CONE_COLOR, "sliding cone"), (FRICTION_CONE_COLOR, "friction cones"),
          (FORCE_COLOR, "contact forces"), (COM_COLOR, "COM"), (BASE_COLOR, "base (square)"),
          *((color, f"leg {leg}") for leg, color in enumerate(LEG_COLORS)))
KEY = (("robust region", "blue", "COM positions held against every wrench of the disturbance box "
        "(Or & Rimon Thm. 2)"),
       ("frictional strip", "olive", "COM positions the stance holds with friction, nominal wrench (Thm. 1)"),
       ("stable region", "reddish purple", "three-leg strip, or the two-leg stable half-line at liftoff "
        "(Rimon et al. Sec. V)"),
       ("sliding cone", "vermillion", "where the COM may go during a swing with bounded sliding (Lemma 6.2)"),
       ("regions", "filled, see-through", "clipped to the grey frame and hidden under the ground"),
       ("friction cones", "grey", "cone edges at each supporting contact"),
       ("contact forces", "crimson arrows", "forces holding the weight alone"),
       ("COM, base", "black disc, grey square", "the centre of mass and the base, each with its path so far"),
       ("legs", "orange, sky blue, bluish green", "legs 0, 1, 2; a swinging leg's line is pale"),
       ("terrain", "ice blue, sand, dark earth", "friction mu 0 (ice), 0.5, 1 and more: the colour bar right of "
        "the frame, this terrain's values marked"))
CURVATURE_MARGIN = "liftoff_curvature"     # the margin -kappa_G - kappa_margin: plotted beside the value kappa_G
EQUILIBRIUM_MARGINS = ("robust_equilibrium", "strong_equilibrium", "three_leg_lambda")   # [-]; the others are [m]
CONE_LENGTH = 0.25        # [m] drawn length of a friction-cone edge
FORCE_SCALE = 0.5         # [m] arrow length of a force equal to the robot's weight


def new_recording(recording_id=None):
    """A `rerun.RecordingStream` for climb, without log-time and log-tick timelines (deterministic data)."""
    rec = rr.RecordingStream("climb", recording_id=recording_id or str(uuid.uuid4()))
    rec.set_log_time_enabled(False)
    rec.set_log_tick_enabled(False)
    return rec


TERRAIN_POINTS = f"{E.TERRAIN}/measured"   # a terrain profile's measured points (static)
# draw orders, bottom to top: region fills, region outlines, the ground (hiding both under the surface), its
# hatching and the terrain line, then the contacts and the robot (`_log_body`), the frame and the key
FILL_ORDER, OUTLINE_ORDER, GROUND_ORDER, HATCH_ORDER, TERRAIN_ORDER = 12.0, 15.0, 18.0, 18.5, 19.0
FRAME_ORDER, KEY_ORDER = 55.0, 60.0


def view_box(plan):
    """The box the view frames and the regions are clipped to: the robot and the terrain under it (`plan_bounds`,
    a little ground below the lowest of them)."""
    return R.plan_bounds(plan, below=GROUND_DEPTH)


GROUND_DEPTH = 0.15       # [m] of ground shown under the lowest knot or terrain vertex


def log_world(rec, scenario, box):
    """Static: the y-flip of `world`, and inside the frame ``box`` (drawn) the terrain of ``scenario`` (a scenario
    dict, as in plan files) over the solid ground."""
    rec.log(E.WORLD, rr.Transform3D(mat3x3=[[1, 0, 0], [0, -1, 0], [0, 0, 1]]), static=True)
    vertices = np.asarray(scenario["terrain"]["vertices"], dtype=float)
    mu = scenario["terrain"]["mu"]
    inside = [(i, part) for i in range(len(mu)) for part in R.clip_polyline(vertices[i:i + 2], box)]
    rec.log(E.TERRAIN, rr.LineStrips2D([part for _, part in inside], radii=0.015,
                                       colors=[friction_color(mu[i]) for i, _ in inside],
                                       labels=[f"s{i} mu={mu[i]:g}" for i, _ in inside], show_labels=False,
                                       class_ids=[i for i, _ in inside], draw_order=TERRAIN_ORDER), static=True)
    strokes = [s for s in _hatch(vertices) if box.xmin <= min(s[0][0], s[1][0]) and max(s[0][0], s[1][0]) <= box.xmax
               and box.ymin <= min(s[0][1], s[1][1])]
    rec.log(f"{E.TERRAIN}/ground", rr.LineStrips2D(strokes, radii=0.004, colors=[(150, 130, 110)],
                                                   draw_order=HATCH_ORDER), static=True)
    profile = scenario["terrain"].get("profile")
    if profile is not None:         # the measured points the polyline simplifies, over it
        points = np.asarray(profile["points"], dtype=float)
        inside = points[(points[:, 0] >= box.xmin) & (points[:, 0] <= box.xmax)]
        rec.log(TERRAIN_POINTS, rr.Points2D(inside, radii=0.006, colors=[(40, 40, 40)], draw_order=TERRAIN_ORDER + 0.5),
                static=True)
    raster = Raster.over(box)
    below = box.ymin - 1.0
    ground = np.vstack([vertices, [[vertices[-1, 0], below], [vertices[0, 0], below]]])
    _place(rec, E.GROUND, raster)
    rec.log(E.GROUND, _picture(raster.png(raster.mask(ground), GROUND_COLOR, 1.0), GROUND_ORDER), static=True)
    corners = [(box.xmin, box.ymin), (box.xmax, box.ymin), (box.xmax, box.ymax), (box.xmin, box.ymax),
               (box.xmin, box.ymin)]
    rec.log(E.FRAME, rr.LineStrips2D([corners], radii=0.004, colors=[FRAME_COLOR], draw_order=FRAME_ORDER),
            static=True)


def _place(rec, path, raster):
    """Static: the transform that lays the pictures of ``raster`` logged at ``path`` over its box."""
    translation, scale = raster.transform()
    rec.log(path, rr.Transform3D(translation=translation, scale=scale), static=True)


def _picture(png, draw_order):
    """A PNG picture of a raster (`viz.raster.Raster.png`), its own alpha channel its opacity."""
    return rr.EncodedImage(contents=png, media_type="image/png", opacity=1.0, draw_order=draw_order)


def _hatch(vertices, spacing=0.08, depth=0.06):
    """Short slanted strokes under the terrain polyline: the ground side, as in mechanics drawings."""
    strokes = []
    for a, b in zip(vertices[:-1], vertices[1:]):
        length = float(np.hypot(*(b - a)))
        for s in np.arange(spacing / 2, length, spacing):
            p = a + (b - a) * s / length
            strokes.append([p, p + (-depth, -depth)])
    return strokes


def log_plan(rec, plan, box=None):
    """Log ``plan`` (a `planner.plan.document.Plan`): static world, frame, summary, cost terms, colour key and series
    styles, then every knot (on `knot`, and on `time` at the knot's instant when timed), then a timed plan's
    trajectory. Regions are clipped to ``box`` (default `view_box`)."""
    box = box or view_box(plan)
    log_world(rec, plan.scenario, box)
    log_legend(rec, box, plan.scenario["terrain"]["mu"])
    rec.log(E.SUMMARY, rr.TextDocument(summary_markdown(plan), media_type=rr.MediaType.MARKDOWN), static=True)
    for i, (name, term) in enumerate(plan.cost_terms.items()):      # one bar per term, named in the legend
        rec.log(f"{E.COST}/{name}", rr.BarChart([term["weighted"]], abscissa=[i], color=SERIES_COLORS[i % 8]),
                static=True)
    _log_series_styles(rec, plan)
    liftoffs = R.swing_liftoffs(plan)
    box_of, weight = R.box_of(plan), R.weight(plan)
    tolerance = plan.scenario["stability"]["sliding_tolerance"]
    raster = Raster.over(box)
    for region in REGIONS:
        _place(rec, f"{region}/{E.FILL}", raster)
    fills = {}                  # the picture each region's fill shows now: a stance keeps its regions for a phase
    knots = plan.knots
    com_path = np.array([k.com for _, _, k in knots], dtype=float)
    base_path = np.array([k.base for _, _, k in knots], dtype=float)
    swing_of = {g: (leg, along) for leg, along in R.swing_knots(plan) for g in along}
    times = knot_times(plan)
    for g, (p, i, knot) in enumerate(knots):
        rec.set_time(E.KNOT_TIMELINE, sequence=g)
        phase = plan.phases[p]
        lifted = phase.swing_leg if phase.kind == "swing" else None
        if times is not None:       # on `time` the body is drawn by the samples (log_trajectory), not twice
            rec.disable_timeline(E.TIME_TIMELINE)
        _log_body(rec, knot, lifted)
        if times is not None:
            rec.set_time(E.TIME_TIMELINE, duration=nanos([times[g]])[0])
        _log_paths(rec, com_path[:g + 1], base_path[:g + 1])
        _log_swing_path(rec, plan, swing_of.get(g))
        _log_contacts(rec, knot, box_of, weight)
        _log_regions(rec, knot, box_of, raster, liftoffs.get(g), tolerance, fills)
        _log_series(rec, knot, liftoffs.get(g))
        rec.log(E.PHASE, rr.TextDocument(phase_markdown(plan, g, p, i), media_type=rr.MediaType.MARKDOWN))
    rec.disable_timeline(E.TIME_TIMELINE)     # later rows of the caller (live solves) are no plan instants
    if plan.trajectory is not None:
        log_trajectory(rec, plan)


KEY_WIDTH = 0.5           # the key column's width, relative to the box's height, and
KEY_MIN_SHARE = 0.2       # at least this share of the box's width (a long climb's box is low and wide)
KEY_COLUMNS, KEY_ROWS = 2, 6          # markers of `LEGEND`, under one another, top to bottom then left to right
KEY_TOP, KEY_ROW = 0.05, 0.085        # of the box's height: the first marker below its top, one marker's row
BAR_BOTTOM, BAR_TOP = 0.06, 0.36      # of the box's height: the friction colour bar
BAR_STEPS = 20


def key_width(box):
    """[m] the width of the key column right of ``box``."""
    return max(KEY_WIDTH * (box.ymax - box.ymin), KEY_MIN_SHARE * (box.xmax - box.xmin))


def view_frame(box):
    """The world box the view shows: ``box`` (the regions' frame) and the key column right of it, with `VIEW_PAD`
    of the box's height to spare around (the view's title bar covers the top of it)."""
    pad = VIEW_PAD * (box.ymax - box.ymin)
    return R.Bounds(box.xmin - pad, box.xmax + key_width(box) + pad, box.ymin - pad, box.ymax + pad)


VIEW_PAD = 0.04


def legend_positions(box):
    """World positions of the `LEGEND` markers, in `KEY_COLUMNS` columns of `KEY_ROWS` right of ``box``."""
    height, width = box.ymax - box.ymin, key_width(box)
    return np.array([(box.xmax + width * (k // KEY_ROWS + 0.5) / KEY_COLUMNS,
                      box.ymax - height * (KEY_TOP + KEY_ROW * (k % KEY_ROWS))) for k in range(len(LEGEND))])


def marker_radius(box):
    """[m] a key marker's radius: about 8 px when the box fills the view's height."""
    return 0.015 * (box.ymax - box.ymin)


def log_legend(rec, box, mu):
    """Static, right of ``box``: the colour key, a marker per kind of drawing with its name in dark text under it,
    and the friction colour bar from mu = 0 (ice) to 1 and more, the terrain's own values ``mu`` marked on it."""
    positions, radius = legend_positions(box), marker_radius(box)
    rec.log(E.LEGEND, rr.Points2D(positions, radii=radius, colors=[color for color, _ in LEGEND],
                                  labels=[label for _, label in LEGEND], show_labels=False, draw_order=KEY_ORDER),
            static=True)
    rec.log(E.LEGEND_LABELS, rr.Points2D(positions - (0, 1.2 * radius), radii=1e-4, colors=[TEXT_COLOR],
                                         labels=[label for _, label in LEGEND], show_labels=True,
                                         draw_order=KEY_ORDER), static=True)
    height, width = box.ymax - box.ymin, key_width(box)
    x = box.xmax + 0.2 * width
    lo, hi = box.ymin + BAR_BOTTOM * height, box.ymin + BAR_TOP * height

    def at(m):          # [m] the bar's height of friction m
        return lo + (min(max(m, MU_RANGE[0]), MU_RANGE[1]) - MU_RANGE[0]) / (MU_RANGE[1] - MU_RANGE[0]) * (hi - lo)
    values = np.linspace(*MU_RANGE, BAR_STEPS + 1)
    strips = [[(x, at(a)), (x, at(b))] for a, b in zip(values[:-1], values[1:])]
    colors = [friction_color(0.5 * (a + b)) for a, b in zip(values[:-1], values[1:])]
    groups = mu_groups(sorted(set(mu)))      # the terrain's own values: a dark tick across the bar at each end of
    marks = [[(x + 2 * radius, at(g[0])), (x - 2 * radius, at(g[0])), (x - 2 * radius, at(g[-1])),
              (x + 2 * radius, at(g[-1]))] if len(g) > 1 else [(x - 2 * radius, at(g[0])), (x + 2 * radius, at(g[0]))]
             for g in groups]               # each run of close values, joined along the bar's left side
    strips += marks
    colors += [TEXT_COLOR] * len(marks)
    rec.log(E.FRICTION_KEY, rr.LineStrips2D(strips, radii=[radius] * BAR_STEPS + [0.25 * radius] * len(marks),
                                            colors=colors, draw_order=KEY_ORDER), static=True)
    labels = [((x, hi + 5 * radius), "terrain friction")]
    ends = [(MU_RANGE[0], f"mu {MU_RANGE[0]:g}: ice"), (MU_RANGE[1], f"mu {MU_RANGE[1]:g}+: grip")]
    labels += [((x + 0.4 * width, at(m)), text) for m, text in ends
               if all(abs(m - 0.5 * (g[0] + g[-1])) > MU_LABEL_GAP for g in groups)]
    labels += [((x + 0.4 * width, at(0.5 * (g[0] + g[-1]))),
                f"here: mu {g[0]:g}" + (f"-{g[-1]:g}" if len(g) > 1 else "")) for g in groups]
    rec.log(E.FRICTION_TICKS, rr.Points2D([p for p, _ in labels], radii=1e-4, colors=[TEXT_COLOR],
                                          labels=[text for _, text in labels], show_labels=True,
                                          draw_order=KEY_ORDER), static=True)


MU_LABEL_GAP = 0.12       # friction values closer than this share one label on the bar


def mu_groups(values):
    """Sorted ``values`` in runs whose neighbours are closer than `MU_LABEL_GAP` (each run gets one label)."""
    groups = []
    for m in values:
        if groups and m - groups[-1][-1] < MU_LABEL_GAP:
            groups[-1].append(m)
        else:
            groups.append([m])
    return groups


def knot_times(plan):
    """[s] of every knot of a timed plan, in plan order (as `plan.knots`), or None when untimed or when the
    timing's intervals are not the consecutive knot pairs. Summed as the trajectory's sample times are
    (planner/plan/timing/trajectory.py), so a knot's time is bit-equal to its sample's."""
    if plan.trajectory is None or plan.timing is None:
        return None
    order = [[p, i] for p, i, _ in plan.knots]
    intervals = plan.timing["intervals"]
    if [[iv["start"], iv["end"]] for iv in intervals] != [list(pair) for pair in zip(order, order[1:])]:
        return None
    return [0.0, *itertools.accumulate(iv["duration"] for iv in intervals)]


def nanos(seconds):
    """int64 nanoseconds of ``seconds``, rounded: rerun stores durations in ns, and `rr.TimeColumn` would truncate
    float seconds, while `set_time` rounds (a knot and its sample must land on the same instant)."""
    return np.round(np.asarray(seconds, dtype=float) * 1e9).astype("int64").astype("timedelta64[ns]")


def log_trajectory(rec, plan):
    """On `time`, as columns (one row per sample, ~1900 for the default plan, so no `log` call per sample): the
    body at every trajectory sample, and the inertial p, q with their bounds."""
    samples = plan.trajectory["samples"]
    index = [rr.TimeColumn(E.TIME_TIMELINE, duration=nanos(samples.t))]
    _log_sampled_body(rec, samples, index)
    _log_inertial(rec, plan, index)


def _each_row(archetype, n, **style):
    """Columns of ``n`` rows all holding the same ``style`` values (those `_log_body` logs at the knots)."""
    return archetype.columns(**{name: [value] * n for name, value in style.items()})


BASE_HALF_SIZE = 0.05     # [m] the base's square
BASE_STYLE = dict(half_sizes=(BASE_HALF_SIZE, BASE_HALF_SIZE), radii=0.012, colors=BASE_COLOR, draw_order=40.0)
PAD_STYLE = dict(radii=0.04, draw_order=35.0)
COM_STYLE = dict(radii=0.045, colors=COM_COLOR, labels="COM", draw_order=50.0)


def _log_sampled_body(rec, samples, index):
    """Base, legs, pads and COM per sample; a leg whose pad is off its foothold (not ``loaded``) is drawn pale, its
    pad keeps its colour (a readable label, "leg i (swinging)")."""
    n = len(samples)
    base, pads = samples.base, samples.pads
    legs = pads.shape[1]
    per_row = [legs] * n                            # pads and legs: one instance per leg in every row
    leg_of = [leg for _ in range(n) for leg in range(legs)]
    lifted = (~samples.loaded).ravel().tolist()
    pad_colors = np.array([PAD_COLORS[leg % 3] for leg in leg_of], dtype=np.uint8)
    leg_colors = np.array([_pale(LEG_COLORS[leg % 3]) if up else LEG_COLORS[leg % 3]
                           for leg, up in zip(leg_of, lifted)], dtype=np.uint8)
    labels = [f"leg {leg}" + (" (swinging)" if up else "") for leg, up in zip(leg_of, lifted)]
    strips = np.stack([np.repeat(base, legs, axis=0), pads.reshape(-1, 2)], axis=1)      # base -> pad, per leg
    rec.send_columns(E.BASE, index, [*rr.Boxes2D.columns(centers=base), *_each_row(rr.Boxes2D, n, **BASE_STYLE)])
    rec.send_columns(E.LEGS, index, [*rr.LineStrips2D.columns(strips=strips, colors=leg_colors).partition(per_row),
                                     *_each_row(rr.LineStrips2D, n, radii=0.012, draw_order=30.0)])
    rec.send_columns(E.PADS, index, [
        *rr.Points2D.columns(positions=pads.reshape(-1, 2), colors=pad_colors, labels=labels).partition(per_row),
        *_each_row(rr.Points2D, n, **PAD_STYLE)])
    rec.send_columns(E.COM, index, [*rr.Points2D.columns(positions=samples.com), *_each_row(rr.Points2D, n, **COM_STYLE)])


def _log_inertial(rec, plan, index):
    """p(t), q(t) of the samples; the box's bounds and, when the box has an external part, the inertial budget's
    (box minus external: the inertial wrench plus any external one stays in the box) as constant lines over the
    whole climb (two rows each, which the plot joins)."""
    samples = plan.trajectory["samples"]
    external = plan.scenario.get("external") or {"p": [0.0, 0.0], "q": [0.0, 0.0]}   # absent before timing
    span = [rr.TimeColumn(E.TIME_TIMELINE, duration=nanos([samples.t[0], samples.t[-1]]))]
    for column, (axis, path, unit) in enumerate((("p", E.INERTIAL_P, "[-]"), ("q", E.INERTIAL_Q, "[m]"))):
        value = f"{path}/{E.INERTIAL_VALUE}"
        rec.log(value, rr.SeriesLines(colors=INERTIAL_COLOR, widths=1.5, names=f"{axis} inertial {unit}"),
                static=True)
        rec.send_columns(value, index, rr.Scalars.columns(scalars=samples.inertial[:, column]))
        (lo, hi), (e_lo, e_hi) = plan.disturbance[axis], external[axis]
        lines = [(E.INERTIAL_BOX, (lo, hi), "box", BOX_COLOR)]
        if (e_lo, e_hi) != (0.0, 0.0):
            lines.append((E.INERTIAL_BUDGET, (lo - e_lo, hi - e_hi), "box - external", BUDGET_COLOR))
        for children, bounds, what, color in lines:
            for child, side, bound in zip(children, ("lo", "hi"), bounds):
                rec.log(f"{path}/{child}", rr.SeriesLines(colors=color, widths=1.0, names=f"{axis}_{side} {what}"),
                        static=True)
                rec.send_columns(f"{path}/{child}", span, rr.Scalars.columns(scalars=[bound, bound]))


def _log_swing_path(rec, plan, swing):
    """The swinging pad's whole path: the trajectory samples' over the swing's knots (its corners blended where
    the robot flies through), or the straight pieces between knots of an untimed plan."""
    if swing is None:
        rec.log(E.SWING_PATH, rr.Clear(recursive=False))
        return
    leg, along = swing
    path = np.array([plan.knots[g][2].pads[leg] for g in along], dtype=float)
    samples = None if plan.trajectory is None else plan.trajectory["samples"]
    if samples is not None and samples.s is not None:
        during = (samples.s >= along[0]) & (samples.s <= along[-1])
        path = np.vstack([path[:1], samples.pads[during, leg], path[-1:]])
    rec.log(E.SWING_PATH, rr.LineStrips2D([path], radii=0.006, colors=[LEG_COLORS[leg % 3]],
                                          labels=[f"swing path, leg {leg}"], show_labels=False, draw_order=32.0))


def _pale(color):
    """The colour of a swinging leg: halfway to white."""
    return tuple(int(0.5 * c + 127) for c in color)


def _log_body(rec, knot, lifted):
    """The robot at a knot; the ``lifted`` (swinging) leg's line pale, its pad as dark as the others (readable label)."""
    base, pads = np.asarray(knot.base, dtype=float), np.asarray(knot.pads, dtype=float)
    legs = range(len(pads))
    rec.log(E.BASE, rr.Boxes2D(centers=[base], **BASE_STYLE))
    rec.log(E.LEGS, rr.LineStrips2D([[base, pad] for pad in pads], radii=0.012, draw_order=30.0, colors=[
        _pale(LEG_COLORS[leg % 3]) if leg == lifted else LEG_COLORS[leg % 3] for leg in legs]))
    rec.log(E.PADS, rr.Points2D(pads, colors=[PAD_COLORS[leg % 3] for leg in legs], labels=[
        f"leg {leg}" + (" (swinging)" if leg == lifted else "") for leg in legs], **PAD_STYLE))
    rec.log(E.COM, rr.Points2D([knot.com], **COM_STYLE))


def _log_paths(rec, com_path, base_path):
    rec.log(E.BASE_PATH, rr.LineStrips2D([base_path], radii=0.005, colors=[BASE_COLOR], draw_order=38.0))
    rec.log(E.COM_PATH, rr.LineStrips2D([com_path], radii=0.008, colors=[COM_COLOR], draw_order=45.0))


def _log_contacts(rec, knot, box, weight):
    cones, origins = [], []
    for contact in R.contacts_of(knot):
        ccw, cw = (np.asarray(e) * CONE_LENGTH for e in contact.edges)
        x = np.asarray(contact.point)
        cones.append([x + ccw, x, x + cw])
        origins.append(x)
    rec.log(E.CONES, rr.LineStrips2D(cones, radii=0.006, colors=[FRICTION_CONE_COLOR], draw_order=20.0))
    forces = R.nominal_forces(knot, box, weight)
    if forces is None:
        rec.log(E.FORCES, rr.Clear(recursive=False))
    else:
        rec.log(E.FORCES, rr.Arrows2D(origins=origins, vectors=forces * (FORCE_SCALE / weight), radii=0.01,
                                      colors=[FORCE_COLOR], draw_order=25.0))


def _log_region(rec, path, polygon, raster, color, outline, label, order, shown, alpha=FILL_ALPHA):
    """A region: its fill (``polygon``, cut to the raster's box, at opacity ``alpha``; a transparent picture where there
    is none: rerun 0.41's web viewer kept showing a cleared picture) and its ``outline`` (polylines, the region's
    own edges inside the box), cleared when empty. The fill is logged only when it differs from the one ``shown``
    ({path: PNG} of the fills logged so far, updated): every new picture costs the web viewer a decode and an upload,
    which in software rendering made loading and screenshots minutes slower."""
    fill = raster.mask(polygon) if len(polygon) else np.zeros((raster.height, raster.width), dtype=bool)
    png = raster.png(fill, color, alpha)
    if shown.get(path) != png:
        shown[path] = png
        rec.log(f"{path}/{E.FILL}", _picture(png, FILL_ORDER + order))
    if not outline:
        rec.log(path, rr.Clear(recursive=False))
    else:
        rec.log(path, rr.LineStrips2D(outline, radii=0.008, colors=[color], labels=[label], show_labels=False,
                                      draw_order=OUTLINE_ORDER + order))


REGIONS = (E.STRIP, E.STABLE, E.ROBUST, E.SLIDING_CONE)


def _log_regions(rec, knot, disturbance, raster, liftoff, tolerance, shown):
    """The regions of the knot's stance in the raster's box, filled and closed by the frame: the nominal strip
    under the stable region under the robust polygon (which the strip holds), the sliding cone on top (``shown``:
    see `_log_region`)."""
    box = raster.bounds
    strip = R.strip_polygon(knot, box)
    _log_region(rec, E.STRIP, strip, raster, STRIP_COLOR, R.outline_parts(strip, box), "frictional strip", 0.0,
                shown, STRIP_ALPHA)
    kind, shape = R.stable_shape(knot, box)
    if kind == "line":          # the two-leg half-line: a thick line, nothing to fill
        _log_region(rec, E.STABLE, R.EMPTY, raster, STABLE_COLOR, [shape], "stable half-line", 1.0, shown)
    else:
        _log_region(rec, E.STABLE, shape, raster, STABLE_COLOR, R.outline_parts(shape, box), "stable strip", 1.0,
                    shown)
    robust = R.robust_polygon(knot, disturbance, box)
    _log_region(rec, E.ROBUST, robust, raster, ROBUST_COLOR, R.outline_parts(robust, box), "robust region", 2.0,
                shown)
    cone = R.EMPTY if liftoff is None else R.sliding_polygon(liftoff, tolerance, box)
    _log_region(rec, E.SLIDING_CONE, cone, raster, SLIDING_CONE_COLOR, R.clip_polyline(cone, box) if len(cone) else [],
                "sliding cone", 2.5, shown)


GAP = rr.Clear(recursive=False)     # a series without a value at a knot: the plot's line breaks there


def _log_series(rec, knot, liftoff):
    """Per-knot series; where a margin, a leg's lambda or the predicted sliding does not apply, a gap."""
    for name, value in knot.margins.items():
        rec.log(margin_entity(name), GAP if value is None else rr.Scalars(value))
    lambdas = {contact.leg: value for contact, value in zip(knot.contacts, knot.lambdas)}
    for leg in range(len(knot.pads)):
        rec.log(f"{E.LAMBDAS}/leg{leg}", rr.Scalars(lambdas[leg]) if leg in lambdas else GAP)
    if knot.kappa_G is not None:
        rec.log(E.KAPPA_G, rr.Scalars(knot.kappa_G))
    # the footprints are those of the swing's two-leg stance (the liftoff's contacts), also at touchdown
    sliding = knot.predicted_sliding
    footprints = {} if sliding is None else dict(zip((c.leg for c in (liftoff or knot).contacts), sliding["footprint"]))
    rec.log(f"{E.SLIDING}/rotation", GAP if sliding is None else rr.Scalars(sliding["rotation"]))
    for leg in range(len(knot.pads)):
        rec.log(f"{E.SLIDING}/footprint/leg{leg}", rr.Scalars(footprints[leg]) if leg in footprints else GAP)


def margin_entity(name):
    """The series of margin ``name``: under `E.CURVATURE` for the liftoff-curvature margin (beside kappa_G),
    else in the plot of its unit, `E.MARGINS_EQUILIBRIUM` [-] or `E.MARGINS_GEOMETRY` [m]."""
    if name == CURVATURE_MARGIN:
        return f"{E.CURVATURE}/{name}"
    return f"{E.MARGINS_EQUILIBRIUM if name in EQUILIBRIUM_MARGINS else E.MARGINS_GEOMETRY}/{name}"


def _series_styles(plan):
    """``{entity: (archetype, colour, legend name)}`` of every per-knot series ``plan`` has."""
    legs = range(plan.scenario["robot"]["legs"])
    styles = {E.KAPPA_G: (rr.SeriesPoints, BLUE, "kappa_G [m], < 0 stable (eq. 20)"),
              margin_entity(CURVATURE_MARGIN): (rr.SeriesPoints, VERMILLION, f"{CURVATURE_MARGIN} margin [m]"),
              f"{E.SLIDING}/rotation": (rr.SeriesLines, BLACK, "rotation [rad] (eq. 25)")}
    others = [name for name in MARGINS if name != CURVATURE_MARGIN]
    styles.update({margin_entity(name): (rr.SeriesLines, SERIES_COLORS[k % 8], name) for k, name in enumerate(others)})
    for leg in legs:
        styles[f"{E.LAMBDAS}/leg{leg}"] = (rr.SeriesLines, LEG_COLORS[leg % 3], f"leg {leg}")
        styles[f"{E.SLIDING}/footprint/leg{leg}"] = (rr.SeriesLines, LEG_COLORS[leg % 3], f"footprint leg {leg} [m]")
    return styles


def _log_series_styles(rec, plan):
    """Static: the colour and legend name of every series (the same leg colours as in the world view); points for
    the liftoff-only curvature series, which have no line between liftoffs."""
    for entity, (archetype, color, name) in _series_styles(plan).items():
        style = {"marker_sizes": 4.0} if archetype is rr.SeriesPoints else {"widths": 2.0}
        rec.log(entity, archetype(colors=color, names=name, **style), static=True)


def series_ranges(plan):
    """``{plot origin: (lo, hi)}`` y ranges of the plots of ``plan``, with room at the top for the legend.

    Every legend sits in the top left corner (`viz.blueprint.LEGEND_CORNER`); each range adds a band above
    the data of the legend's height, `LEGEND_ROW` of the plot per entry, so the legend covers no data.
    """
    data = {}                                           # origin -> (values, legend entries)

    def add(origin, values, entries):
        old, count = data.get(origin, ([], set()))
        data[origin] = (old + list(values), count | set(entries))
    for _, _, knot in plan.knots:
        for name, value in knot.margins.items():
            if value is not None:
                add(margin_entity(name).rsplit("/", 1)[0], [value], [name])
        add(E.LAMBDAS, knot.lambdas, [c.leg for c in knot.contacts])
        if knot.kappa_G is not None:
            add(E.CURVATURE, [knot.kappa_G], ["kappa_G"])
        if knot.predicted_sliding is not None:
            footprints = knot.predicted_sliding["footprint"]
            add(E.SLIDING, [knot.predicted_sliding["rotation"], *footprints],
                ["rotation", *(f"leg{c.leg}" for c in knot.contacts)])
    if plan.trajectory is not None:
        external = plan.scenario.get("external") or {"p": [0.0, 0.0], "q": [0.0, 0.0]}
        for column, (axis, origin) in enumerate((("p", E.INERTIAL_P), ("q", E.INERTIAL_Q))):
            (lo, hi), (e_lo, e_hi) = plan.disturbance[axis], external[axis]
            budget = [lo - e_lo, hi - e_hi] if (e_lo, e_hi) != (0.0, 0.0) else []
            add(origin, [lo, hi, *budget, *plan.trajectory["samples"].inertial[:, column]],
                range(3 + len(budget)))
    return {origin: _with_legend_room(values, len(entries)) for origin, (values, entries) in data.items()}


LEGEND_ROW = 0.075            # of a plot's height, per legend entry (a plot about 300 px high, a row 20 px)


def _with_legend_room(values, entries):
    lo, hi = min(values), max(values)
    span = (hi - lo) or max(abs(hi), 1.0)
    legend = min(LEGEND_ROW * entries + 0.05, 0.7)      # the legend's share of the plot's height
    return lo - 0.05 * span, hi + span * (0.05 + legend) / (1.0 - legend)


def phase_markdown(plan, g, p, i):
    """The phase panel's text at global knot ``g`` (phase ``p``, knot ``i`` of it), 0-based as in the plan file."""
    phase, knot = plan.phases[p], plan.phases[p].knots[i]
    what = f"swing of leg {phase.swing_leg}" if phase.kind == "swing" else "three-leg stance"
    event = " - **liftoff**" if knot.liftoff else " - **touchdown**" if knot.touchdown else ""
    legs = ", ".join(str(c.leg) for c in knot.contacts)
    lines = [f"### phase {p} (of {len(plan.phases)}): {what}",
             f"knot {i} (of {len(phase.knots)}), plan knot {g} (of {len(plan.knots)}){event}", "",
             f"supporting legs: {legs}; COM ({knot.com[0]:.3f}, {knot.com[1]:.3f}) m", "",
             "| margin | value |", "|---|---|"]
    lines += [f"| {name} | {value:.4g} |" for name, value in knot.margins.items() if value is not None]
    if knot.kappa_G is not None:
        lines += ["", f"value kappa_G = {knot.kappa_G:.4g} m (eq. 20, < 0 is stable)"]
    if knot.predicted_sliding is not None:
        lines += ["", f"predicted rotation {knot.predicted_sliding['rotation']:.3g} rad (eq. 25)"]
    return "\n".join(lines)


def summary_markdown(plan):
    """The static summary panel: scenario, status, cost and its terms, solver statistics, worst margin, colour key."""
    solver = plan.solver
    lines = [f"## {plan.scenario.get('name', 'plan')}: {plan.status}", plan.scenario.get("description", ""), "",
             f"cost {plan.cost:.6g}; {solver.get('iterations')} Ipopt iterations ({solver.get('return_status')})", "",
             "| cost term | weight | value | weighted |", "|---|---|---|---|"]
    lines += [f"| {name} | {t['weight']:g} | {t['value']:.4g} | {t['weighted']:.4g} |"
              for name, t in plan.cost_terms.items()]
    timing = plan.timing
    if timing is not None and timing.get("total") is not None:
        lines += ["", f"climb time {timing['total']:.4g} s ({timing['profile']})"]
        motion = motion_text(timing)
        lines += [] if motion is None else ["", motion]
    worst = plan.worst_margin()
    lines += ["", f"smallest margin: {worst['name']} {margin_text(worst['value'])} "
                  f"(phase {worst['phase']}, knot {worst['knot']}; 0-based, as in the plan file)", "",
              "### colour key of the world view", "", "| drawing | colour | meaning |", "|---|---|---|"]
    lines += [f"| {name} | {color} | {meaning} |" for name, color, meaning in KEY]
    return "\n".join(lines)


class AtomicRrd:
    """A .rrd file sink that appears at ``path`` only when `commit` is called (temp file, then rename)."""

    def __init__(self, rec, path):
        self.rec, self.path = rec, Path(path)
        self.tmp = temporary_beside(self.path)
        try:
            rec.save(self.tmp)
        except BaseException:
            self.tmp.unlink(missing_ok=True)
            raise
        atexit.register(self._remove)       # a run that ends without commit or abort leaves no temporary file

    def commit(self):
        """Flush and close the file sink, then rename the file into place (on failure, nothing is left)."""
        try:
            self.rec.flush()
            self.rec.disconnect()
            os.replace(self.tmp, self.path)
        except BaseException:
            self._remove()
            raise
        atexit.unregister(self._remove)

    def abort(self):
        """Close the file sink and delete the temporary file (``path`` is left as it was)."""
        self.rec.disconnect()
        self._remove()

    def _remove(self):
        atexit.unregister(self._remove)
        self.tmp.unlink(missing_ok=True)


def plan_blueprint(plan, live=False):
    """The default blueprint of ``plan``'s recording: the view framing the regions' box and the colour key,
    the plots' ranges leaving room for their legends."""
    return default_blueprint(view_frame(view_box(plan)), live=live, timed=plan.trajectory is not None,
                             ranges=series_ranges(plan))


def send_plan(rec, plan, sink):
    """Log ``plan`` with the default blueprint into ``rec``; on any failure abort ``sink`` (nothing is left)."""
    try:
        rec.send_blueprint(plan_blueprint(plan))
        log_plan(rec, plan)
    except BaseException:
        sink.abort()
        raise


def write_rrd(plan, path, recording_id=None):
    """Write ``plan`` with the default blueprint to the .rrd file ``path``, atomically; returns the path."""
    rec = new_recording(recording_id)
    sink = AtomicRrd(rec, path)
    send_plan(rec, plan, sink)
    sink.commit()
    return Path(path)
