"""climb region STANCE.toml [--json]: every region of the center of mass for one stance, as a table or JSON.

For the contacts of a stance file: the frictional strip and the robust polygon
(Or & Rimon Thm. 1-2), the frictionless equilibrium region and the stable region
(Rimon et al. Prop. 5.1, Sec. V). With a [com] table in the stance file, also
whether that COM is in strong equilibrium for every corner of the disturbance box:
only the static response from rest can start (strong), or another contact mode
(separate, slide) can start too (weak only; Pang & Trinkle).

The table describes each region in words (a vertical strip, line or half-line, a
half-plane, a polygon); --json prints the same numbers for programs, infinite
bounds as null and each region's kind as one of: empty, line, half_line, strip,
half_plane, plane.
"""

import argparse
import json
import math

from models import equilibrium, stability
from models.strong_equilibrium import strong_equilibrium

from planner.inputs.stance import load_stance

EXIT_STATUS = "exit status: 0 done; 2 the stance file is not readable or invalid."
ZERO = 1e-12   # [m] / [-] a printed number this close to 0 is 0: rounding noise, never a "-0"


def register(subparsers):
    parser = subparsers.add_parser("region", help="regions of the center of mass for one stance",
                                   description=__doc__, epilog=EXIT_STATUS,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("stance", help="stance file (.toml): [[contacts]], optional [wrench], [box] and [com]")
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
        "equilibrium": {"kind": frictionless.kind, "empty": frictionless.is_empty, "closed": frictionless.closed,
                        "x_interval": None if frictionless.is_empty else _interval(frictionless.x_interval),
                        "note": frictionless.note},
        "stable": {"kind": stable.kind, "empty": stable.is_empty, "closed": stable.closed,
                   "x_interval": None if stable.is_empty else _interval(stable.x_interval),
                   "y_max": _finite_or_none(getattr(stable, "y_max", math.nan)), "note": stable.note},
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


def _num(value, digits=6):
    """A number for the table: rounding noise near 0 printed as 0, never "-0"."""
    text = "0" if abs(value) < ZERO else f"{value:.{digits}g}"
    return _unsigned_zero(text)


def _unsigned_zero(text):
    """``text`` without the sign of a number that reads as zero ("-0", "-0.0000")."""
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def _pair(values, digits=6):
    return "(" + ", ".join(_num(v, digits) for v in values) + ")"


def _interval_text(pair, closed=True):
    lo, hi = pair
    left, right = ("[", "]") if closed else ("(", ")")
    return (f"{'(' if lo is None else left}{'-inf' if lo is None else _num(lo)}, "
            f"{'+inf' if hi is None else _num(hi)}{')' if hi is None else right}")


def _linear(a, b):
    """The half-plane ``a . (x, y) <= b`` as an inequality in x and y: ``-x <= 0.387``, ``0.5 x - 2 y <= 1``."""
    terms = []
    for coefficient, variable in zip(a, "xy"):
        if abs(coefficient) < ZERO:
            continue
        size = "" if abs(abs(coefficient) - 1) < ZERO else f"{_num(abs(coefficient), 4)} "
        sign = ("-" if coefficient < 0 else "") if not terms else (" - " if coefficient < 0 else " + ")
        terms.append(f"{sign}{size}{variable}")
    return f"{''.join(terms) or '0'} <= {_num(b)}"


def describe_region(region):
    """A frictionless equilibrium or stable region (the JSON entry) in words, e.g. "a vertical half-line x = 1.1,
    y < 3.02": every such region is a vertical set of COM positions (Rimon et al. Prop. 5.1, Sec. V)."""
    if region["empty"]:
        return "empty: no COM position" + (f" ({region['note']})" if region.get("note") else "")
    lo, hi = region["x_interval"]
    closed = region.get("closed", True)
    kind = region["kind"]
    if kind in ("line", "half_line"):
        if kind == "half_line":
            return f"a vertical half-line, COM x = {_num(lo)} m and y < {_num(region['y_max'])} m"
        return f"a vertical line, COM x = {_num(lo)} m"
    if kind == "plane":
        return "the whole plane: any COM position"
    if kind == "half_plane":
        bound, below = (hi, True) if lo is None else (lo, False)
        relation = ("<" if below else ">") + ("=" if closed else "")
        return f"a half-plane, COM x {relation} {_num(bound)} m"
    return f"a vertical strip, COM x in {_interval_text((lo, hi), closed)} m"


def format_table(path, regions):
    """The human-readable report of climb region."""
    lines = [f"stance {path}: {len(regions['contacts'])} contact(s)",
             f"  {'#':>2}  {'point':>20}  {'normal':>20}  {'mu':>6}  pad"]
    for i, c in enumerate(regions["contacts"]):
        pad = "point" if c["pad_curvature"] is None else f"r = {1 / c['pad_curvature']:.4g} m"
        point, normal = (", ".join(_unsigned_zero(f"{v:.4f}").rjust(8) for v in c[key]) for key in ("point", "normal"))
        lines.append(f"  {i:>2}  ({point})  ({normal})  {c['mu']:6.3f}  {pad}")
    strip, robust = regions["strip"], regions["robust"]
    wrench, box = regions["wrench"], regions["box"]
    lines.append(f"frictional strip R(w), Or & Rimon Thm. 1 (weight-relative force {_pair(wrench['force'])}, "
                 f"torque {_num(wrench['torque'])}):")
    if strip["empty"]:
        lines.append("  empty: these contacts cannot hold the wrench anywhere")
    else:
        lines.append(f"  tau range   {_interval_text([strip['tau_min'], strip['tau_max']])}")
        if strip["x_interval"] is not None:
            lines.append(f"  COM x in    {_interval_text(strip['x_interval'])} m")
    lines.append(f"robust region R(W), Or & Rimon Thm. 2 (box p {_interval_text(box['p'])}, "
                 f"q {_interval_text(box['q'])}):")
    if robust["empty"]:
        lines.append("  empty: no COM resists the whole box")
    elif robust["vertices"] is None:
        lines.append("  unbounded: the COM may be anywhere with " + " and ".join(
            _linear(h["a"], h["b"]) for h in robust["halfplanes"]))
    else:
        lines.append("  a polygon, vertices (counter-clockwise): "
                     + ", ".join(_pair(vertex, 4) for vertex in robust["vertices"]))
    lines.append(f"frictionless equilibrium E, Rimon et al. Prop. 5.1: {describe_region(regions['equilibrium'])}")
    lines.append(f"stable region E^S, Rimon et al. Sec. V: {describe_region(regions['stable'])}")
    strong = regions.get("strong_equilibrium")
    if strong is not None:
        lines.append(f"strong equilibrium at COM {_pair(strong['com'])}, Pang & Trinkle, per box vertex:")
        for v in strong["vertices"]:
            verdict = ("strong: only the static response can start" if v["strong"] else
                       "not in equilibrium" if not v["weak"] else
                       "weak only: also " + "; ".join("(" + ", ".join(mode) + ")" for mode in v["modes"]))
            lines.append(f"  p = {_num(v['p'])}, q = {_num(v['q'])}: {verdict}")
    return "\n".join(lines)


def run(args):
    regions = compute_regions(load_stance(args.stance))
    print(json.dumps(regions, indent=2) if args.json else format_table(args.stance, regions))
    return 0
