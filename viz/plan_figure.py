"""A matplotlib picture of a whole plan: terrain (friction as colour), the stance at every phase start
and liftoff, the COM path, the robust region (Or & Rimon Thm. 2) of the two-leg stance at each liftoff,
and the motion between knots, so that one sees pads and legs stay above the terrain along the motion:

- the base path, the polyline through every knot's base;
- every swing's pad path, the polyline from the liftoff foothold through the air knots to the touchdown
  foothold, in the leg's colour, with a small marker at each knot;
- ghost legs (thin, translucent): the swinging leg at every air knot and at the midpoint of every
  interval of the swing, and the loaded legs at a third and two thirds of the swing.

The motion is the plan's motion model (planner/plan/motion.py): between consecutive knots, in plan order,
the base and every pad move on straight lines at one common parameter, so a body's path is the
polyline through its knot positions, and a leg at an instant between knots is the segment from the
interpolated base to the interpolated pad. `viz` does not import `planner`; the few lines of
interpolation are here (`_at`).

Long plans are drawn in rows, consecutive windows of x (`ROW_ASPECT`), each with its own y range, so
the picture keeps a readable scale; the legend sits below the axes, never over the robot.
Regions come from `viz.regions` (recomputed with `models` from the plan's contacts).

The key poses are the legs and the base (a square) at liftoffs (the lifting leg dotted), at the first
knot of every stance phase (its touchdown) and at the ends. A plan of more than `DETAILED_SWINGS` swings
is thinned so that poses do not pile up: only the liftoff poses and the ends, and the swinging leg's
ghosts at its knots only. The legend names every leg (Okabe-Ito colours, `viz.palette`), the dotted
lifting leg and the base squares; the "lift leg N" labels sit along the top of the axes, above the robot.
"""

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.patheffects as pe  # noqa: E402  (the backend must be chosen first)
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402
from matplotlib.transforms import blended_transform_factory  # noqa: E402
import numpy as np  # noqa: E402

from . import regions as R  # noqa: E402
from .palette import (BASE_COLOR, COM_COLOR, FILL_ALPHA, GROUND_COLOR, ROBUST_COLOR, friction_color, leg_hex,  # noqa: E402
                      to_mpl)
from .png import save_png  # noqa: E402

DPI = 160
ROW_ASPECT = 3.0          # widest width/height of one row; a wider plan is split into rows (x windows)
ROW_OVERLAP = 0.04        # fraction of a row's width repeated on either side of it
MAX_ROW_HEIGHT = 6.0      # [in] tallest axes of one row
AXES_WIDTH = 9.8          # [in] widest axes
DETAILED_SWINGS = 4       # a plan with more swings is thinned (module doc)
HALO = [pe.withStroke(linewidth=2.5, foreground="white")]    # keeps a label readable over lines

# gid of the artists that tests and later tools find
SWING_PATH, BASE_PATH, GHOST_LEG, POSE_LEG, POSE_BASE, LIFT_LABEL = (
    "swing_path", "base_path", "ghost_leg", "pose_leg", "pose_base", "lift_label")
PROFILE_POINTS = "profile_points"   # the measured points of a terrain profile
ROBUST, COM_PATH, TERRAIN, GROUND = "robust", "com_path", "terrain", "ground"
# the ground covers the regions below the surface (no COM goes there), as in the rerun view; the terrain line,
# the profile's points and everything of the robot are drawn over it
REGION_Z, GROUND_Z, TERRAIN_Z, PROFILE_Z = 3.0, 3.3, 3.35, 3.4


def _at(points, s):
    """``points`` (n + 1, ...) at fractional knot index ``s`` in [0, n]: straight lines between knots."""
    points = np.asarray(points, dtype=float)
    j = min(int(math.floor(s)), len(points) - 2)
    t = s - j
    return (1.0 - t) * points[j] + t * points[j + 1]


def _swings(plan):
    """``[(leg, bases (n + 1, 2), pads (n + 1, legs, 2))]``, one per swing, over its knots from the liftoff
    through the touchdown (the first knot of the next phase), in plan order."""
    knots = [k for _, _, k in plan.knots]
    return [(leg, np.array([knots[g].base for g in along], dtype=float),
             np.array([knots[g].pads for g in along], dtype=float))
            for leg, along in R.swing_knots(plan) if len(along) >= 2]


def is_detailed(plan):
    """Whether the plan is short enough for every key pose and ghost leg (module doc)."""
    return len(R.swing_knots(plan)) <= DETAILED_SWINGS


def _draw_motion(plan, ax, detailed):
    """Base path, swing paths and ghost legs (module doc)."""
    bases = np.array([k.base for _, _, k in plan.knots], dtype=float)
    ax.plot(*bases.T, "-", color=to_mpl(BASE_COLOR), lw=0.8, alpha=0.55, marker=".", ms=2.5, zorder=5,
            gid=BASE_PATH, label="base path")
    first_ghost = True
    for n, (leg, base, pads) in enumerate(_swings(plan)):
        intervals = len(base) - 1
        if detailed:
            ghosts = [(leg, s) for s in np.arange(0.5, intervals, 0.5)]            # air knots and midpoints
            ghosts += [(other, s) for s in (intervals / 3, 2 * intervals / 3)
                       for other in range(pads.shape[1]) if other != leg]            # the loaded legs
        else:
            ghosts = [(leg, s) for s in range(1, intervals)]                         # the air knots
        for which, s in ghosts:
            b, q = _at(base, s), _at(pads[:, which], s)
            ax.plot([b[0], q[0]], [b[1], q[1]], "-", color=leg_hex(which), lw=0.7, alpha=0.3,
                    zorder=3.5, gid=GHOST_LEG, label="legs between knots (thin)" if first_ghost else None)
            first_ghost = False
        ax.plot(*pads[:, leg].T, "-", color=leg_hex(leg), lw=1.1, alpha=0.85, marker="o", ms=2.5,
                zorder=6, gid=SWING_PATH, label="swing path of the pad (leg colour)" if n == 0 else None)


def draw_terrain(plan, ax, floor):
    """The terrain of ``plan``: solid ground down to y = ``floor`` [m], each segment coloured by its friction;
    with a measured profile, its points as small dots over the simplified polyline (`draw_profile_points`)."""
    vertices = np.asarray(plan.scenario["terrain"]["vertices"], dtype=float)
    ax.fill(np.r_[vertices[:, 0], vertices[-1, 0], vertices[0, 0]], np.r_[vertices[:, 1], floor, floor],
            color=to_mpl(GROUND_COLOR), zorder=GROUND_Z, gid=GROUND)
    for i, m in enumerate(plan.scenario["terrain"]["mu"]):
        ax.plot(*vertices[i:i + 2].T, color=to_mpl(friction_color(m)), lw=3, zorder=TERRAIN_Z, gid=TERRAIN,
                label="terrain (colour: friction)" if i == 0 else None)
    profile = plan.scenario["terrain"].get("profile")
    if profile is not None:
        draw_profile_points(ax, profile)


def profile_label(profile):
    """The legend label of a profile's points: how far they are from the polyline drawn, and the tolerance."""
    return (f"measured points, largest error {1000 * profile['error']:.1f} mm from the polyline "
            f"(tolerance {1000 * profile['tolerance']:g} mm)")


def draw_profile_points(ax, profile):
    """The measured points of ``profile`` (a plan's scenario.terrain.profile) as small dark dots."""
    points = np.asarray(profile["points"], dtype=float)
    ax.plot(*points.T, ".", color="0.15", ms=1.5, zorder=PROFILE_Z, gid=PROFILE_POINTS, label=profile_label(profile))


def draw_pose(ax, knot, lifted=None, alpha=1.0, lw=1.6):
    """The legs of ``knot`` (base to pad, in the leg's colour; leg ``lifted`` dotted) and its base, a hollow square."""
    for leg, pad in enumerate(knot.pads):
        ax.plot([knot.base[0], pad[0]], [knot.base[1], pad[1]], ":" if leg == lifted else "-",
                color=leg_hex(leg), lw=lw, alpha=alpha, zorder=4, gid=POSE_LEG)
    ax.plot(*knot.base, "s", mfc="none", mec=to_mpl(BASE_COLOR), mew=1.8, ms=7, alpha=alpha, zorder=5, gid=POSE_BASE)


def key_poses(plan):
    """``[(g, knot, lifted leg or None)]``: the poses `draw_plan` draws, in plan order (module doc)."""
    detailed, last = is_detailed(plan), len(plan.knots) - 1
    out = []
    for g, (p, i, knot) in enumerate(plan.knots):
        if knot.liftoff:
            out.append((g, knot, plan.phases[p].swing_leg))
        elif g in (0, last) or (detailed and i == 0):
            out.append((g, knot, None))
    return out


def legend_handles(plan):
    """Legend entries that no drawn artist carries: one per leg, the dotted lifting leg, the base squares."""
    legs = len(plan.knots[0][2].pads)
    handles = [Line2D([], [], color=leg_hex(leg), lw=1.6, label=f"leg {leg}") for leg in range(legs)]
    handles.append(Line2D([], [], color="0.25", lw=1.6, ls=":", label="lifting leg, at its liftoff (dotted)"))
    pale = "touchdowns and ends" if is_detailed(plan) else "start and end"
    handles.append(Line2D([], [], ls="none", marker="s", mfc="none", mec=to_mpl(BASE_COLOR), mew=1.8, ms=7,
                          label=f"base: at liftoff (dark), at {pale} (pale)"))
    return handles


def draw_plan(plan, ax, xlim=None, ylim=None, title=True, legend=True):
    """Draw ``plan`` into the matplotlib axes ``ax`` (world frame, y up, equal aspect).

    ``xlim``, ``ylim``: the window shown (default: the whole plan); ``legend``: a legend to the right
    of the axes (`write_plan_figure` puts one below the figure instead).
    """
    bounds = R.plan_bounds(plan)
    xlim, ylim = xlim or (bounds.xmin, bounds.xmax), ylim or (bounds.ymin, bounds.ymax)
    draw_terrain(plan, ax, bounds.ymin - 1.0)
    box = R.box_of(plan)
    top = blended_transform_factory(ax.transData, ax.transAxes)
    first_liftoff = True
    for _, knot, lifted in key_poses(plan):
        draw_pose(ax, knot, lifted, alpha=1.0 if knot.liftoff else 0.45)
        if not knot.liftoff:
            continue
        polygon = R.robust_polygon(knot, box, bounds)
        if len(polygon):
            ax.add_patch(Polygon(polygon, closed=True, fc=to_mpl(ROBUST_COLOR, FILL_ALPHA), ec=to_mpl(ROBUST_COLOR),
                                 lw=1.0, zorder=REGION_Z, gid=ROBUST,
                                 label="robust region at liftoff" if first_liftoff else None))
        where = (knot.base[0] - xlim[0]) / (xlim[1] - xlim[0])
        if 0.0 <= where <= 1.0:         # a pose of another row is labelled there
            align = "left" if where < 0.05 else "right" if where > 0.95 else "center"    # never cut at an edge
            ax.text(knot.base[0], 0.97, f"lift leg {lifted}", transform=top, ha=align, va="top", fontsize=8,
                    color=leg_hex(lifted), zorder=20, gid=LIFT_LABEL, path_effects=HALO)
        first_liftoff = False
    _draw_motion(plan, ax, is_detailed(plan))
    footholds = np.array([f["point"] for f in plan.footholds], dtype=float)
    ax.plot(*footholds.T, "o", mfc="white", mec="black", ms=6, zorder=6, label="footholds")
    com = np.array([k.com for _, _, k in plan.knots], dtype=float)
    ax.plot(*com.T, "-", color=to_mpl(COM_COLOR), lw=1.8, zorder=7, marker=".", ms=4, gid=COM_PATH, label="COM path")
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m] (gravity down)")
    if title:
        ax.set_title(_title(plan), fontsize=10)
    if legend:
        ax.legend(handles=legend_handles(plan) + ax.get_legend_handles_labels()[0], loc="upper left",
                  bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, fontsize=8, framealpha=0.9)
    return ax


def _title(plan):
    name = plan.scenario.get("name", "plan")
    return f"{name}: {plan.status}, cost {plan.cost:.4g}, {len(plan.knots)} knots in {len(plan.phases)} phases"


def row_windows(plan, margin=0.4):
    """``[(xlim, ylim)]``: the rows of the picture, consecutive x windows (slightly overlapping), each with
    the y range of the knots and terrain inside it, plus ``margin`` [m]."""
    bounds = R.plan_bounds(plan, margin)
    width, height = bounds.xmax - bounds.xmin, bounds.ymax - bounds.ymin
    rows = max(1, math.ceil(width / (ROW_ASPECT * height)))
    if rows == 1:
        return [((bounds.xmin, bounds.xmax), (bounds.ymin, bounds.ymax))]
    points = np.array([q for _, _, k in plan.knots for q in (k.com, k.base, *k.pads)], dtype=float)
    vertices = np.asarray(plan.scenario["terrain"]["vertices"], dtype=float)
    step, overlap = width / rows, ROW_OVERLAP * width / rows
    out = []
    for r in range(rows):
        x0 = max(bounds.xmin, bounds.xmin + r * step - overlap)
        x1 = min(bounds.xmax, bounds.xmin + (r + 1) * step + overlap)
        inside = points[(points[:, 0] >= x0 - margin) & (points[:, 0] <= x1 + margin), 1]
        under = vertices[(vertices[:, 0] >= x0) & (vertices[:, 0] <= x1), 1]
        ys = np.concatenate([inside, under, np.interp([x0, x1], vertices[:, 0], vertices[:, 1])])
        out.append(((x0, x1), (float(ys.min() - margin), float(ys.max() + margin))))
    return out


LEGEND_COLUMN = 2.6       # [in] width of one legend column at 8 pt
LEGEND_ROW = 0.2          # [in] height of one legend row at 8 pt


def write_plan_figure(plan, path):
    """Write the plan picture as a PNG at ``path``, atomically; returns the path."""
    windows = row_windows(plan)
    ratios = [(y1 - y0) / (x1 - x0) for (x0, x1), (y0, y1) in windows]
    axes_width = min(AXES_WIDTH, MAX_ROW_HEIGHT / max(ratios))
    width = axes_width + 1.2                                     # the y label
    columns = max(1, min(4, int(width // LEGEND_COLUMN)))        # as many legend columns as fit the width
    height = sum(axes_width * r for r in ratios) + 0.75 * len(windows) + 0.5     # the axes, their labels, title
    fig, axes = plt.subplots(len(windows), 1, figsize=(width, height), squeeze=False,
                             height_ratios=ratios, layout="constrained")
    try:
        for r, (ax, (xlim, ylim)) in enumerate(zip(axes[:, 0], windows)):
            draw_plan(plan, ax, xlim, ylim, title=r == 0, legend=False)
        drawn = {h.get_label(): h for ax in axes[:, 0] for h in ax.get_legend_handles_labels()[0]}
        handles = legend_handles(plan) + list(drawn.values())
        fig.set_figheight(height + LEGEND_ROW * -(-len(handles) // columns))
        fig.legend(handles=handles, loc="outside lower center", ncol=columns, fontsize=8, frameon=False)
    except BaseException:
        plt.close(fig)
        raise
    return save_png(fig, path, DPI, tight=True)         # trims what the equal aspect leaves empty
