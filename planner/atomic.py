"""Atomic file output: write a temporary file beside the target, then rename it into place.

An interrupted run leaves no partial file and never clobbers a previous good one.
"""

import os
import tempfile
from pathlib import Path


def write_atomically(path, data):
    """Write ``data`` (str or bytes) to ``path`` via a temporary file and `os.replace`."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = "w" if isinstance(data, str) else "wb"
    handle, tmp_name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, mode) as tmp:
            tmp.write(data)
            tmp.flush()
            os.fsync(tmp.fileno())
        os.replace(tmp_name, path)
    except BaseException:
        Path(tmp_name).unlink(missing_ok=True)
        raise
