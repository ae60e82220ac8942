"""The derivative functions of the NLP's bodies, kept on disk between processes (`planner.nlp.assembly`).

Differentiating every body of a default plan costs about half a second, a large part
of a fresh `climb plan`; reading the same functions back costs a few hundredths. The
key of an entry is the body's expression itself (CasADi's serialization of it), the
rows it is differentiated in and the CasADi version, so an entry can only ever be
used for the very expression it was built from: there is nothing to invalidate, and a
plan is the same with or without the cache (the serialized functions are the built
ones, instruction for instruction).

Where: ``$CLIMB_CACHE_DIR`` if set (empty or ``off`` turns the cache off), else
``$XDG_CACHE_HOME/climb`` or ``~/.cache/climb``. An entry that cannot be read (a
truncated file, another format) is rebuilt; a directory that cannot be written only
costs the time of building.
"""

import hashlib
import json
import os
from pathlib import Path

import casadi as ca

from planner.base.atomic import write_atomically
from planner.base.errors import OutputError

ENVIRONMENT = "CLIMB_CACHE_DIR"
FORMAT = 1


def cache_directory():
    """The cache directory, or None when the cache is off."""
    chosen = os.environ.get(ENVIRONMENT)
    if chosen is not None:
        return None if chosen.strip() in ("", "off") else Path(chosen)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "climb"


def entry_path(key):
    """Where the entry of ``key`` (a string) is stored, or None when the cache is off."""
    directory = cache_directory()
    if directory is None:
        return None
    digest = hashlib.sha256(f"{FORMAT}\n{ca.__version__}\n{key}".encode()).hexdigest()
    return directory / "derivatives" / f"{digest}.json"


def load(key):
    """``{name: Function or list}`` stored for ``key``, or None."""
    path = entry_path(key)
    if path is None or not path.is_file():
        return None
    try:
        stored = json.loads(path.read_text())
        if stored.get("key") != key:
            return None            # a digest collision or a foreign file: never trust it
        return {name: ca.Function.deserialize(value) if name in stored["functions"] else value
                for name, value in stored["entries"].items()}
    except (OSError, ValueError, KeyError, RuntimeError):
        return None


def store(key, entries):
    """Keep ``entries`` (``{name: Function or list of ints}``) for ``key``; silently skipped when impossible."""
    path = entry_path(key)
    if path is None:
        return
    functions = [name for name, value in entries.items() if isinstance(value, ca.Function)]
    document = {"key": key, "functions": functions,
                "entries": {name: value.serialize() if name in functions else value for name, value in entries.items()}}
    try:
        write_atomically(path, json.dumps(document))
    except OutputError:
        pass
