"""Atomic file output: write a temporary file beside the target, then rename it into place.

An interrupted run leaves no partial file and never clobbers a previous good one.
"""

import os
import tempfile
from pathlib import Path

from .errors import OutputError


def _unwritable(path, error):
    return OutputError(f"{path}: cannot be written ({error.strerror or error}); choose a writable location")


def _create_beside(path):
    """An open descriptor and the path of a new temporary file in ``path``'s directory.

    The file gets the permissions of an ordinary new file under the umask (mkstemp alone makes 0600).
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        handle, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as error:
        raise _unwritable(path, error) from None
    umask = os.umask(0)
    os.umask(umask)
    os.fchmod(handle, 0o666 & ~umask)
    return handle, Path(name)


def temporary_beside(path):
    """Create an empty temporary file next to ``path`` (same directory, so renaming it onto ``path`` is atomic)."""
    handle, tmp = _create_beside(path)
    os.close(handle)
    return tmp


def write_atomically(path, data):
    """Write ``data`` (str or bytes) to ``path`` via a temporary file and `os.replace`."""
    handle, tmp = _create_beside(path)
    try:
        with os.fdopen(handle, "w" if isinstance(data, str) else "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(tmp, path)
    except OSError as error:
        tmp.unlink(missing_ok=True)
        raise _unwritable(path, error) from error
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
