"""Reading TOML input files with errors that name the file, the key and what is allowed.

Every scenario and stance file goes through `load_document` and `Table`, so
bad input always ends in one `ScenarioError` line such as
``scenarios/x.toml: key 'robot.pad_mass': must be a number > 0, got -1``.
"""

import difflib
import math
import tomllib
from pathlib import Path

from planner.base.errors import ScenarioError
from planner.base.textfile import read_user_text

_REQUIRED = object()


def read_toml(path):
    """The data (a dict) of the TOML file at ``path``; any unreadable or invalid file is a ScenarioError."""
    text = read_user_text(Path(path), ScenarioError, "a .toml file")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError(f"{path}: is not valid TOML ({error})") from None


def load_document(path):
    """Parse the TOML file at ``path`` into a root `Table`; any unreadable file is a ScenarioError."""
    return Table(read_toml(path), Path(path), "")


def _describe(value):
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


class Table:
    """One TOML table, read key by key; `finish` rejects the keys nobody asked for."""

    def __init__(self, data, path, prefix):
        self._data, self.path, self._prefix = data, Path(path), prefix
        self._known = set()  # every key some reader asked about, present or not

    def key_path(self, key):
        """The dotted key as the user wrote it, e.g. ``robot.legs[1].reach``."""
        return f"{self._prefix}.{key}" if self._prefix else str(key)

    def error(self, key, message):
        """A ScenarioError naming this file and ``key``."""
        return ScenarioError(f"{self.path}: key '{self.key_path(key)}': {message}")

    def has(self, key):
        """Whether ``key`` is present; asking makes it a known (allowed) key."""
        self._known.add(key)
        return key in self._data

    def keys(self):
        return list(self._data)

    def _get(self, key, default, expected=None):
        """The raw value of ``key``; a missing required key names what it must be (``expected``)."""
        self._known.add(key)
        if key in self._data:
            return self._data[key]
        if default is _REQUIRED:
            message = "is missing" + (f"; expected {expected}" if expected else "")
            # keys not read yet may still be valid, so only a near-identical spelling is a likely typo
            typo = difflib.get_close_matches(key, [str(k) for k in self._data if k not in self._known], n=1,
                                             cutoff=0.9)
            if typo:
                message += f" (is '{typo[0]}' a misspelling of it?)"
            raise self.error(key, message)
        return default

    def raw(self, key, default=None):
        """The unconverted value of ``key`` (for shapes no typed reader covers); a known key from now on."""
        return self._get(key, default)

    def number(self, key, *, minimum=None, maximum=None, positive=False, default=_REQUIRED):
        """A finite float, optionally > 0 or within [minimum, maximum]."""
        value = self._get(key, default, self._allowed(minimum, maximum, positive))
        if value is default and default is not _REQUIRED:
            return value
        return self._check_number(key, value, minimum, maximum, positive)

    def _check_number(self, key, value, minimum, maximum, positive):
        allowed = self._allowed(minimum, maximum, positive)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(key, f"must be {allowed}, got {_describe(value)}")
        value = float(value)
        if not math.isfinite(value):
            raise self.error(key, f"must be a finite number, got {value}")
        if (positive and value <= 0) or (minimum is not None and value < minimum) or (
                maximum is not None and value > maximum):
            raise self.error(key, f"must be {allowed}, got {value:g}")
        return value

    @staticmethod
    def _allowed(minimum, maximum, positive):
        parts = ["a number"]
        if positive:
            parts.append("> 0")
        if minimum is not None and maximum is not None:
            parts.append(f"in [{minimum:g}, {maximum:g}]")
        elif minimum is not None:
            parts.append(f">= {minimum:g}")
        elif maximum is not None:
            parts.append(f"<= {maximum:g}")
        return " ".join(parts)

    def integer(self, key, *, minimum=None, maximum=None, default=_REQUIRED):
        """An int (booleans and floats rejected), optionally within [minimum, maximum]."""
        bounds = self._allowed(minimum, maximum, False).replace("a number", "an integer")
        value = self._get(key, default, bounds)
        if value is default and default is not _REQUIRED:
            return value
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"must be {bounds}, got {_describe(value)}")
        if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
            raise self.error(key, f"must be {bounds}, got {value}")
        return value

    def numbers(self, key, length=None, *, minimum=None, maximum=None, positive=False, default=_REQUIRED):
        """A list of finite floats, of exactly ``length`` items when given."""
        value = self._get(key, default, "a list of numbers" if length is None else f"a list of {length} numbers")
        if value is default and default is not _REQUIRED:
            return value
        if not isinstance(value, list):
            raise self.error(key, f"must be a list of numbers, got {_describe(value)}")
        if length is not None and len(value) != length:
            raise self.error(key, f"must have {length} numbers, got {len(value)}")
        return [self._check_number(f"{key}[{i}]", item, minimum, maximum, positive)
                for i, item in enumerate(value)]

    def vector(self, key, length=2, default=_REQUIRED):
        """A tuple of ``length`` finite floats, e.g. a point ``[x, y]``."""
        value = self.numbers(key, length, default=default)
        return value if value is default else tuple(value)

    def interval(self, key, default=_REQUIRED):
        """A ``[lo, hi]`` pair with lo <= hi."""
        value = self.vector(key, 2, default=default)
        if value is not default and value[0] > value[1]:
            raise self.error(key, f"must be [lo, hi] with lo <= hi, got [{value[0]:g}, {value[1]:g}]")
        return value

    def string(self, key, choices=None, default=_REQUIRED):
        """A string, one of ``choices`` when given."""
        allowed = f"one of {', '.join(repr(c) for c in choices)}" if choices else "a string"
        value = self._get(key, default, allowed)
        if value is default and default is not _REQUIRED:
            return value
        if not isinstance(value, str) or (choices and value not in choices):
            raise self.error(key, f"must be {allowed}, got {_describe(value)}")
        return value

    def boolean(self, key, default=_REQUIRED):
        value = self._get(key, default, "true or false")
        if value is default and default is not _REQUIRED:
            return value
        if not isinstance(value, bool):
            raise self.error(key, f"must be true or false, got {_describe(value)}")
        return value

    def table(self, key, default=_REQUIRED):
        """The sub-table ``key`` (``[key]`` in TOML)."""
        value = self._get(key, default, f"a table [{self.key_path(key)}]")
        if value is default and default is not _REQUIRED:
            return value
        if not isinstance(value, dict):
            raise self.error(key, f"must be a table ([{self.key_path(key)}]), got {_describe(value)}")
        return Table(value, self.path, self.key_path(key))

    def tables(self, key, default=_REQUIRED):
        """The array of tables ``key`` (``[[key]]`` in TOML), at least one."""
        value = self._get(key, default, f"a non-empty array of tables [[{self.key_path(key)}]]")
        if value is default and default is not _REQUIRED:
            return value
        if not isinstance(value, list) or not value or not all(isinstance(v, dict) for v in value):
            raise self.error(key, f"must be a non-empty array of tables ([[{self.key_path(key)}]])")
        return [Table(item, self.path, f"{self.key_path(key)}[{i}]") for i, item in enumerate(value)]

    def allow(self, *keys):
        """Declare every key this table may hold, and raise for the first other one now, before any value is
        read: a misspelt key (``segmens``) is named with the nearest valid one, never reported as the valid
        key being missing."""
        self._known.update(keys)
        self.finish()

    def finish(self):
        """Raise for the first key of this table that no reader asked for, suggesting the nearest valid one."""
        for key in self._data:
            if key not in self._known:
                known = sorted(self._known)
                close = difflib.get_close_matches(str(key), known, n=1)
                hint = f"did you mean '{close[0]}'?" if close else f"allowed keys: {', '.join(known) or 'none'}"
                raise self.error(key, f"is not a known key; {hint}")
