"""The SMT paper's stability figures, recomputed from `models.stability` (Rimon et al. Figs. 5, 7, 8, 9).

Each entry of `FIGURES` (rimon_fig5, ...) is ``fn(out_dir: pathlib.Path) -> pathlib.Path`` and writes one PNG
(rimon_fig5.png, ...).
Everything drawn (lines, points, regions) comes from the model functions; only the stances
are chosen here.
"""

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import matplotlib.patheffects as pe  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from models import Contact  # noqa: E402
from models.sliding import sliding_cone, sliding_lever_arms  # noqa: E402
from models.stability import (equilibrium_region, frictionless_multipliers, normal_intersection,  # noqa: E402
                              stability_points_z, stable_region)
from .png import save_png  # noqa: E402

TERRAIN = "#6b4f2a"
NORMAL = "#1f77b4"
STABLE = "#2ca02c"
EQUIL = "#ff7f0e"
DPI = 160
HALO = [pe.withStroke(linewidth=3, foreground="white")]     # a label stays readable over the lines it meets


def _contact(x, angle, radius=0.0, mu=0.0):
    """A contact whose normal is ``angle`` [rad] from the vertical (positive leans left, CCW)."""
    return Contact(x, (-math.sin(angle), math.cos(angle)), mu, math.inf if radius == 0 else 1.0 / radius)


def _draw_contact(ax, c, half=0.6, normal_len=None, label=None):
    (x, y), (nx, ny) = c.point, c.normal
    tx, ty = -ny, nx
    ax.plot([x - half * tx, x + half * tx], [y - half * ty, y + half * ty], color=TERRAIN, lw=3,
            solid_capstyle="butt")
    # hatching under the support
    for s in np.linspace(-half, half, 7):
        bx, by = x + s * tx, y + s * ty
        ax.plot([bx, bx - 0.12 * nx - 0.08 * tx], [by, by - 0.12 * ny - 0.08 * ty], color=TERRAIN, lw=0.8)
    if c.pad_radius > 0:
        r = c.pad_radius
        ax.add_patch(Circle((x + r * nx, y + r * ny), r, fill=False, color="0.3", lw=1.2))
    if normal_len:
        ax.annotate("", (x + normal_len * nx, y + normal_len * ny), (x, y),
                    arrowprops=dict(arrowstyle="->", color=NORMAL, lw=1.5))
    if label:
        ax.annotate(label, (x, y), (x - 0.25 * tx - 0.25 * nx, y - 0.25 * ty - 0.25 * ny), fontsize=9,
                    ha="center", va="center", path_effects=HALO)


def _world_axes(ax, xlim, ylim):
    """Limits, equal aspect and the world-frame axis labels of a physical-stance panel."""
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m] (gravity down)")


def _normal_line(ax, c, lo=-1.0, hi=6.0, **kw):
    (x, y), (nx, ny) = c.point, c.normal
    ax.plot([x + lo * nx, x + hi * nx], [y + lo * ny, y + hi * ny], ls="--", color=NORMAL, lw=0.9, **kw)


def _save(fig, out_dir, name):
    """Write the figure of Rimon et al.'s figure ``name`` (e.g. "fig7") as ``rimon_<name>.png``."""
    return save_png(fig, Path(out_dir) / f"rimon_{name}.png", DPI, tight=True)


def _wrench(c):
    return np.array([c.normal[0], c.normal[1], c.point[0] * c.normal[1] - c.point[1] * c.normal[0]])


def fig5(out_dir):
    """Rimon et al. Fig. 5: the line of gravity wrenches and the normal cone, for one, two and three contacts.

    Both are drawn as the slice v_y = 1 of T_q R^3.
    In the plane v_y = 1 (coordinates v_x, omega) a cone generator eta_i with eta_y > 0 is the
    point eta_i / eta_y, N is the convex hull of those points, and L (all (0, 1, x_cm)) is the
    vertical line v_x = 0; L meets N where omega = x_cm is an equilibrium.
    """
    stances = {
        "(a) k = 1": [_contact((0.4, 0.0), -0.35)],
        "(b) k = 2": [_contact((-1.0, 0.0), -0.45), _contact((1.0, 0.3), 0.6)],
        "(c) k = 3": [_contact((-1.0, 0.0), -0.45), _contact((1.0, 0.3), 0.6), _contact((0.2, -0.3), -0.1)],
    }
    fig, axes = plt.subplots(2, 3, figsize=(12, 7.2), gridspec_kw=dict(height_ratios=[1, 1.1]))
    for col, (title, contacts) in enumerate(stances.items()):
        ax = axes[0, col]
        for i, c in enumerate(contacts):
            _draw_contact(ax, c, half=0.35, normal_len=0.7, label=f"$x_{i + 1}$")
            _normal_line(ax, c, lo=0, hi=3.0)
        region = equilibrium_region(contacts)
        lo, hi = region.x_interval
        if region.kind == "line":
            ax.axvline(lo, color=EQUIL, lw=2, label="equilibrium region E")
        elif not region.is_empty:
            ax.axvspan(lo, hi, color=EQUIL, alpha=0.25, label="equilibrium region E")
        else:
            ax.text(0, 2.3, "E empty: $\\hat n_1 \\neq e$", ha="center", color="0.3")
        ax.set_title(f"{title}: physical stance")
        _world_axes(ax, (-2, 2), (-0.8, 2.8))
        if not region.is_empty:
            ax.legend(loc="upper left", fontsize=8)

        ax = axes[1, col]
        pts = np.array([[w[0] / w[1], w[2] / w[1]] for w in map(_wrench, contacts)])
        if len(pts) >= 3:
            ax.add_patch(Polygon(pts, closed=True, color=NORMAL, alpha=0.2, label="N(q) slice"))
        elif len(pts) == 2:
            ax.plot(pts[:, 0], pts[:, 1], color=NORMAL, lw=4, alpha=0.5, label="N(q) slice")
        ax.plot(pts[:, 0], pts[:, 1], "o", color=NORMAL)
        for i, (px, py) in enumerate(pts):
            ax.annotate(f"$\\eta_{i + 1}/\\eta_{{{i + 1},y}}$", (px, py), (6, 4), textcoords="offset points",
                        fontsize=9, path_effects=HALO)
        ax.axvline(0, color="k", lw=1.2, label="L: $(0, 1, x_{cm})$")
        if not region.is_empty:
            lo, hi = region.x_interval
            if lo == hi:
                ax.plot(0, lo, "o", color=EQUIL, ms=10, mec="k", label="$L \\cap N$")
            else:
                ax.plot([0, 0], [lo, hi], color=EQUIL, lw=5, solid_capstyle="round", label="$L \\cap N$")
        ax.set_xlabel("$v_x$ [-] (slice $v_y = 1$)")
        ax.set_ylabel("$\\omega$ [m] (= $x_{cm}$ on L)")
        ax.set_xlim(-1.2, 1.2)
        ax.set_ylim(-1.5, 2.5)
        ax.grid(alpha=0.3)
        ax.legend(loc="lower left", fontsize=8)
        ax.set_title({0: "a point: generically misses L", 1: "a segment: meets L at one point",
                      2: "a triangle: meets L on an interval"}[col], fontsize=10)
    fig.suptitle("Rimon et al. Fig. 5 (Sec. V-A): line L of gravity wrenches and the normal cone N(q)")
    fig.tight_layout()
    return _save(fig, out_dir, "fig5")


def _two_flat_stance():
    return [_contact((-1.4, 0.0), -0.55, radius=0.35), _contact((1.3, 0.25), 0.4, radius=0.2)]


def fig7(out_dir):
    """Rimon et al. Fig. 7: the stable lower half-line of a two-contact stance with curved pads, and its top.

    Two flat supports, the vertical l' through p, the points z_i and the top (eq. 23).
    """
    contacts = _two_flat_stance()
    p, _ = normal_intersection(contacts)
    z1, z2, top = stability_points_z(contacts)
    region = stable_region(contacts)
    fig, ax = plt.subplots(figsize=(7.5, 7.5))
    for i, c in enumerate(contacts):
        _draw_contact(ax, c, half=0.9, normal_len=0.8, label=f"$x_{i + 1}$")
        _normal_line(ax, c, lo=-0.5, hi=4.5)
        centre = np.add(c.point, np.multiply(c.pad_radius, c.normal))
        z = (z1, z2)[i]
        ax.plot([centre[0], z[0]], [centre[1], z[1]], ":", color="0.35", lw=1.2)
        ax.plot(*centre, "+", color="0.3", ms=8)
        ax.annotate(f"$z_{i + 1}$", z, (8, -4 if i else 6), textcoords="offset points", fontsize=12, path_effects=HALO)
        ax.plot(*z, "s", color="k", ms=6)
    ax.axvline(p[0], color="0.5", lw=0.8)
    ax.plot(*p, "o", color=NORMAL, ms=7)
    ax.annotate("p", p, (8, 4), textcoords="offset points", fontsize=12, color=NORMAL, path_effects=HALO)
    ax.annotate("$l'$", (p[0], 1.6), (6, 0), textcoords="offset points", fontsize=12, color="0.4", path_effects=HALO)
    ax.plot([p[0], p[0]], [region.y_max, -3.0], color=STABLE, lw=5, alpha=0.7,
            label="stable half-line $E^S$ ($\\kappa_G < 0$, eq. 20)")
    ax.plot(*top, "v", color=STABLE, ms=11, mec="k", label="top: $z_1 + w_2 (z_2 - z_1)$ (eq. 23)")
    ax.plot([p[0], p[0]], [region.y_max, p[1] + 2.5], color="r", lw=2, alpha=0.4, ls="-",
            label="unstable part of E")
    _world_axes(ax, (-2.6, 2.6), (-2.6, 3.3))
    ax.legend(loc="upper left", fontsize=9)
    ax.set_title("Rimon et al. Fig. 7: stability lower half-line for two flat supports\n"
                 f"pad radii {contacts[0].pad_radius:g} m, {contacts[1].pad_radius:g} m; "
                 f"top at y = {region.y_max:.3f} m")
    return _save(fig, out_dir, "fig7")


def _three_contact_figure(contacts, title, name, out_dir):
    fig, ax = plt.subplots(figsize=(8, 6.5))
    xlim, ylim = (-3.5, 3.5), (-1.5, 3.9)
    region = stable_region(contacts)
    lo, hi = region.x_interval
    ax.axvspan(max(lo, xlim[0] - 1), min(hi, xlim[1] + 1), color=STABLE, alpha=0.18,
               label=f"stable region $E^S$ ({region.kind.replace('_', '-')})")
    for i, c in enumerate(contacts):
        _draw_contact(ax, c, half=0.5, normal_len=0.7, label=f"$x_{i + 1}$")
        _normal_line(ax, c, lo=-3, hi=6)
    for i in range(3):
        for j in range(i + 1, 3):
            pair = [contacts[i], contacts[j]]
            try:
                pij, _ = normal_intersection(pair)
            except Exception:  # parallel normals: no p_ij
                continue
            active = frictionless_multipliers(pair, pij).min() > 0
            ax.plot(*pij, "o", color="k" if active else "0.6", ms=5)
            ax.annotate(f"$p_{{{i + 1}{j + 1}}}$", pij, (5, 5), textcoords="offset points", fontsize=10,
                        color="k" if active else "0.5", path_effects=HALO)
            if active:
                ax.axvline(pij[0], color="k", lw=0.8, ls="-.")
    for bound in (lo, hi):
        if math.isfinite(bound):
            lam = frictionless_multipliers(contacts, (bound, 0.0))
            ax.annotate(f"$\\lambda_{int(np.argmin(np.abs(lam))) + 1} = 0$", (bound, ylim[0] + 0.15), (3, 0),
                        textcoords="offset points", fontsize=10, rotation=90, va="bottom", path_effects=HALO)
    _world_axes(ax, xlim, ylim)
    ax.legend(loc="lower right", fontsize=9)
    ax.set_title(title)
    return _save(fig, out_dir, name)


def fig8a(out_dir):
    """Rimon et al. Fig. 8(a): three contacts whose normals span part of the plane: a stable vertical strip.

    The strip is bounded by the verticals l'_ij.
    """
    contacts = [_contact((-1.6, 0.0), -0.5), _contact((1.6, 0.4), 0.65), _contact((-0.4, -0.3), 1.1)]
    return _three_contact_figure(
        contacts, "Rimon et al. Fig. 8(a): normals span a portion of the plane: stable vertical strip", "fig8a",
        out_dir)


def fig8b(out_dir):
    """Rimon et al. Fig. 8(b): three contacts whose normals span the whole plane: a stable vertical half-plane.

    One contact is an overhang.
    """
    contacts = [_contact((-1.6, 0.0), -0.5), _contact((1.6, 0.4), 0.65), _contact((-0.8, 2.5), math.pi - 0.2)]
    return _three_contact_figure(
        contacts, "Rimon et al. Fig. 8(b): normals span the entire plane: stable vertical half-plane", "fig8b", out_dir)


def fig9(out_dir, theta_max=0.5):
    """Rimon et al. Fig. 9: the bounded-sliding cone below the top of the stable half-line (Lemma 6.2)."""
    contacts = _two_flat_stance()
    p, _ = normal_intersection(contacts)
    region = stable_region(contacts)
    com0 = (p[0], region.y_max - 1.0)
    cone = sliding_cone(contacts, com0, theta_max)
    fig, ax = plt.subplots(figsize=(7.5, 7.5))
    for i, c in enumerate(contacts):
        _draw_contact(ax, c, half=0.9, normal_len=0.8, label=f"$x_{i + 1}$")
        _normal_line(ax, c, lo=-0.5, hi=4.5)
    depth = 4.0
    ax_, ay = cone.apex
    tri = [(ax_, ay), (ax_ - cone.slope * depth, ay - depth), (ax_ + cone.slope * depth, ay - depth)]
    ax.add_patch(Polygon(tri, closed=True, color=STABLE, alpha=0.25,
                         label=f"$A(\\theta_{{max}})$, $\\theta_{{max}}$ = {theta_max:g} rad (shifted by $c_0$)"))
    ax.plot([p[0], p[0]], [region.y_max, ay - depth], color=STABLE, lw=3, label="stable half-line")
    ax.plot(ax_, ay, "v", color="k", ms=9, label="apex = top of the half-line")
    ax.plot(*com0, "o", color="k", ms=7, label="nominal COM $c_0$")
    for shift in [(sx, sy) for sy in (-1.7, -0.9, 0.5) for sx in (-0.6, -0.2, 0.25, 0.6)]:
        inside = cone.contains(shift)
        point = (com0[0] + shift[0], com0[1] + shift[1])
        ax.plot(*point, "P" if inside else "X", color=STABLE if inside else "r", ms=8)
        if inside:
            ax.annotate(f"{math.degrees(cone.delta_theta(shift)):+.1f}°", point, (0, 7),
                        textcoords="offset points", fontsize=7, ha="center", path_effects=HALO)
    ax.plot([], [], "P", color=STABLE, label="shift inside A (label: $\\Delta\\theta$, eq. 25)")
    ax.plot([], [], "X", color="r", label="shift outside A")
    ax.plot(*p, "o", color=NORMAL)
    ax.annotate("p", p, (8, 4), textcoords="offset points", fontsize=12, color=NORMAL, path_effects=HALO)
    _world_axes(ax, (-2.6, 2.6), (-3.6, 2.4))
    ax.legend(loc="upper left", fontsize=8)
    slide = theta_max * max(sliding_lever_arms(contacts))
    ax.set_title("Rimon et al. Fig. 9: bounded sliding region (Lemma 6.2): "
                 "$|\\Delta x| \\leq \\frac{1}{2}\\theta_{max}(y_{max} - y_{cm})$\n"
                 f"worst footprint slide for $\\theta_{{max}}$: {slide:.2f} m (first order)", fontsize=11)
    return _save(fig, out_dir, "fig9")


FIGURES = {f"rimon_{fn.__name__}": fn for fn in (fig5, fig7, fig8a, fig8b, fig9)}
"""Figure name -> ``fn(out_dir) -> path``; the name says the paper, the first docstring line is the help text."""


def main(out_dir="figures"):
    """Write every figure of this module to ``out_dir``; returns the paths."""
    return [fn(Path(out_dir)) for fn in FIGURES.values()]


if __name__ == "__main__":
    for path in main():
        print(path)
