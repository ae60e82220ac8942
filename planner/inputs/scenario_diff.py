"""Differences between two scenarios, key by key (`climb verify --scenario`: the plan's copy against the file).

`differences` walks the `Scenario.to_dict` data of both recursively: objects key
by key, lists of equal length item by item (``terrain.mu[3]``), lists of
different lengths as one difference at the list's key. Numbers are equal when
they agree to `REL_TOL` relative (an int and the same float are equal);
everything else must be equal exactly.
"""

import json
import math

REL_TOL = 1e-12   # [-] numbers this close are the same value (a JSON round trip is exact; this is headroom)


def differences(plan, file):
    """``[{"key", "plan", "file"}]``: every key path where scenario ``plan`` differs from scenario ``file``.

    Both are `planner.inputs.scenario.Scenario`; the values are JSON-ready (a key absent on one side is None there).
    """
    out = []
    _walk(plan.to_dict(), file.to_dict(), "", out)
    return out


def _walk(a, b, key, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for name in list(a) + [name for name in b if name not in a]:
            _walk(a.get(name), b.get(name), f"{key}.{name}" if key else name, out)
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            _walk(x, y, f"{key}[{i}]", out)
    elif not _same(a, b):
        out.append({"key": key, "plan": a, "file": b})


def _same(a, b):
    if _is_number(a) and _is_number(b):
        return a == b or math.isclose(a, b, rel_tol=REL_TOL, abs_tol=0.0)
    return type(a) is type(b) and a == b


def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def format_difference(difference, width=60):
    """``stability.sliding_tolerance: plan 5, file 0.2`` (long values shortened to ``width`` characters)."""
    return f"{difference['key']}: plan {_show(difference['plan'], width)}, file {_show(difference['file'], width)}"


def _show(value, width):
    if _is_number(value):
        return f"{value:.12g}"
    text = json.dumps(value)
    return text if len(text) <= width else text[:width - 3] + "..."
