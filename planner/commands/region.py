"""`climb region STANCE.toml [--json]`: every region of one stance, as a table or JSON.

Frictional strip and robust polygon (Or & Rimon Thm. 1-2), frictionless
equilibrium and stable regions (Rimon et al. Prop. 5.1, Sec. V). With a [com]
in the stance file, also whether that COM is in strong equilibrium for every
vertex of the box: only the static response from rest is consistent (Pang &
Trinkle), or only weak: another contact mode (separate, slide) can start too.
"""

import json
import math

from models import equilibrium, stability
from models.strong_equilibrium import strong_equilibrium

from ..stance import load_stance


def register(subparsers):
    parser = subparsers.add_parser("region", help="regions of the center of mass for one stance",
                                   description=__doc__)
    parser.add_argument("stance", help="stance file (.toml): contacts, optional [wrench] and [box]")
    parser.add_argument("--json", action="store_true", help="print JSON (infinite bounds as null)")
    parser.set_defaults(run=run)


def _finite_or_none(value):
    return float(value) if math.isfinite(value) else None


def _interval(pair):
    return None if pair is None else [_finite_or_none(v) for v in pair]


def _vertical(strip):
    return abs(strip.direction[0]) < 1e-12


def compute_regions(stance):
    """All regions of ``stance`` as one JSON-ready dict."""
    strip = equilibrium.feasible_region(stance.contacts, stance.wrench)
    robust = equilibrium.robust_region(stance.contacts, stance.box)
    frictionless = stability.equilibrium_region(stance.contacts)
    stable = stability.stable_region(stance.contacts)
    regions = {
        "contacts": [{"point": list(c.point), "normal": list(c.normal), "mu": c.mu,
                      "pad_curvature": _finite_or_none(c.pad_curvature),
                      "terrain_curvature": c.terrain_curvature} for c in stance.contacts],
        "wrench": {"force": list(stance.wrench.force), "torque": stance.wrench.torque},
        "box": {"p": list(stance.box.p), "q": list(stance.box.q)},
        "strip": {"empty": strip.is_empty,
                  "tau_min": None if strip.is_empty else _finite_or_none(strip.tau_min),
                  "tau_max": None if strip.is_empty else _finite_or_none(strip.tau_max),
                  "direction": list(strip.direction),
                  "x_interval": _interval(strip.x_interval) if _vertical(strip) and not strip.is_empty else None},
        "robust": {"empty": robust.is_empty, "bounded": robust.is_bounded,
                   "vertices": robust.vertices.tolist() if robust.is_bounded and not robust.is_empty else None,
                   "halfplanes": [{"a": list(map(float, a)), "b": float(b)} for a, b in zip(robust.A, robust.b)]},
        "equilibrium": {"kind": frictionless.kind, "empty": frictionless.is_empty,
                        "x_interval": None if frictionless.is_empty else _interval(frictionless.x_interval)},
        "stable": {"kind": stable.kind, "empty": stable.is_empty,
                   "x_interval": None if stable.is_empty else _interval(stable.x_interval),
                   "y_max": _finite_or_none(getattr(stable, "y_max", math.nan))},
    }
    if stance.com is not None:
        regions["strong_equilibrium"] = _strong(stance)
    return regions


def _strong(stance):
    """Per box vertex: weak and strong equilibrium at the stance's COM, with the modes that can start."""
    out = {"com": list(stance.com), "vertices": []}
    for vertex in stance.box.vertices():
        result = strong_equilibrium(stance.contacts, stance.com, vertex, radius_of_gyration=stance.radius_of_gyration)
        out["vertices"].append({"p": vertex.force[0], "q": vertex.torque, "weak": result.weak, "strong": result.strong,
                                "modes": [list(mode) for mode in result.mode_names]})
    return out


def _text_interval(pair):
    return "[" + ", ".join("-inf" if v is None and i == 0 else "+inf" if v is None else f"{v:.6g}"
                           for i, v in enumerate(pair)) + "]"


def format_table(path, regions):
    """The human-readable report of `climb region`."""
    lines = [f"stance {path}: {len(regions['contacts'])} contact(s)",
             f"  {'#':>2}  {'point':>20}  {'normal':>20}  {'mu':>6}  pad"]
    for i, c in enumerate(regions["contacts"]):
        pad = "point" if c["pad_curvature"] is None else f"r = {1 / c['pad_curvature']:.4g} m"
        lines.append(f"  {i:>2}  ({c['point'][0]:8.4f}, {c['point'][1]:8.4f})  "
                     f"({c['normal'][0]:8.4f}, {c['normal'][1]:8.4f})  {c['mu']:6.3f}  {pad}")
    strip, robust = regions["strip"], regions["robust"]
    wrench = regions["wrench"]
    lines.append(f"frictional strip R(w), Or & Rimon Thm. 1 (force {wrench['force']}, torque {wrench['torque']:g}):")
    if strip["empty"]:
        lines.append("  empty: these contacts cannot hold the wrench anywhere")
    else:
        lines.append(f"  tau range   {_text_interval([strip['tau_min'], strip['tau_max']])}")
        if strip["x_interval"] is not None:
            lines.append(f"  COM x in    {_text_interval(strip['x_interval'])} m")
    box = regions["box"]
    lines.append(f"robust region R(W), Or & Rimon Thm. 2 (box p {box['p']}, q {box['q']}):")
    if robust["empty"]:
        lines.append("  empty: no COM resists the whole box")
    elif robust["vertices"] is None:
        lines.append("  unbounded: the COM may be anywhere with " + " and ".join(
            f"{h['a'][0]:.4g} x + {h['a'][1]:.4g} y <= {h['b']:.6g}" for h in robust["halfplanes"]))
    else:
        lines.append("  vertices (ccw): " + ", ".join(f"({x:.4g}, {y:.4g})" for x, y in robust["vertices"]))
    frictionless, stable = regions["equilibrium"], regions["stable"]
    lines.append(f"frictionless equilibrium E, Rimon et al. Prop. 5.1: {frictionless['kind']}"
                 + ("" if frictionless["empty"] else f", COM x in {_text_interval(frictionless['x_interval'])} m"))
    stable_text = f"stable region E^S, Rimon et al. Sec. V: {stable['kind']}"
    if not stable["empty"]:
        stable_text += f", COM x in {_text_interval(stable['x_interval'])} m"
        if stable["y_max"] is not None:
            stable_text += f", COM y < {stable['y_max']:.6g} m"
    lines.append(stable_text)
    strong = regions.get("strong_equilibrium")
    if strong is not None:
        com = strong["com"]
        lines.append(f"strong equilibrium at COM ({com[0]:.6g}, {com[1]:.6g}), Pang & Trinkle, per box vertex:")
        for v in strong["vertices"]:
            verdict = ("strong: only the static response can start" if v["strong"] else
                       "not in equilibrium" if not v["weak"] else
                       "weak only: also " + "; ".join("(" + ", ".join(mode) + ")" for mode in v["modes"]))
            lines.append(f"  p = {v['p']:+g}, q = {v['q']:+g}: {verdict}")
    return "\n".join(lines)


def run(args):
    regions = compute_regions(load_stance(args.stance))
    print(json.dumps(regions, indent=2) if args.json else format_table(args.stance, regions))
    return 0
