"""The sweep file (TOML) of `climb sweep`, and its points (scenarios/README.md, "Sweep files").

    base = "../zigzag_30.toml"                  # the base scenario, relative to the sweep file
    [[axes]]
    key = "terrain.mu"
    values = [0.2, 0.3]                         # or range = [lo, hi, n]: n points from lo to hi inclusive
    [[axes]]
    key = "terrain.segments[0][1]"
    range = [10.0, 40.0, 7]
    also = [{ key = "terrain.segments[1][1]", factor = -1.0 }]   # linked: factor * value + offset
    [sample]                                    # optional: n seeded uniform samples instead of the grid
    n = 50
    seed = 7
    [sweep]                                     # optional
    timeout_s = 600.0
    keep_plans = "none"                         # or "planned" or "all"

The grid runs through the axes in order, the last one fastest; samples draw every axis uniformly in its
[lo, hi] (a values axis: its smallest and largest value) with numpy's default_rng(seed), point by point,
so a seed gives the same points on every machine. A point's scenario is the base scenario's TOML data with
its overrides applied, validated exactly as `climb plan` validates a file; one that is not valid is a
point with a message (a "bad_input" row), not an error of the sweep. A key that the base scenario does
not hold, or that is not a number there, is an error of the sweep file (exit 2) before anything runs.
"""

import copy
import difflib
import hashlib
import itertools
import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planner.base.errors import ScenarioError
from planner.base.tomlio import Table, load_document, read_toml
from planner.inputs.scenario import scenario_from_data

KEEP_PLANS = ("none", "planned", "all")
DEFAULT_TIMEOUT_S = 600.0
_PART = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")


@dataclass(frozen=True)
class Linked:
    """A key that follows an axis: ``factor * value + offset``."""

    key: str
    factor: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class Axis:
    key: str
    values: tuple             # the grid values
    low: float                # the sampling interval
    high: float
    also: tuple = ()          # `Linked` keys


@dataclass(frozen=True)
class Point:
    """One point of a sweep: its axis values, every override it applies, and its scenario (or why not)."""

    index: int
    point_id: str             # stable across runs: a hash of the overrides (`point_id`)
    values: dict              # axis key -> value
    overrides: dict           # every key it sets (axes and linked keys) -> value
    scenario: object = None   # the validated `Scenario`, or None
    error: str | None = None  # why the overrides make no valid scenario


@dataclass(frozen=True)
class SweepSpec:
    path: Path
    base_path: Path
    base: dict                # the base scenario's TOML data
    axes: tuple
    scenario: object = None   # the base scenario, validated
    sample_n: int | None = None
    seed: int = 0
    timeout_s: float = DEFAULT_TIMEOUT_S
    keep_plans: str = "none"

    @property
    def axis_keys(self):
        return tuple(axis.key for axis in self.axes)

    def base_fingerprint(self):
        """A hash of the base scenario's data: rows of another base are not results of this sweep (--resume)."""
        return hashlib.sha256(json.dumps(self.base, sort_keys=True).encode()).hexdigest()[:16]

    def points(self):
        """Every point, in order (see the module docstring)."""
        if self.sample_n is None:
            combos = itertools.product(*(axis.values for axis in self.axes))
        else:
            rng = np.random.default_rng(self.seed)
            lows, highs = [a.low for a in self.axes], [a.high for a in self.axes]
            combos = (tuple(float(v) for v in rng.uniform(lows, highs)) for _ in range(self.sample_n))
        points, seen = [], {}
        for index, combo in enumerate(combos):
            point = self._point(index, combo)
            if point.point_id in seen:
                raise ScenarioError(f"{self.path}: points {seen[point.point_id]} and {index} are the same point "
                                    f"({_describe(point.values)}); give each axis value once")
            seen[point.point_id] = index
            points.append(point)
        return points

    def _point(self, index, combo):
        values = dict(zip(self.axis_keys, combo))
        overrides = {}
        for axis, value in zip(self.axes, combo):
            overrides[axis.key] = value
            for linked in axis.also:
                overrides[linked.key] = linked.factor * value + linked.offset
        identity = point_id(overrides)
        data = copy.deepcopy(self.base)
        for key, value in overrides.items():
            set_key(data, key, value)
        try:
            return Point(index, identity, values, overrides, scenario=scenario_from_data(data, self.base_path))
        except ScenarioError as error:
            message = str(error).removeprefix(f"{self.base_path}: ")
            return Point(index, identity, values, overrides, error=f"with {_describe(overrides)}: {message}")


def point_id(overrides):
    """The stable id of the point that sets ``overrides``: its keys and values, not its position in the sweep."""
    canonical = json.dumps(sorted((key, float(value)) for key, value in overrides.items()))
    return hashlib.sha256(canonical.encode()).hexdigest()[:16]


def _describe(overrides):
    return ", ".join(f"{key} = {value:.6g}" for key, value in overrides.items())


def parse_key(key):
    """``"terrain.segments[0][1]"`` -> ``["terrain", "segments", 0, 1]``; None when it is no such key."""
    parts = []
    for piece in key.split("."):
        match = _PART.fullmatch(piece)
        if match is None:
            return None
        parts.append(match.group(1))
        parts += [int(i) for i in re.findall(r"\[(\d+)\]", match.group(2))]
    return parts


def _container(data, parts):
    """The table or list holding the last part of ``parts``, or None when the path leads nowhere."""
    node = data
    for part in parts[:-1]:
        node = _child(node, part)
        if node is None:
            return None
    return node if _child(node, parts[-1]) is not None else None


def _child(node, part):
    if isinstance(part, int):
        return node[part] if isinstance(node, list) and part < len(node) else None
    return node.get(part) if isinstance(node, dict) else None


def set_key(data, key, value):
    """Set ``key`` (checked by `load_sweep` to hold a number) in ``data`` to ``value``: an int where the base
    holds an int and the value is whole (a fraction stays a float, which validation then names)."""
    parts = parse_key(key)
    node = _container(data, parts)
    whole = isinstance(node[parts[-1]], int) and float(value).is_integer()
    node[parts[-1]] = int(value) if whole else float(value)


def load_sweep(path):
    """Read and check the sweep file at ``path``; every problem is one `ScenarioError` naming file and key."""
    path = Path(path)
    root = load_document(path)
    root.allow("base", "axes", "sample", "sweep")
    base_path = path.parent / root.string("base")
    base = read_toml(base_path)
    # a base that is no valid scenario is named as climb plan names it
    scenario = scenario_from_data(copy.deepcopy(base), base_path)
    axes = tuple(_axis(table, base) for table in root.tables("axes"))
    keys = [key for axis in axes for key in (axis.key, *(linked.key for linked in axis.also))]
    repeated = sorted({key for key in keys if keys.count(key) > 1})
    if repeated:
        raise root.error("axes", f"the key '{repeated[0]}' is set by more than one axis or linked key; "
                                 f"set each key once")
    sample = root.table("sample", default=None)
    sample_n, seed = None, 0
    if sample is not None:
        sample.allow("n", "seed")
        sample_n = sample.integer("n", minimum=1)
        seed = sample.integer("seed", minimum=0, default=0)
    settings = root.table("sweep", default=None)
    timeout_s, keep_plans = DEFAULT_TIMEOUT_S, "none"
    if settings is not None:
        settings.allow("timeout_s", "keep_plans")
        timeout_s = settings.number("timeout_s", positive=True, default=DEFAULT_TIMEOUT_S)
        keep_plans = settings.string("keep_plans", choices=KEEP_PLANS, default="none")
    root.finish()
    return SweepSpec(path=path, base_path=base_path, base=base, axes=axes, scenario=scenario, sample_n=sample_n,
                     seed=seed, timeout_s=timeout_s, keep_plans=keep_plans)


def _axis(table, base):
    table.allow("key", "values", "range", "also")
    key = _number_key(table, "key", table.string("key"), base)
    if table.has("values") == table.has("range"):
        raise table.error("values", "give exactly one of 'values' ([v, ...]) or 'range' ([lo, hi, n]: n points "
                                    "from lo to hi inclusive)")
    if table.has("values"):
        values = tuple(table.numbers("values"))
        if not values:
            raise table.error("values", "must be a non-empty list of numbers")
        low, high = min(values), max(values)
    else:
        raw = table.raw("range")
        if not isinstance(raw, list) or len(raw) != 3 or isinstance(raw[2], bool) or not isinstance(raw[2], int):
            raise table.error("range", f"must be [lo, hi, n] with n an integer >= 1, got {raw!r}")
        low, high = table.numbers("range", 3)[:2]
        count = raw[2]
        if count < 1 or low > high or (count == 1 and low != high):
            raise table.error("range", f"must be [lo, hi, n] with lo <= hi and n >= 2 (n = 1 only with lo = hi), "
                                       f"got {raw!r}")
        values = tuple(float(v) for v in np.linspace(low, high, count))
    also = ()
    if table.has("also"):
        raw = table.raw("also")
        if not isinstance(raw, list) or not all(isinstance(item, dict) for item in raw):
            raise table.error("also", "must be a list of tables { key = \"...\", factor = 1.0, offset = 0.0 }")
        also = tuple(_linked(Table(item, table.path, table.key_path(f"also[{i}]")), base)
                     for i, item in enumerate(raw))
    return Axis(key=key, values=values, low=low, high=high, also=also)


def _linked(table, base):
    table.allow("key", "factor", "offset")
    key = _number_key(table, "key", table.string("key"), base)
    return Linked(key, table.number("factor", default=1.0), table.number("offset", default=0.0))


def number_keys(node, prefix=""):
    """Every key of ``node`` (a scenario's data) that holds a number, as an axis writes it (``terrain.mu``,
    ``terrain.segments[0][1]``): what a misspelt axis key is matched against."""
    if isinstance(node, dict):
        for name, child in node.items():
            yield from number_keys(child, f"{prefix}.{name}" if prefix else str(name))
    elif isinstance(node, list):
        for i, child in enumerate(node):
            yield from number_keys(child, f"{prefix}[{i}]")
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        yield prefix


def _number_key(table, field, key, base):
    """``key`` when it names a number of the base scenario; a `ScenarioError` saying why not otherwise."""
    parts = parse_key(key)
    if parts is None:
        raise table.error(field, f"'{key}' is not a scenario key; write it as in the scenario file, dotted and "
                                 f"indexed from 0, e.g. terrain.mu or terrain.segments[0][1]")
    node = _container(base, parts)
    if node is None:
        close = difflib.get_close_matches(key, list(number_keys(base)), n=1, cutoff=0.8)   # a slip, not a guess
        hint = f" (did you mean {close[0]}?)" if close else ""
        raise table.error(field, f"'{key}' is not in the base scenario{hint}; an axis can only vary a key the base "
                                 f"scenario sets (add it there first)")
    value = node[parts[-1]]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        hint = f"; sweep one of its items, e.g. {key}[0]" if isinstance(value, list) else ""
        raise table.error(field, f"'{key}' is not a number in the base scenario (it is {value!r}){hint}")
    return key
