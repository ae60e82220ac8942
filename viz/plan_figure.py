"""A matplotlib picture of a whole plan: terrain (friction as colour), the stance at every phase start
and liftoff, the COM path, the robust region (Or & Rimon Thm. 2) of the two-leg stance at each liftoff,
and the motion between knots, so that one sees pads and legs stay above the terrain along the motion:

- the base path, the polyline through every knot's base;
- every swing's pad path, the polyline from the liftoff foothold through the air knots to the touchdown
  foothold, in the leg's colour, with a small marker at each knot;
- ghost legs (thin, translucent): the swinging leg at every air knot and at the midpoint of every
  interval of the swing, and the loaded legs at a third and two thirds of the swing.

The motion is the plan's motion model (planner/motion.py): between consecutive knots, in plan order,
the base and every pad move on straight lines at one common parameter, so a body's path is the
polyline through its knot positions, and a leg at an instant between knots is the segment from the
interpolated base to the interpolated pad. `viz` does not import `planner`; the few lines of
interpolation are here (`_at`).

Long plans are drawn in rows, consecutive windows of x (`ROW_ASPECT`), each with its own y range, so
the picture keeps a readable scale; the legend sits below the axes, never over the robot.
Regions come from `viz.regions` (recomputed with `models` from the plan's contacts).
"""

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.patheffects as pe  # noqa: E402  (the backend must be chosen first)
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402
from matplotlib.transforms import offset_copy  # noqa: E402
import numpy as np  # noqa: E402

from . import regions as R  # noqa: E402
from .png import save_png  # noqa: E402
from .recording import (BASE_COLOR, CONE_REGION_COLOR, LEG_COLORS, ROBUST_COLOR, friction_color,  # noqa: E402
                        swing_knots)

DPI = 130
ROW_ASPECT = 3.5          # widest width/height of one row; a wider plan is split into rows (x windows)
ROW_OVERLAP = 0.04        # fraction of a row's width repeated on either side of it
MAX_ROW_HEIGHT = 6.0      # [in] tallest axes of one row
AXES_WIDTH = 9.8          # [in] widest axes

# gid of the motion artists (tests and later tools find them by gid)
SWING_PATH, BASE_PATH, GHOST_LEG = "swing_path", "base_path", "ghost_leg"


def _rgb(color):
    return tuple(c / 255 for c in color)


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
            for leg, along in swing_knots(plan) if len(along) >= 2]


def _draw_motion(plan, ax):
    """Base path, swing paths and ghost legs (module doc)."""
    bases = np.array([k.base for _, _, k in plan.knots], dtype=float)
    ax.plot(*bases.T, "-", color=_rgb(BASE_COLOR), lw=0.8, alpha=0.55, marker=".", ms=2.5, zorder=5,
            gid=BASE_PATH, label="base path")
    first_ghost = True
    for n, (leg, base, pads) in enumerate(_swings(plan)):
        intervals = len(base) - 1
        ghosts = [(leg, s) for s in np.arange(0.5, intervals, 0.5)]            # air knots and midpoints
        ghosts += [(other, s) for s in (intervals / 3, 2 * intervals / 3)
                   for other in range(pads.shape[1]) if other != leg]            # the loaded legs
        for which, s in ghosts:
            b, q = _at(base, s), _at(pads[:, which], s)
            ax.plot([b[0], q[0]], [b[1], q[1]], "-", color=_rgb(LEG_COLORS[which % 3]), lw=0.7, alpha=0.3,
                    zorder=3.5, gid=GHOST_LEG, label="legs between knots" if first_ghost else None)
            first_ghost = False
        ax.plot(*pads[:, leg].T, "-", color=_rgb(LEG_COLORS[leg % 3]), lw=1.1, alpha=0.85, marker="o", ms=2.5,
                zorder=6, gid=SWING_PATH, label="swing path (colour: leg)" if n == 0 else None)


def draw_plan(plan, ax, xlim=None, ylim=None, title=True, legend=True):
    """Draw ``plan`` into the matplotlib axes ``ax`` (world frame, y up, equal aspect).

    ``xlim``, ``ylim``: the window shown (default: the whole plan); ``legend``: a legend to the right
    of the axes (`write_plan_figure` puts one below the figure instead).
    """
    bounds = R.plan_bounds(plan)
    vertices = np.asarray(plan.scenario["terrain"]["vertices"], dtype=float)
    mu = plan.scenario["terrain"]["mu"]
    floor = bounds.ymin - 1.0
    ax.fill(np.r_[vertices[:, 0], vertices[-1, 0], vertices[0, 0]], np.r_[vertices[:, 1], floor, floor],
            color="#e8e2d8", zorder=0)
    for i, m in enumerate(mu):
        ax.plot(*vertices[i:i + 2].T, color=_rgb(friction_color(m)), lw=3, zorder=2,
                label="terrain (colour: friction)" if i == 0 else None)
    box = R.box_of(plan)
    knots = plan.knots
    first_liftoff = True
    for p, i, knot in knots:
        liftoff = knot.liftoff
        if not (i == 0 or liftoff or (p == len(plan.phases) - 1 and i == len(plan.phases[p].knots) - 1)):
            continue
        lifted = plan.phases[p].swing_leg if liftoff else None
        alpha = 1.0 if liftoff else 0.45
        for leg, pad in enumerate(knot.pads):
            style = ":" if leg == lifted else "-"
            ax.plot([knot.base[0], pad[0]], [knot.base[1], pad[1]], style, color=_rgb(LEG_COLORS[leg % 3]),
                    lw=1.6, alpha=alpha, zorder=4)
        ax.plot(*knot.base, "s", color=_rgb(BASE_COLOR), ms=6, alpha=alpha, zorder=5)
        if liftoff:
            polygon = R.robust_polygon(knot, box, bounds)
            if len(polygon):
                label = "robust region at liftoff" if first_liftoff else None
                ax.add_patch(Polygon(polygon, closed=True, fc=(*_rgb(ROBUST_COLOR), 0.18), ec=_rgb(ROBUST_COLOR),
                                     lw=1.2, zorder=3, gid="robust", label=label))
            ax.annotate(f"lift leg {lifted}", knot.base, textcoords="offset points", xytext=(0, 9), ha="center",
                        fontsize=8, color=_rgb(CONE_REGION_COLOR), zorder=9,
                        path_effects=[pe.withStroke(linewidth=2.5, foreground="white")])
            first_liftoff = False
    _draw_motion(plan, ax)
    footholds = np.array([f["point"] for f in plan.footholds], dtype=float)
    ax.plot(*footholds.T, "o", mfc="white", mec="black", ms=6, zorder=6, label="footholds")
    com = np.array([k.com for _, _, k in knots], dtype=float)
    ax.plot(*com.T, "-", color="#e74c3c", lw=1.5, zorder=7, label="COM path")
    ax.plot(*com.T, ".", color="#e74c3c", ms=4, zorder=7)
    ax.set_xlim(*(xlim or (bounds.xmin, bounds.xmax)))
    ax.set_ylim(*(ylim or (bounds.ymin, bounds.ymax)))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m] (gravity down)")
    if title:
        ax.set_title(_title(plan), fontsize=10)
    if legend:
        ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, fontsize=8, framealpha=0.9)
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


def write_plan_figure(plan, path):
    """Write the plan picture as a PNG at ``path``, atomically; returns the path."""
    windows = row_windows(plan)
    ratios = [(y1 - y0) / (x1 - x0) for (x0, x1), (y0, y1) in windows]
    axes_width = min(AXES_WIDTH, MAX_ROW_HEIGHT / max(ratios))
    height = sum(axes_width * r for r in ratios) + 0.75 * len(windows) + 1.2   # labels, title, legend
    fig, axes = plt.subplots(len(windows), 1, figsize=(axes_width + 1.2, height), squeeze=False,
                             height_ratios=ratios, layout="constrained")
    try:
        for r, (ax, (xlim, ylim)) in enumerate(zip(axes[:, 0], windows)):
            draw_plan(plan, ax, xlim, ylim, title=r == 0, legend=False)
        below = offset_copy(axes[-1, 0].transAxes, fig=fig, y=-36, units="points")    # under the x label
        axes[-1, 0].legend(*axes[0, 0].get_legend_handles_labels(), loc="upper center", bbox_to_anchor=(0.5, 0.0),
                           bbox_transform=below, ncol=4, fontsize=8, frameon=False)
    except BaseException:
        plt.close(fig)
        raise
    return save_png(fig, path, DPI, tight=True)         # trims what the equal aspect leaves empty
