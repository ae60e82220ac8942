"""The map of a parameter sweep (`climb sweep --figure`): where the robot climbs, at what cost, and why not.

`draw_sweep_map` reads the sweep's table (OUTDIR/results.parquet: one row per point, one float column per
axis named by its scenario key, ``status``, ``cost``, ``failure_family``, ...; read with pyarrow only)
and draws, over two axes:

- the cost of every planned point (status "optimal" or "feasible") as a heatmap with a colour bar;
  points of a grid fill cells bounded halfway between neighbouring values, random samples are dots;
- every other point as a marker whose colour says its status (certified infeasible, not solved,
  crashed, ...) and whose shape says its failure family (the constraint family of the diagnosis, or
  the certificate's), with one legend entry per (status, family) pair present;
- the feasibility boundary: the contour between planned and not-planned points (on a grid, between
  cells; for random samples, on their triangulation);
- optionally a necessary condition (`NecessaryCondition`), hatched where it fails, so the map shows
  where the planner's boundary and the closed form differ (`sweep_necessary_condition` picks
  `zigzag_necessary_condition`, the two-leg robust region of `models.necessary`, for a map of friction
  x zigzag angle).

A "feasible" plan (verified, Ipopt not converged) is marked with a dot and does not set the colour
range: its cost is no local optimum.

One axis gives a plot of cost against it, the failures marked along the bottom. An axis whose positive
values span a factor of `LOG_SPAN` or more is drawn on a log scale.
"""

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.ticker import NullLocator  # noqa: E402
from matplotlib.transforms import blended_transform_factory  # noqa: E402
import numpy as np  # noqa: E402
import pyarrow as pa  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402

from models.errors import ModelInputError  # noqa: E402
from models.necessary import necessary_condition_holds  # noqa: E402
from planner.base.errors import UsageError  # noqa: E402
from planner.sweeps.point import COLUMNS, PLANNED  # noqa: E402
from planner.sweeps.point import OPTIMAL as CONVERGED  # noqa: E402  (verified, Ipopt converged; "feasible": not)
from planner.sweeps.store import META as SWEEP_META  # noqa: E402  (beside results.parquet; "base": the scenario)

from viz.palette import BLACK, BLUE, REDDISH_PURPLE, VERMILLION, to_hex  # noqa: E402
from viz.png import save_png  # noqa: E402

DPI = 160
LOG_SPAN = 20.0            # an axis of positive values spanning this factor or more is drawn on a log scale
MAX_VALUE_TICKS = 12       # an axis of at most this many distinct values is ticked at them
OVERLAY_SAMPLES = 160      # per axis, where a necessary condition is evaluated
STATUS_LABELS = {"infeasible": "certified infeasible", "not_solved": "not solved", "bad_input": "bad input",
                 "crashed": "crashed", "timeout": "timed out", "error": "error"}
STATUS_COLORS = {"infeasible": to_hex(VERMILLION), "not_solved": to_hex(BLACK), "bad_input": "#999999",
                 "crashed": to_hex(REDDISH_PURPLE), "timeout": to_hex(REDDISH_PURPLE), "error": to_hex(REDDISH_PURPLE)}
FAMILY_MARKERS = ("X", "s", "^", "D", "v", "P", "h", "<", ">", "*", "p", "d")   # by sorted family name
NO_FAMILY_MARKER = "o"
# Columns of the sweep table that are not axes (the contract of `climb sweep`, planner.sweeps.point).
RESULT_COLUMNS = {"point", "point_id", *(name for name, _ in COLUMNS)}
RESULT_PREFIXES = ("cost_", "margin_")
KEY_LABELS = {"terrain.mu": "friction mu", "terrain.segments[0][1]": "slope angle [deg]",
              "robot.pad_radius": "pad radius [m]", "robot.base_mass": "base mass [kg]",
              "robot.pad_mass": "pad mass [kg]", "robot.base_inertia": "base inertia [kg m^2]",
              "stability.sliding_tolerance": "sliding tolerance [m]", "gravity": "gravity [m/s^2]",
              "disturbance.p[0]": "disturbance p, lower end [-]", "disturbance.p[1]": "disturbance p, upper end [-]",
              "disturbance.q[0]": "disturbance q, lower end [m]", "disturbance.q[1]": "disturbance q, upper end [m]"}
# gid of the artists that tests find
COST_MESH, COST_DOTS, BOUNDARY, FAILURE, NECESSARY, UNCONVERGED = (
    "cost_mesh", "cost_dots", "boundary", "failure", "necessary", "unconverged")


@dataclass(frozen=True)
class NecessaryCondition:
    """A closed-form condition every plan needs, over two scenario keys: ``holds({key: value, ...})``."""

    keys: tuple               # the scenario keys it reads (both must be the map's axes)
    holds: object             # callable: {key: value} -> bool
    label: str                # legend text of the region where it fails


def axis_label(key):
    """The axis label of scenario key ``key``, in plain words when the key is known."""
    if key in KEY_LABELS:
        return KEY_LABELS[key]
    match = re.fullmatch(r"terrain\.segments\[(\d+)\]\[([01])\]", key)
    if match:
        segment, field = match.groups()
        return f"segment {segment} " + ("length [m]" if field == "0" else "slope angle [deg]")
    return key


def _read(table):
    if isinstance(table, pa.Table):
        return table
    if isinstance(table, (str, Path)):
        return pq.read_table(table)
    raise UsageError(f"the sweep table must be a Parquet file path or a pyarrow Table, got {type(table).__name__}")


def axis_columns(table):
    """The axis columns of a sweep table, in table order: those between ``point_id`` and ``status`` (the
    contract's order), or, in a table without columns there, every numeric column that is not a known result."""
    names = table.column_names
    if "point_id" in names and "status" in names:
        between = names[names.index("point_id") + 1:names.index("status")]
        if between:
            return between
    return [field.name for field in table.schema
            if field.name not in RESULT_COLUMNS and not field.name.startswith(RESULT_PREFIXES)
            and (pa.types.is_floating(field.type) or pa.types.is_integer(field.type))]


def _choose_axes(table, x, y):
    axes = axis_columns(table)
    for name, key in (("x", x), ("y", y)):
        if key is not None and key not in axes:
            known = ", ".join(axes) if axes else "none"
            raise UsageError(f"{name} axis {key!r}: the sweep table has no such axis column; its axes are: {known}")
    if not axes:
        raise UsageError("the sweep table has no axis column (a float column named by a scenario key)")
    if "status" not in table.column_names or "cost" not in table.column_names:
        raise UsageError("the sweep table needs the columns 'status' and 'cost'")
    if table.num_rows == 0:
        raise UsageError("the sweep table has no rows yet: there is no point to draw")
    x = x if x is not None else axes[0]
    if y is None:
        rest = [a for a in axes if a != x]
        y = rest[0] if rest else None
    if x == y:
        raise UsageError(f"the x and y axes are both {x!r}; choose two different axis columns")
    return x, y


def _column(table, name, numeric=True):
    values = table.column(name).to_pylist()
    return np.array([np.nan if v is None else v for v in values], dtype=float) if numeric else values


def _base_name(table, source):
    """The base scenario's name: the table's schema metadata ``base``, else the ``base`` of the sweep.json that
    `climb sweep` writes beside results.parquet; None when neither names it."""
    base = (table.schema.metadata or {}).get(b"base")
    if base:
        return Path(base.decode()).stem
    if isinstance(source, (str, Path)):
        try:
            base = json.loads((Path(source).parent / SWEEP_META).read_text()).get("base")
        except (OSError, ValueError, AttributeError):
            return None
        return Path(base).stem if isinstance(base, str) and base else None
    return None


def _title(table, source, title):
    if title is not None:
        return title
    base = _base_name(table, source)
    return "climbability map" + (f" of {base}" if base else "")


def _is_log(values):
    finite = values[np.isfinite(values)]
    return len(finite) > 1 and finite.min() > 0 and finite.max() / finite.min() >= LOG_SPAN


def _edges(centres, log):
    """Cell edges halfway between sorted unique ``centres`` (geometric halfway on a log axis)."""
    c = np.log(centres) if log else centres.astype(float)
    if len(c) == 1:
        edges = np.array([c[0] - 0.5, c[0] + 0.5]) if not log else np.array([c[0] - 0.1, c[0] + 0.1])
    else:
        middle = (c[1:] + c[:-1]) / 2
        edges = np.concatenate([[c[0] - (middle[0] - c[0])], middle, [c[-1] + (c[-1] - middle[-1])]])
    return np.exp(edges) if log else edges


def _grid(xs, ys):
    """``(x values, y values, row index per cell)`` when every (x, y) pair occurs exactly once, else None."""
    ux, uy = np.unique(xs), np.unique(ys)
    if len(ux) * len(uy) != len(xs):
        return None
    index = np.full((len(uy), len(ux)), -1)
    for row, (xv, yv) in enumerate(zip(xs, ys)):
        i, j = np.searchsorted(uy, yv), np.searchsorted(ux, xv)
        if index[i, j] != -1:
            return None
        index[i, j] = row
    return ux, uy, index


def _failure_styles(statuses, families):
    """``{(status, family): (label, colour, marker)}`` of every failed point's pair, in legend order."""
    named = sorted({f for s, f in zip(statuses, families) if s not in PLANNED and f is not None})
    marker_of = {f: FAMILY_MARKERS[i % len(FAMILY_MARKERS)] for i, f in enumerate(named)}
    styles = {}
    order = list(STATUS_LABELS)
    pairs = {(s, f) for s, f in zip(statuses, families) if s not in PLANNED}
    for status, family in sorted(pairs, key=lambda sf: (order.index(sf[0]) if sf[0] in order else len(order),
                                                       sf[0], sf[1] or "")):
        label = STATUS_LABELS.get(status, status) + (f": {family}" if family is not None else "")
        styles[status, family] = (label, STATUS_COLORS.get(status, to_hex(REDDISH_PURPLE)),
                                  marker_of.get(family, NO_FAMILY_MARKER))
    return styles


def build_sweep_figure(table, x=None, y=None, *, title=None, necessary=None):
    """The matplotlib figure of `draw_sweep_map` (not saved); same arguments."""
    source, table = table, _read(table)
    x, y = _choose_axes(table, x, y)
    xs = _column(table, x)
    statuses = [str(s) for s in _column(table, "status", numeric=False)]
    families = _column(table, "failure_family", numeric=False) if "failure_family" in table.column_names \
        else [None] * len(statuses)
    costs = _column(table, "cost")
    planned = np.array([s in PLANNED for s in statuses])
    fig, ax = plt.subplots(figsize=(8.0, 7.0) if y is not None else (8.0, 5.2), layout="constrained")
    styles = _failure_styles(statuses, families)
    y_values = None if y is None else _column(table, y)
    converged = np.array([s == CONVERGED for s in statuses])
    handles = (_draw_line(ax, xs, costs, planned) if y is None
               else _draw_map(fig, ax, xs, y_values, costs, planned, converged))
    handles += _draw_failures(ax, xs, y_values, statuses, families, planned, styles)
    if necessary is not None and y is not None:    # last: it covers the limits the data set
        handles += _draw_necessary(ax, x, y, necessary)
    ax.set_xlabel(axis_label(x))
    if y is not None:
        ax.set_ylabel(axis_label(y))
    count = int(planned.sum())
    ax.set_title(f"{_title(table, source, title)}: {count} of {len(statuses)} points planned")
    fig.legend(handles=handles, loc="outside lower center", ncols=2, fontsize=8, frameon=False)
    return fig


def draw_sweep_map(table, png, x=None, y=None, *, title=None, necessary=None):
    """Draw the map of the sweep ``table`` (a Parquet file path or a pyarrow Table) into the PNG ``png`` (module
    docstring); return its path.

    ``x``, ``y``: axis columns (scenario keys); default the first two axis columns, and with one axis a plot
    of cost against it. ``title``: default "climbability map of <base scenario>" when the table's schema
    metadata (key ``base``) or the sweep.json beside the Parquet file names it. ``necessary``: a
    `NecessaryCondition` over the two axes (`sweep_necessary_condition`), hatched where it fails. Raises
    `UsageError` naming the column when an axis is not in the table.
    """
    return save_png(build_sweep_figure(table, x, y, title=title, necessary=necessary), png, DPI)


def _scales(ax, xs, ys):
    """Log scales where `_is_log`; an axis of a few values gets them as its ticks, in plain numbers."""
    log_x, log_y = _is_log(xs), ys is not None and _is_log(ys)
    for values, log, axis, scale in ((xs, log_x, ax.xaxis, ax.set_xscale), (ys, log_y, ax.yaxis, ax.set_yscale)):
        if values is None:
            continue
        if log:
            scale("log")
        ticks = np.unique(values[np.isfinite(values)])
        if len(ticks) <= MAX_VALUE_TICKS:
            axis.set_ticks(ticks, [f"{t:g}" for t in ticks])
            axis.set_minor_locator(NullLocator())
    return log_x, log_y


def _cost_limits(costs, planned, converged):
    """The colour range: that of the converged plans when there are any. A "feasible" plan (verified, Ipopt not
    converged) has a cost that is no local optimum and can be far above the others; it would flatten the scale."""
    for chosen in (planned & converged, planned):
        finite = costs[chosen & np.isfinite(costs)]
        if len(finite):
            return finite.min(), finite.max()
    return 0.0, 1.0


def _draw_map(fig, ax, xs, ys, costs, planned, converged):
    log_x, log_y = _scales(ax, xs, ys)
    limits = _cost_limits(costs, planned, converged)
    grid = _grid(xs, ys)
    handles = [] if planned.all() else [Patch(facecolor="#EEEEEE", edgecolor="#BBBBBB", label="not planned")]
    if grid is not None:
        ux, uy, index = grid
        values = np.where(planned[index], costs[index], np.nan)
        mesh = ax.pcolormesh(_edges(ux, log_x), _edges(uy, log_y), np.ma.masked_invalid(values), cmap="viridis",
                             vmin=limits[0], vmax=limits[1], edgecolors="white", linewidth=0.5, gid=COST_MESH)
        ax.set_facecolor("#EEEEEE")
        edges = _cell_boundary(planned[index], _edges(ux, log_x), _edges(uy, log_y))
        if edges:
            ax.add_collection(LineCollection(edges, colors=to_hex(BLUE), linewidths=2.5, gid=BOUNDARY))
            handles.append(Line2D([], [], color=to_hex(BLUE), linewidth=2.5, label="feasibility boundary"))
    else:
        mesh = ax.scatter(xs[planned], ys[planned], c=costs[planned], cmap="viridis", vmin=limits[0],
                          vmax=limits[1], s=40, edgecolors="none", gid=COST_DOTS)
        # scattered samples have no grey "not planned" cells: the planned dots' entry stands first instead
        handles = [Line2D([], [], marker="o", linestyle="", color="#2A788E", label="planned (colour: cost)")]
        if planned.any() and not planned.all():
            try:
                ax.tricontour(xs, ys, planned.astype(float), levels=[0.5], colors=to_hex(BLUE),
                              linewidths=1.5).set_gid(BOUNDARY)
                handles.append(Line2D([], [], color=to_hex(BLUE), linewidth=1.5, label="feasibility boundary"))
            except (ValueError, RuntimeError):   # too few or collinear samples: no triangulation
                pass
    above = bool(np.any(costs[planned] > limits[1]))
    fig.colorbar(mesh, ax=ax, label="plan cost (lower is better)", extend="max" if above else "neither")
    unconverged = planned & ~converged
    if unconverged.any():
        ax.scatter(xs[unconverged], ys[unconverged], marker=".", color="white", edgecolors="black", linewidths=0.5,
                   s=90, zorder=3, gid=UNCONVERGED)
        handles.append(Line2D([], [], marker=".", linestyle="", color="white", markeredgecolor="black",
                              markersize=12, label="planned, Ipopt not converged (cost not a local optimum)"))
    return handles


def _cell_boundary(planned, x_edges, y_edges):
    """The cell sides between a planned and a not-planned cell of a grid: [((x0, y0), (x1, y1)), ...]."""
    sides = []
    rows, columns = planned.shape
    for i in range(rows):
        for j in range(columns):
            if j + 1 < columns and planned[i, j] != planned[i, j + 1]:
                sides.append(((x_edges[j + 1], y_edges[i]), (x_edges[j + 1], y_edges[i + 1])))
            if i + 1 < rows and planned[i, j] != planned[i + 1, j]:
                sides.append(((x_edges[j], y_edges[i + 1]), (x_edges[j + 1], y_edges[i + 1])))
    return sides


def _draw_line(ax, xs, costs, planned):
    log_x, _ = _scales(ax, xs, None)
    order = np.argsort(xs)
    shown = np.where(planned, costs, np.nan)[order]
    ax.plot(xs[order], shown, color=to_hex(BLUE), marker="o", label="plan cost (planned points)")
    ax.set_xlim(*_padded(xs, log_x))     # the failures' markers are not data in y, so they set no limits
    ax.set_ylabel("plan cost (lower is better)")
    handles = [Line2D([], [], color=to_hex(BLUE), marker="o", label="plan cost (planned points)")]
    flips = np.flatnonzero(planned[order][1:] != planned[order][:-1])
    for k in flips:
        a, b = xs[order][k], xs[order][k + 1]
        ax.axvline(math.sqrt(a * b) if log_x else (a + b) / 2, color="#666666", linestyle="--", gid=BOUNDARY)
    if len(flips):
        handles.append(Line2D([], [], color="#666666", linestyle="--", label="feasibility boundary"))
    return handles


def _padded(values, log):
    """Axis limits around ``values`` with 5 % room (in log space on a log axis)."""
    v = np.log(values) if log else values
    lo, hi = np.nanmin(v), np.nanmax(v)
    room = 0.05 * (hi - lo) if hi > lo else 0.5
    limits = (lo - room, hi + room)
    return tuple(np.exp(limits)) if log else limits


def _draw_failures(ax, xs, ys, statuses, families, planned, styles):
    handles = []
    bottom = blended_transform_factory(ax.transData, ax.transAxes)
    for (status, family), (label, colour, marker) in styles.items():
        rows = [i for i, (s, f) in enumerate(zip(statuses, families)) if (s, f) == (status, family) and not planned[i]]
        if ys is None:
            ax.scatter(xs[rows], np.full(len(rows), 0.06), transform=bottom, marker=marker, color=colour, s=60,
                       zorder=3, gid=FAILURE, label=label)
        else:
            ax.scatter(xs[rows], ys[rows], marker=marker, color=colour, s=60, zorder=3, edgecolors="white",
                       linewidths=0.6, gid=FAILURE, label=label)
        handles.append(Line2D([], [], marker=marker, linestyle="", color=colour, markeredgecolor="white",
                              markersize=8, label=label))
    return handles


def _draw_necessary(ax, x, y, necessary):
    if set(necessary.keys) != {x, y}:
        raise UsageError(f"the necessary condition reads {', '.join(necessary.keys)}, but the map's axes are "
                         f"{x} and {y}")
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    space = {"log": np.geomspace, "linear": np.linspace}
    gx = space[ax.get_xscale()](x0, x1, OVERLAY_SAMPLES)
    gy = space[ax.get_yscale()](y0, y1, OVERLAY_SAMPLES)
    fails = np.array([[_fails(necessary, {x: xv, y: yv}) for xv in gx] for yv in gy])
    if not np.nansum(fails):
        return [Patch(facecolor="none", edgecolor="#444444", hatch="///",
                      label=f"{necessary.label} (nowhere in this range)")]
    ax.contourf(gx, gy, fails, levels=[0.5, 1.5], colors="none", hatches=["///"]).set_gid(NECESSARY)
    ax.contour(gx, gy, fails, levels=[0.5], colors="#444444", linewidths=1.2, linestyles="--")
    ax.set_xlim(x0, x1), ax.set_ylim(y0, y1)
    return [Patch(facecolor="none", edgecolor="#444444", hatch="///", label=necessary.label)]


def _fails(necessary, point):
    """1.0 where ``necessary`` fails at ``point``, 0.0 where it holds, NaN outside its domain (e.g. mu < 0)."""
    try:
        return 0.0 if necessary.holds(point) else 1.0
    except ModelInputError:
        return math.nan


def zigzag_necessary_condition(scenario, mu_key="terrain.mu", angle_key="terrain.segments[0][1]"):
    """The `NecessaryCondition` of `models.necessary.necessary_condition_holds` for a sweep of friction
    (``mu_key``) x zigzag angle (``angle_key`` [deg], the sweep mirroring it onto the pattern's other
    segment) over the base ``scenario`` (a loaded `planner.inputs.scenario.Scenario`): its disturbance box, and
    the first liftoff's two pads, which must stand on the two faces of a valley. None when the terrain is
    not a zigzag of faces at +-angle or the first liftoff is not on a valley (the closed form does not
    apply)."""
    terrain = scenario.terrain_model
    first = terrain.angle(0)
    if any(not math.isclose(terrain.angle(i), first * (-1) ** i, abs_tol=1e-9) for i in range(terrain.segment_count)):
        return None                                         # not a zigzag of +-angle faces
    lifted = scenario.gait.leg(0)
    stay = sorted((f for leg, f in enumerate(scenario.start) if leg != lifted), key=lambda f: f.segment)
    left, right = stay
    if right.segment != left.segment + 1 or not terrain.angle(left.segment) < 0 < terrain.angle(right.segment):
        return None
    distances = (terrain.length(left.segment) - left.s, right.s)
    box = scenario.disturbance

    def holds(point):
        return necessary_condition_holds(point[mu_key], math.radians(point[angle_key]), box, distances)

    return NecessaryCondition((mu_key, angle_key), holds,
                              "no robust two-leg equilibrium at the first liftoff (closed form): no plan")


def sweep_necessary_condition(scenario, axes, x, y):
    """The `NecessaryCondition` to draw on the map of a sweep over ``axes`` (objects with ``key`` and ``also``,
    a sequence of linked keys with ``key``, ``factor``, ``offset``) of the base ``scenario``, with the map's axes
    ``x``, ``y`` (None: the defaults of `draw_sweep_map`, the first two axes): `zigzag_necessary_condition` when
    they are the friction and the angle of the pattern's first segment mirrored onto its second (factor -1,
    offset 0); None otherwise."""
    mu_key, angle_key, mirror_key = "terrain.mu", "terrain.segments[0][1]", "terrain.segments[1][1]"
    keys = [axis.key for axis in axes]
    x = keys[0] if x is None and keys else x
    y = next((key for key in keys if key != x), None) if y is None else y
    if {x, y} != {mu_key, angle_key}:
        return None
    angle = next((axis for axis in axes if axis.key == angle_key), None)
    mirrored = angle is not None and any(
        linked.key == mirror_key and linked.factor == -1.0 and getattr(linked, "offset", 0.0) == 0.0
        for linked in angle.also)
    return zigzag_necessary_condition(scenario, mu_key, angle_key) if mirrored else None
