"""Atomic file output: write a temporary file beside the target, then rename it into place.

An interrupted run leaves no partial file and never clobbers a previous good one. Several files of one
run (a plan, its picture and its recording) are written all or none (`all_or_none`).
"""

import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

from planner.base import interrupts
from planner.base.errors import OutputError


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


class _Outputs:
    """The files of an `all_or_none` block: each target as it was before the block (a hard link to its previous
    file, beside it, or None when it did not exist)."""

    def __init__(self):
        self._previous = []

    def protect(self, path):
        """Note ``path`` as an output of the block, before it is written; returns it."""
        path = Path(path)
        with interrupts.held():     # no link left behind untracked
            previous = None
            if path.is_file():
                previous = temporary_beside(path)
                previous.unlink()
                try:
                    os.link(path, previous)
                except OSError:     # a file system without hard links: a copy keeps the previous file too
                    shutil.copy2(path, previous)
            self._previous.append((path, previous))
        return path

    def restore(self):
        """Every output as it was before the block: previous files back, new ones removed."""
        with interrupts.held():
            for path, previous in reversed(self._previous):
                if previous is None:
                    path.unlink(missing_ok=True)
                else:
                    os.replace(previous, path)

    def keep(self):
        """The outputs as written: drop the links to the previous files."""
        with interrupts.held():
            for _, previous in self._previous:
                if previous is not None:
                    previous.unlink(missing_ok=True)


@contextmanager
def all_or_none():
    """A block whose output files (each noted with ``protect(path)`` before it is written, atomically) are kept
    together or not at all: when anything ends the block early, an error or an interrupt (Ctrl-C, SIGTERM), every
    file that existed before is left as it was and every new one is removed. The restoring and the final
    clean-up run with interrupts held (`planner.base.interrupts.held`): they cannot be cut half-way."""
    outputs = _Outputs()
    try:
        yield outputs
        interrupts.check()      # one CasADi swallowed while the files were made ends the block here, too
    except BaseException:
        outputs.restore()
        raise
    outputs.keep()
