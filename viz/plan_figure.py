"""A matplotlib picture of a whole plan: terrain (friction as colour), the stance at every phase start
and liftoff, the COM path, and the robust region (Or & Rimon Thm. 2) of the two-leg stance at each liftoff.

Regions come from `viz.regions` (recomputed with `models` from the plan's contacts).
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
from matplotlib.patches import Polygon  # noqa: E402
import numpy as np  # noqa: E402

from . import regions as R  # noqa: E402
from .png import save_png  # noqa: E402
from .recording import CONE_REGION_COLOR, LEG_COLORS, ROBUST_COLOR, friction_color  # noqa: E402

DPI = 130


def _rgb(color):
    return tuple(c / 255 for c in color)


def draw_plan(plan, ax):
    """Draw ``plan`` into the matplotlib axes ``ax`` (world frame, y up, equal aspect)."""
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
        ax.plot(*knot.base, "s", color="#34495e", ms=6, alpha=alpha, zorder=5)
        if liftoff:
            polygon = R.robust_polygon(knot, box, bounds)
            if len(polygon):
                label = "robust region at liftoff" if first_liftoff else None
                ax.add_patch(Polygon(polygon, closed=True, fc=(*_rgb(ROBUST_COLOR), 0.18), ec=_rgb(ROBUST_COLOR),
                                     lw=1.2, zorder=3, gid="robust", label=label))
            ax.annotate(f"lift leg {lifted}", knot.com, textcoords="offset points", xytext=(6, 8), fontsize=8,
                        color=_rgb(CONE_REGION_COLOR))
            first_liftoff = False
    footholds = np.array([f["point"] for f in plan.footholds], dtype=float)
    ax.plot(*footholds.T, "o", mfc="white", mec="black", ms=6, zorder=6, label="footholds")
    com = np.array([k.com for _, _, k in knots], dtype=float)
    ax.plot(*com.T, "-", color="#e74c3c", lw=1.5, zorder=7, label="COM path")
    ax.plot(*com.T, ".", color="#e74c3c", ms=4, zorder=7)
    ax.set_xlim(bounds.xmin, bounds.xmax)
    ax.set_ylim(bounds.ymin, bounds.ymax)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m] (gravity down)")
    name = plan.scenario.get("name", "plan")
    ax.set_title(f"{name}: {plan.status}, cost {plan.cost:.4g}, {len(knots)} knots in {len(plan.phases)} phases",
                 fontsize=10)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
    return ax


def write_plan_figure(plan, path):
    """Write the plan picture as a PNG at ``path``, atomically; returns the path."""
    fig, ax = plt.subplots(figsize=(10, 5.5))
    try:
        draw_plan(plan, ax)
        fig.tight_layout()
    except BaseException:
        plt.close(fig)
        raise
    return save_png(fig, path, DPI)
