"""Rimon et al. Fig. 10: the 3-2-3 quasi-static maneuver, drawn from a real plan as panels of key postures.

The paper's Fig. 10 (Sec. VI-C) shows one full cycle on 1 m segments at +-30 deg: (a), (b) the initial
three-legged phase, the COM moving inside the stable strip E^S to the equilibrium line of the two legs
that stay; (c) the bounded-sliding two-legged phase, with the lower cone A(theta_max) of Lemma 6.2 for
a 0.2 m sliding tolerance and the COM path during the lift; (d), (e) the next three-legged phase;
(f) the second swing; (g), (h) the final three-legged phase. `maneuver_panels` takes those postures
from a plan's knots: the first knot, then per swing its liftoff, its swing and its touchdown (the first
knot of the next stance phase), then the last knot; the default scenario (two swings) gives (a)-(h).

Each panel draws the terrain, the legs (the lifting leg dotted, the swinging one at every air knot),
the COM, the friction cone at every loaded contact and the nominal contact forces (the weight alone,
`viz.regions.nominal_forces`), and the region the paper draws there: E^S of a three-legged stance, the
two-legged stable half-line and A(theta_max) at a liftoff and during a swing. During a swing it adds the
COM path and the largest footprint excursion the plan predicts at each loaded contact (the "net
sliding incurred at the contact"). Regions are recomputed from the plan's contacts (`viz.regions`).
"""

import math
import string
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch, Polygon  # noqa: E402
import numpy as np  # noqa: E402

from . import regions as R  # noqa: E402
from .palette import (BASE_COLOR, COM_COLOR, FILL_ALPHA, FORCE_COLOR, FRICTION_CONE_COLOR, SLIDING_CONE_COLOR,  # noqa: E402
                      STABLE_COLOR, leg_hex, to_mpl)
from .plan_figure import HALO, draw_pose, draw_terrain  # noqa: E402
from .png import save_png  # noqa: E402

DPI = 160
NAME = "rimon_fig10"
PANEL_WIDTH = 6.0         # [in]
CONE_LENGTH = 0.22        # [m] drawn length of a friction-cone edge
FORCE_SCALE = 0.45        # [m] arrow length of a force equal to the robot's weight
# the palette's colours, as in the rerun view and the plan figure (viz/palette.py)
STABLE, SLIDING, COM_RGBA = to_mpl(STABLE_COLOR), to_mpl(SLIDING_CONE_COLOR), to_mpl(COM_COLOR)
CONE_RGBA, FORCE_RGBA = to_mpl(FRICTION_CONE_COLOR), to_mpl(FORCE_COLOR)

CONE = r"cone $A(\theta_{max})$"

# gid of the artists that tests find
COM, COM_PATH, SWING_GHOST, STABLE_REGION, SLIDING_CONE, FRICTION_CONE, FORCE = (
    "com", "com_path", "swing_ghost", "stable_region", "sliding_cone", "friction_cone", "force")


@dataclass(frozen=True)
class Panel:
    """One key posture: ``kind`` is "stance", "liftoff", "swing" or "touchdown"; ``g`` the plan knot shown
    (the swing's highest air knot for a swing); ``knots`` the plan knots it covers (a swing: its liftoff
    through its touchdown); ``leg`` the lifting or swinging leg."""

    letter: str
    kind: str
    g: int
    knots: tuple
    leg: int | None
    caption: str


def maneuver_panels(plan):
    """The `Panel` of every key posture of ``plan``, in plan order (module doc)."""
    knots = plan.knots
    last = len(knots) - 1
    raw = [("stance", 0, (0,), None, "initial three-legged stance, COM inside $E^S$")]
    for leg, along in R.swing_knots(plan):
        liftoff, touchdown = along[0], along[-1]
        lands = knots[touchdown][0] != knots[liftoff][0]   # a plan cut off in a swing has no touchdown
        highest = max(along[1:-1] or along, key=lambda g: knots[g][2].pads[leg][1])
        raw += [("liftoff", liftoff, (liftoff,), leg, f"liftoff of leg {leg}: COM on the two-leg line, {CONE}"),
                ("swing", highest, along, leg, f"swing of leg {leg}: bounded sliding, COM path")]
        if lands:
            raw.append(("touchdown", touchdown, (touchdown,), leg, f"touchdown of leg {leg}: new three-legged stance"))
    if raw[-1][0] != "swing" and raw[-1][1] != last:
        raw.append(("stance", last, (last,), None, "final three-legged stance, COM moved forward"))
    panels = []
    for n, (kind, g, covered, leg, caption) in enumerate(raw):
        p, i, _ = knots[g]
        letter = string.ascii_lowercase[n] if n < 26 else str(n)
        title = f"({letter}) plan knot {g} (phase {p}, knot {i}): {caption}"
        panels.append(Panel(letter, kind, g, covered, leg, title))
    return panels


def _draw_contacts(ax, knot, box, weight):
    """The friction cone of every loaded contact and the nominal contact forces."""
    for contact in R.contacts_of(knot):
        x = np.asarray(contact.point)
        wedge = [x, x + CONE_LENGTH * np.asarray(contact.edges[0]), x + CONE_LENGTH * np.asarray(contact.edges[1])]
        ax.add_patch(Polygon(wedge, closed=True, fc=to_mpl(FRICTION_CONE_COLOR, FILL_ALPHA), ec=CONE_RGBA, lw=0.8,
                             zorder=3.2, gid=FRICTION_CONE))
    forces = R.nominal_forces(knot, box, weight)
    if forces is None:
        return
    for contact, force in zip(knot.contacts, forces):
        vector = np.asarray(force) * (FORCE_SCALE / weight)
        ax.annotate("", contact.point + vector, contact.point, zorder=8,
                    arrowprops=dict(arrowstyle="-|>", color=FORCE_RGBA, lw=1.3, shrinkA=0, shrinkB=0), gid=FORCE)


def _draw_stable(ax, knot, bounds):
    kind, shape = R.stable_shape(knot, bounds)
    if not len(shape):
        return
    if kind == "line":
        ax.plot(*shape.T, color=STABLE, lw=4, solid_capstyle="butt", zorder=2.5, gid=STABLE_REGION)
    else:
        ax.add_patch(Polygon(shape, closed=True, fc=to_mpl(STABLE_COLOR, FILL_ALPHA), ec=STABLE, lw=1.0, zorder=1,
                             gid=STABLE_REGION))


def _draw_sliding_cone(ax, liftoff, plan, bounds):
    tolerance = plan.scenario["stability"]["sliding_tolerance"]
    cone = R.sliding_polygon(liftoff, tolerance, bounds)
    if len(cone):
        ax.add_patch(Polygon(cone, closed=True, fc=to_mpl(SLIDING_CONE_COLOR, FILL_ALPHA), ec=SLIDING, lw=1.0,
                             zorder=1.5, gid=SLIDING_CONE))


def _draw_excursions(ax, knots, along):
    """Per loaded contact of a swing, the largest footprint excursion the plan predicts, written under it."""
    shown = [knots[g][2] for g in along if knots[g][2].predicted_sliding]
    if not shown:
        return
    for c, contact in enumerate(knots[along[0]][2].contacts):
        worst = max(abs(k.predicted_sliding["excursion"][c]) for k in shown)
        ax.annotate(f"slide ≤ {100 * worst:.1f} cm", contact.point, xytext=(0, -14), textcoords="offset points",
                    ha="center", va="top", fontsize=7, zorder=20, path_effects=HALO)


def draw_panel(ax, plan, panel, bounds):
    """Draw one `Panel` of ``plan`` into ``ax``."""
    knots = plan.knots
    knot = knots[panel.g][2]
    draw_terrain(plan, ax, bounds.ymin - 1.0)
    if panel.kind in ("stance", "touchdown"):
        _draw_stable(ax, knot, bounds)
    else:
        liftoff = knots[panel.knots[0]][2]
        _draw_stable(ax, liftoff, bounds)
        _draw_sliding_cone(ax, liftoff, plan, bounds)
    if panel.kind == "swing":
        swing = [knots[g][2] for g in panel.knots]
        for ghost in swing[1:-1]:
            ax.plot([ghost.base[0], ghost.pads[panel.leg][0]], [ghost.base[1], ghost.pads[panel.leg][1]], "-",
                    color=leg_hex(panel.leg), lw=0.8, alpha=0.35, zorder=3.5, gid=SWING_GHOST)
        ax.plot(*np.array([k.pads[panel.leg] for k in swing]).T, "-", color=leg_hex(panel.leg), lw=1.0,
                marker="o", ms=2.5, zorder=6)
        ax.plot(*np.array([k.com for k in swing]).T, "-", color=COM_RGBA, lw=1.4, marker=".", ms=4, zorder=7,
                gid=COM_PATH)
        _draw_excursions(ax, knots, panel.knots)
    _draw_contacts(ax, knot, R.box_of(plan), R.weight(plan))
    draw_pose(ax, knot, lifted=panel.leg if panel.kind == "liftoff" else None)
    loaded = np.array([c.point for c in knot.contacts], dtype=float)
    ax.plot(*loaded.T, "o", mfc="white", mec="black", ms=5, zorder=6)
    ax.plot(*knot.com, "o", color=COM_RGBA, mec="black", ms=8, zorder=9, gid=COM)
    ax.set_xlim(bounds.xmin, bounds.xmax)
    ax.set_ylim(bounds.ymin, bounds.ymax)
    ax.set_aspect("equal")
    ax.set_title(panel.caption, fontsize=9, loc="left")
    ax.set_xlabel("x [m]", fontsize=8)
    ax.set_ylabel("y [m]", fontsize=8)
    ax.tick_params(labelsize=7)


def legend_handles(plan):
    legs = len(plan.knots[0][2].pads)
    return ([Line2D([], [], color=leg_hex(leg), lw=1.6, label=f"leg {leg}") for leg in range(legs)]
            + [Line2D([], [], color="0.25", lw=1.6, ls=":", label="lifting leg at liftoff (dotted)"),
               Line2D([], [], color="0.25", lw=0.8, alpha=0.5, label="swinging leg at its air knots"),
               Line2D([], [], ls="none", marker="s", mfc="none", mec=to_mpl(BASE_COLOR), mew=1.8, ms=7, label="base"),
               Line2D([], [], color=COM_RGBA, mec="black", ls="none", marker="o", ms=8, label="COM"),
               Line2D([], [], color=COM_RGBA, lw=1.4, marker=".", label="COM path during the swing"),
               Patch(fc=to_mpl(STABLE_COLOR, FILL_ALPHA), ec=STABLE, label="stable region $E^S$ (strip or half-line)"),
               Patch(fc=to_mpl(SLIDING_CONE_COLOR, FILL_ALPHA), ec=SLIDING,
                     label=r"bounded-sliding cone $A(\theta_{max})$"),
               Patch(fc=to_mpl(FRICTION_CONE_COLOR, FILL_ALPHA), ec=CONE_RGBA, label="friction cone"),
               Line2D([], [], color=FORCE_RGBA, lw=1.3, marker=">", ms=5, label="contact force (weight alone)")])


def maneuver_figure(plan):
    """The matplotlib figure of the maneuver of ``plan``: two panels a row, one legend below."""
    panels = maneuver_panels(plan)
    bounds = R.plan_bounds(plan, margin=0.25)
    aspect = (bounds.ymax - bounds.ymin) / (bounds.xmax - bounds.xmin)
    rows = math.ceil(len(panels) / 2)
    fig, axes = plt.subplots(rows, 2, figsize=(2 * PANEL_WIDTH, rows * (PANEL_WIDTH * aspect + 0.6) + 1.6),
                             squeeze=False, layout="constrained")
    try:
        for ax, panel in zip(axes.flat, panels):
            draw_panel(ax, plan, panel, bounds)
        for ax in axes.flat[len(panels):]:
            ax.set_visible(False)
        name = plan.scenario.get("name", "plan")
        fig.suptitle(f"Rimon et al. Fig. 10: the 3-2-3 maneuver, planned ({name}: {plan.status}, "
                     f"sliding tolerance {plan.scenario['stability']['sliding_tolerance']:g} m)", fontsize=11)
        fig.legend(handles=legend_handles(plan), loc="outside lower center", ncol=4, fontsize=8, frameon=False)
    except BaseException:
        plt.close(fig)
        raise
    return fig


def fig10(out_dir, plan):
    """Rimon et al. Fig. 10: the full 3-2-3 maneuver of the default scenario, planned, as key postures.

    ``plan``: a verified plan (`climb figures` plans the shipped zigzag_30, or ``--scenario FILE``).
    """
    return save_png(maneuver_figure(plan), Path(out_dir) / f"{NAME}.png", DPI)


FIGURES = {NAME: fig10}
"""Figure name -> ``fn(out_dir) -> path``, as in `viz.figures_equilibrium`."""
