"""Or & Rimon's figures (Sec. II-IV), redrawn from regions computed by models.equilibrium.

Every shaded region comes from `feasible_region` / `robust_region` (the LP);
the figures only draw. ``FIGURES`` maps a name (or_rimon_fig1a, ...) to ``fn(out_dir) -> path`` of
the PNG it wrote, or_rimon_fig1a.png, ...
"""

import math
import weakref
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.patheffects as pe  # noqa: E402  (the backend must be chosen first)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from models import Contact, Wrench, WrenchBox  # noqa: E402
from models.equilibrium import clip_halfplanes, feasible_region, robust_region  # noqa: E402
from .png import save_png  # noqa: E402

GROUND = "#7a6a58"
REGION = "#4c9be8"
CONE = "#e07b39"
REFLECTED = "#9b59b6"
DPI = 160
HALO = [pe.withStroke(linewidth=3, foreground="white")]     # a label stays readable where lines meet it
LABEL_STEPS = (1.0, 0.8, 1.25, 0.6, 1.5, 0.45, 1.8, 0.3, 2.2)   # tried distances, relative to the first

# label -> (the positions it may take, best first; the point it names or None): `_clear_labels` moves it to the
# first position that no line crosses
_CANDIDATES = weakref.WeakKeyDictionary()


# ------------------------------------------------------------------ stances

def _tilted(angle):
    """Unit normal of a slope of ``angle`` rad (positive rising to the right)."""
    return (-math.sin(angle), math.cos(angle))


def two_contact_stance():
    """Fig. 1(a): two contacts on a V."""
    return [Contact((-1.0, 0.0), _tilted(-0.5), 0.5), Contact((1.0, 0.3), _tilted(0.4), 0.4)]


def six_contact_stance():
    """Fig. 1(b): six contacts on uneven ground."""
    slopes = [0.5, 0.2, -0.1, 0.15, -0.3, -0.6]
    xs = [-2.5, -1.6, -0.5, 0.4, 1.5, 2.4]
    return [Contact((x, 0.1 * i), _tilted(-a), 0.3) for i, (x, a) in enumerate(zip(xs, slopes))]


def asymmetric_stance():
    """Fig. 2(a): a steep wall contact and a raised floor contact, R = (S++ n S2) u (S+- n not S2)."""
    return [Contact((-1.0, 0.0), _tilted(math.radians(-60.0)), 0.5),
            Contact((1.0, 1.0), _tilted(math.radians(20.0)), 0.5)]


def example_3_stance():
    """Fig. 3: two contacts, mu = 0.4; the box W = [-0.3, 0.3] x [0, nu] (paper's p, q), nu = |x2 - x1| / 8."""
    contacts = [Contact((-1.0, 0.0), (math.sin(0.6), math.cos(0.6)), 0.4),
                Contact((1.0, 0.0), (-math.sin(0.6), math.cos(0.6)), 0.4)]
    nu = math.dist(contacts[0].point, contacts[1].point) / 8.0
    # Our (p, q) are the paper's with the sign flipped: p in [-0.3, 0.3], q in [-nu, 0].
    return contacts, WrenchBox(p=(-0.3, 0.3), q=(-nu, 0.0))


# ------------------------------------------------------------------ drawing

def cone_polygon(cones, box):
    """Polygon of the intersection of cone regions ``x_i + s_i C_i`` (s_i = +-1) inside ``box``."""
    rows, bounds = [], []
    for contact, sign in cones:
        (ux, uy), (wx, wy) = contact.edges
        u, w = (sign * ux, sign * uy), (sign * wx, sign * wy)
        for a in ((w[1], -w[0]), (-u[1], u[0])):
            rows.append(a)
            bounds.append(a[0] * contact.point[0] + a[1] * contact.point[1])
    return clip_halfplanes(np.array(rows), np.array(bounds), *box)


def _draw_cone(ax, contact, box, sign=1, color=CONE, label=None, alpha=0.15, label_at=1.0, length=None):
    """The friction cone (sign = -1: its reflection C^-) as a wedge clipped to the plot box (or of ``length``)."""
    x = np.array(contact.point)
    ccw, cw = (sign * np.array(e) for e in contact.edges)
    wedge = cone_polygon([(contact, sign)], box) if length is None else np.array([x, x + length * cw, x + length * ccw])
    if len(wedge) >= 3:
        ax.fill(*wedge.T, color=color, alpha=alpha, lw=0)
    span = 2.0 * max(abs(b) for b in box) if length is None else length
    for e in (ccw, cw):
        ax.plot(*np.array([x, x + span * e]).T, color=color, lw=1.2, ls="-" if sign > 0 else "--")
    if label:
        middle = (ccw + cw) / np.linalg.norm(ccw + cw)
        text = ax.annotate(label, x + label_at * middle, color=color, ha="center", va="center", fontsize=11)
        _CANDIDATES[text] = ([x + label_at * t * middle for t in LABEL_STEPS], None)


def _around(direction):
    """``direction`` (a unit vector), then turned by +-45, +-90, +-135 and 180 deg: where a label may go."""
    out = []
    for degrees in (0, 45, -45, 90, -90, 135, -135, 180):
        c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
        out.append(np.array([c * direction[0] - s * direction[1], s * direction[0] + c * direction[1]]))
    return out


def crossed_lines(ax, text, renderer, skip=None):
    """The lines of ``ax`` that pass through the box of ``text`` (display coordinates), but those through the
    point ``skip`` (a contact label may touch the lines that meet at its contact: they are what it names)."""
    box = text.get_window_extent(renderer)
    return [line for line in ax.lines if line.get_visible() and len(line.get_xydata()) >= 2
            and not (skip is not None and _passes_through(line, skip))
            and line.get_transform().transform_path(line.get_path()).intersects_bbox(box, filled=False)]


def _passes_through(line, point, tol=1e-9):
    """Whether the polyline ``line`` (data coordinates) has a vertex at ``point``."""
    return bool(np.any(np.hypot(*(line.get_xydata() - np.asarray(point)).T) < tol))


def _clear_labels(ax):
    """Move every label with candidate positions to the first one that no line crosses (else the first)."""
    ax.figure.canvas.draw()            # the final limits and aspect, so that boxes are where they will be drawn
    renderer = ax.figure.canvas.get_renderer()
    for text in ax.texts:
        if text not in _CANDIDATES:
            continue
        candidates, own_point = _CANDIDATES[text]
        for xy in candidates:
            text.xy = text.xyann = tuple(xy)           # no arrow: the text sits on the point
            if not crossed_lines(ax, text, renderer, skip=own_point):
                break
        else:
            text.xy = text.xyann = tuple(candidates[0])


def _draw_contact(ax, contact, label, pad=0.35):
    x = np.array(contact.point)
    t = np.array(contact.tangent)
    ax.plot(*np.array([x - pad * t, x + pad * t]).T, color=GROUND, lw=3, solid_capstyle="round")
    ax.plot(*x, "o", color="k", ms=5, zorder=5)
    n = np.array(contact.normal)
    text = ax.annotate(label, x - 0.18 * n, ha="center", va="center", fontsize=11, path_effects=HALO)
    _CANDIDATES[text] = ([x + r * d for r in (0.18, 0.26, 0.34) for d in _around(-n)], contact.point)


def _draw_strip(ax, strip, box, color=REGION, alpha=0.25, label=None, edges=True, ls="-", hatch=None):
    polygon = strip.clip(*box)
    if len(polygon) >= 3 and alpha > 0:
        ax.fill(*polygon.T, color=color, alpha=alpha, lw=0, label=label, hatch=hatch)
        label = None
    if label:                       # an outline-only strip: the legend shows its edge
        ax.plot([], [], color=color, lw=1.2, ls=ls, label=label)
    if edges and not strip.is_empty:
        d = np.array(strip.direction)
        a = np.array(strip.normal)
        lo, hi = strip.interval()
        span = 2 * max(abs(b) for b in box)
        for s in (lo, hi):
            if math.isfinite(s):
                line = np.array([a * s - span * d, a * s + span * d])
                ax.plot(*line.T, color=color, lw=1.2, ls=ls)


def _finish(ax, box, title):
    ax.set_xlim(box[0], box[1])
    ax.set_ylim(box[2], box[3])
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=11)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    _clear_labels(ax)


def _save(fig, out_dir, name):
    """Write the figure of Or & Rimon's figure ``name`` (e.g. "fig2a") as ``or_rimon_<name>.png``."""
    return save_png(fig, Path(out_dir) / f"or_rimon_{name}.png", DPI, tight=True)


# ------------------------------------------------------------------ figures

def fig1a(out_dir):
    """Or & Rimon Fig. 1(a): the equilibrium region of two frictional contacts under gravity, a vertical strip.

    R(w) is the vertical strip spanned by the polygon C1 n C2 (Example 1).
    """
    contacts = two_contact_stance()
    box = (-2.2, 2.2, -0.6, 3.2)
    strip = feasible_region(contacts)
    fig, ax = plt.subplots(figsize=(6, 5.2))
    _draw_strip(ax, strip, box, label=r"$\mathcal{R}(w)$ (LP, Thm. 1)")
    polygon = cone_polygon([(contacts[0], 1), (contacts[1], 1)], box)
    ax.fill(*polygon.T, facecolor="none", edgecolor="k", hatch="//", lw=1.0, label=r"$\mathcal{C}_1\cap\mathcal{C}_2$")
    for i, contact in enumerate(contacts, 1):
        _draw_cone(ax, contact, box, label=rf"$\mathcal{{C}}_{i}$")
        _draw_contact(ax, contact, rf"$x_{i}$")
    ax.annotate("", (1.8, 0.6), (1.8, 1.4), arrowprops=dict(arrowstyle="->", lw=2))
    ax.annotate(r"$f_g$", (1.9, 1.0))
    ax.legend(loc="upper left", fontsize=9)
    _finish(ax, box, "Or & Rimon Fig. 1(a): two contacts, $w = (f_g, 0)$")
    return _save(fig, out_dir, "fig1a")


def fig1b(out_dir):
    """Or & Rimon Fig. 1(b): six contacts, whose region is bounded by the outermost pairwise strips (Example 2)."""
    contacts = six_contact_stance()
    box = (-3.4, 3.4, -0.6, 3.6)
    strip = feasible_region(contacts)
    lo, hi = strip.x_interval
    pairs = {}
    for i in range(6):
        for j in range(i + 1, 6):
            s = feasible_region([contacts[i], contacts[j]])
            if not s.is_empty:
                pairs[(i, j)] = s.x_interval
    left = min(pairs, key=lambda ij: pairs[ij][0])
    right = max(pairs, key=lambda ij: pairs[ij][1])
    fig, ax = plt.subplots(figsize=(7.5, 5))
    _draw_strip(ax, strip, box, label=r"$\mathcal{R}(w)$ (LP, Thm. 1)")
    for (i, j), (a, b) in pairs.items():
        if (i, j) in (left, right):
            continue
        ax.plot([a, a], box[2:], color="0.6", lw=0.6)
        ax.plot([b, b], box[2:], color="0.6", lw=0.6)
    for ij, side, color in ((left, 0, "tab:green"), (right, 1, "tab:red")):
        x = pairs[ij][side]
        ax.plot([x, x], box[2:], color=color, lw=2,
                label=rf"edge of $\mathcal{{R}}_{{{ij[0] + 1}{ij[1] + 1}}}$ ({'left' if side == 0 else 'right'}most)")
    for i, contact in enumerate(contacts, 1):
        _draw_cone(ax, contact, box, alpha=0.2, length=0.8)
        _draw_contact(ax, contact, rf"$x_{i}$", pad=0.3)
    ax.plot([], [], color="0.6", lw=0.6, label=r"other pairwise strips $\mathcal{R}_{ij}$")
    ax.legend(loc="upper left", fontsize=8)
    _finish(ax, box, f"Or & Rimon Fig. 1(b): six contacts, R = conv R_ij = [{lo:.2f}, {hi:.2f}] m")
    return _save(fig, out_dir, "fig1b")


def fig2a(out_dir):
    """Or & Rimon Fig. 2(a): the graphical construction from the friction cones and their reflections.

    Lemma II.2: R = ((S++ u S--) n S2) u ((S+- u S-+) n not S2).
    """
    contacts = asymmetric_stance()
    box = (-2.0, 3.2, -2.0, 3.4)
    strip = feasible_region(contacts)
    fig, ax = plt.subplots(figsize=(6.8, 6.6))
    names = {(1, 1): "S_1^{++}", (1, -1): "S_1^{+-}", (-1, 1): "S_1^{-+}", (-1, -1): "S_1^{--}"}
    colors = {(1, 1): "tab:green", (1, -1): "tab:purple", (-1, 1): "tab:olive", (-1, -1): "tab:brown"}
    x1, x2 = contacts[0].point[0], contacts[1].point[0]
    ax.axvspan(min(x1, x2), max(x1, x2), ymin=0.0, ymax=0.04, color="k", alpha=0.5)
    ax.annotate(r"$S_2$", ((x1 + x2) / 2, box[2] + 0.25), ha="center", fontsize=11)
    for key, name in names.items():
        polygon = cone_polygon([(contacts[0], key[0]), (contacts[1], key[1])], box)
        if len(polygon) < 3:
            ax.plot([], [], " ", label=rf"${name}$ empty")
            continue
        lo, hi = polygon[:, 0].min(), polygon[:, 0].max()
        ax.fill(*polygon.T, color=colors[key], alpha=0.35, lw=1, label=rf"polygon of ${name}$: x in [{lo:.2f}, {hi:.2f}]")
        for x in (lo, hi):
            ax.plot([x, x], box[2:], color=colors[key], lw=1, ls=":")
    lo, hi = strip.x_interval
    ax.axvspan(lo, hi, ymin=0.96, ymax=1.0, color=REGION, alpha=0.9)
    _draw_strip(ax, strip, box, alpha=0.12, label=rf"$\mathcal{{R}}(w_o)$ (LP) = [{lo:.2f}, {hi:.2f}]")
    for i, contact in enumerate(contacts, 1):
        _draw_cone(ax, contact, box, label=rf"$\mathcal{{C}}_{i}$", alpha=0.08)
        _draw_cone(ax, contact, box, sign=-1, color=REFLECTED, label=rf"$\mathcal{{C}}_{i}^-$", alpha=0.05)
        _draw_contact(ax, contact, rf"$x_{i}$")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.09), fontsize=8, ncol=2)    # below: never over the regions
    _finish(ax, box, "Or & Rimon Fig. 2(a): Lemma II.2, $\\mathcal{R}(w_o) = (S_1^{++}\\cap S_2) \\cup (S_1^{+-}\\cap\\bar S_2)$")
    return _save(fig, out_dir, "fig2a")


def fig2b(out_dir):
    """Or & Rimon Fig. 2(b): a general wrench tilts the strip along the force and shifts it by the torque.

    The shift is d = tau_ext / |f_ext| (Sec. III).
    """
    contacts = two_contact_stance()
    wrench = Wrench((0.35, -1.0), 0.25)
    box = (-2.2, 2.6, -0.6, 3.2)
    nominal, tilted = feasible_region(contacts), feasible_region(contacts, wrench)
    pure = feasible_region(contacts, Wrench(wrench.force, 0.0))
    fig, ax = plt.subplots(figsize=(6.2, 5.2))
    _draw_strip(ax, nominal, box, color="0.5", alpha=0.12, label=r"$\mathcal{R}(w_o)$, gravity", ls=":")
    _draw_strip(ax, pure, box, color="tab:green", alpha=0.0, label=r"$f_{ext}$ alone ($\tau_{ext} = 0$)", ls="--")
    _draw_strip(ax, tilted, box, label=r"$\mathcal{R}(w)$, $w = (f_{ext}, \tau_{ext})$ (LP)")
    for i, contact in enumerate(contacts, 1):
        _draw_cone(ax, contact, box, label=rf"$\mathcal{{C}}_{i}$")
        _draw_contact(ax, contact, rf"$x_{i}$")
    d = np.array(tilted.direction)
    ax.annotate("", (2.0 + 0.8 * d[0], 2.4 + 0.8 * d[1]), (2.0, 2.4), arrowprops=dict(arrowstyle="->", lw=2))
    ax.annotate(r"$f_{ext}$", (2.15, 2.4))
    shift = wrench.torque / math.hypot(*wrench.force)
    ax.legend(loc="upper left", fontsize=8)
    _finish(ax, box, f"Or & Rimon Fig. 2(b): general wrench, p = {wrench.force[0]:g}, "
                     f"tau = {wrench.torque:g} (shift d = {shift:.2f} m)")
    return _save(fig, out_dir, "fig2b")


def fig3(out_dir):
    """Or & Rimon Fig. 3: the robust region of a box of wrenches, the parallelogram cut by four strips.

    Example 3: mu = 0.4, kappa = 0.3, nu = |x2 - x1| / 8 (Thm. 2).
    """
    contacts, box_w = example_3_stance()
    region = robust_region(contacts, box_w)
    vertices = region.vertices
    low, high = vertices.min(axis=0) - 0.4, vertices.max(axis=0) + 0.4
    box = (min(low[0], -1.6), max(high[0], 1.6), min(low[1], -0.5), high[1])
    fig, ax = plt.subplots(figsize=(6.4, 7.4))
    colors = ["tab:green", "tab:olive", "tab:red", "tab:purple"]
    for strip, color in zip(region.strips, colors):
        p, q = strip.wrench.force[0] + 0.0, strip.wrench.torque + 0.0
        _draw_strip(ax, strip, box, color=color, alpha=0.0,
                    label=rf"$\mathcal{{R}}(w)$, (p, q) = ({-p + 0.0:+.2f}, {-q + 0.0:+.3f}) paper, ({p:+.2f}, {q:+.3f}) ours")
    ax.fill(*vertices.T, color=REGION, alpha=0.6, label=r"$\mathcal{R}(\mathcal{W})$ = intersection (Thm. 2)")
    ax.plot(*vertices.T, "k.", ms=8)
    for i, contact in enumerate(contacts, 1):
        _draw_cone(ax, contact, box, label=rf"$\mathcal{{C}}_{i}$", alpha=0.08, label_at=0.5)
        _draw_contact(ax, contact, rf"$x_{i}$")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), fontsize=8, ncol=1)
    _finish(ax, box, "Or & Rimon Fig. 3: robust region, $\\mu$ = 0.4, $\\kappa$ = 0.3, $\\nu = |x_2 - x_1|/8$")
    return _save(fig, out_dir, "fig3")


def critical_p(contacts, h, upper, steps=40):
    """Largest p >= 0 keeping the COM (0, h) in R((p, -1)), bisecting on the LP region."""
    lo, hi = 0.0, upper
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        inside = feasible_region(contacts, Wrench((mid, -1.0))).contains((0.0, h), tol=0.0)
        lo, hi = (mid, hi) if inside else (lo, mid)
    return lo


def fig6(out_dir):
    """Or & Rimon Fig. 6 (theory only): the critical tilt cot(beta) against the height h of the push on a V.

    The V of the experiment (alpha = 26.7 deg, mu = 0.25): the LP against the closed forms beta1, beta2.
    """
    alpha, mu = math.radians(26.7), 0.25
    gamma = math.atan(mu)
    # The spacing that puts the tip/slide switch at the paper's h = 517 mm: h* = l / (2 tan(alpha - gamma)).
    spacing = 2.0 * 0.517 * math.tan(alpha - gamma)
    contacts = [Contact((-spacing / 2, 0.0), (math.sin(alpha), math.cos(alpha)), mu),
                Contact((spacing / 2, 0.0), (-math.sin(alpha), math.cos(alpha)), mu)]
    hs = np.linspace(0.2, 1.2, 21)
    lp = np.array([1.0 / critical_p(contacts, h, math.tan(alpha + gamma)) for h in hs])
    dense = np.linspace(0.15, 1.25, 200)
    cot1 = 2.0 * dense / spacing
    cot2 = (2.0 * dense * math.sin(2 * alpha) / spacing - math.cos(2 * alpha) - math.cos(2 * gamma)) / math.sin(2 * gamma)
    printed = 2.0 * dense / spacing - (math.cos(2 * alpha) + math.cos(2 * gamma)) / math.sin(2 * gamma)
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    ax.plot(dense * 1e3, cot1, "k--", label=r"$\cot\beta_1 = 2h/l$ (tipping about $x_2$)")
    ax.plot(dense * 1e3, cot2, "k-", label=r"$\cot\beta_2$, derived: $(2h\sin2\alpha/l - \cos2\alpha - \cos2\gamma)/\sin2\gamma$")
    ax.plot(dense * 1e3, printed, color="0.6", ls=":", label=r"$\cot\beta_2$ as printed ($\sin2\gamma$ for $\sin2\alpha$)")
    ax.plot(hs * 1e3, lp, "o", color=REGION, ms=5, label=r"LP (Thm. 1): $1/p_{crit}$, COM at $(0, h)$")
    ax.axvline(517, color="tab:red", lw=0.8)
    ax.annotate("h = 517 mm", (517, 0.02), xycoords=("data", "axes fraction"), xytext=(4, 0),
                textcoords="offset points", color="tab:red", fontsize=9, va="bottom")   # right of its line, under the others
    ax.set_xlabel("h [mm]")
    ax.set_ylabel(r"$\cot\beta$ [-]")
    ax.set_ylim(0, max(lp.max(), cot2.max()) * 1.05)
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(f"Or & Rimon Fig. 6 (theory): V at 26.7 deg, mu = 0.25, l = {spacing * 1e3:.0f} mm", fontsize=11)
    ax.grid(alpha=0.3)
    return _save(fig, out_dir, "fig6")


FIGURES = {f"or_rimon_{fn.__name__}": fn for fn in (fig1a, fig1b, fig2a, fig2b, fig3, fig6)}
"""Figure name -> ``fn(out_dir) -> path``; the name says the paper, the first docstring line is the help text."""
