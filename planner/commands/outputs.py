"""The files a command will write, checked before any solving or long work, and the notices once written.

A single output file (plan -o FILE, --rrd FILE, --figure PNG, export --csv FILE) must name a file in a
directory that exists and that you can write in: climb never creates folders for it, so a typo in a
path is an error at once rather than a new folder. Only batch mode's -o DIR is created when missing,
and only inside an existing directory (`check_batch_directory`).
"""

import os
import shutil
import sys
from pathlib import Path

from viz.viewer import HOST

from planner.base.errors import OutputError

RRD_SUFFIX, PNG_SUFFIX, JSON_SUFFIX, CSV_SUFFIX = ".rrd", ".png", ".json", ".csv"


def check_output_file(path, option, suffix, otherwise=""):
    """Raise `OutputError` (exit 2) naming ``option``, ``path`` and the fix unless a file can be written there;
    ``otherwise`` ends the message of a wrong suffix (another way to use the option)."""
    path = Path(path)
    if path.suffix.lower() != suffix:
        raise OutputError(f"{option} {path}: must name a {suffix} file (got "
                          f"{repr(path.suffix) if path.suffix else 'no suffix'}); e.g. {path.with_suffix(suffix)}"
                          f"{otherwise}")
    if path.is_dir():
        raise OutputError(f"{option} {path}: is a directory; name a file inside it, e.g. {path / ('out' + suffix)}")
    _check_directory(path.parent, option, path)


def check_batch_directory(path, option="-o", writes="DIR/<stem>.plan.json"):
    """An output DIR (batch mode's, the figures'): an existing writable directory, or a new one whose parent
    exists (created later). ``writes`` names what goes into it, for the message."""
    path = Path(path)
    if path.exists():
        if not path.is_dir():
            raise OutputError(f"{option} {path}: exists and is not a directory; it is to hold "
                              f"{writes}, so name a directory")
        _writable(path, option, path)
        return
    _check_directory(path.parent, option, path)


def _check_directory(directory, option, path):
    if not directory.exists():
        raise OutputError(f"{option} {path}: the directory {directory} does not exist; create it first "
                          f"(mkdir -p {directory}) or choose another path")
    if not directory.is_dir():
        raise OutputError(f"{option} {path}: {directory} is not a directory; choose another path")
    _writable(directory, option, path)


def _writable(directory, option, path):
    if not os.access(directory, os.W_OK | os.X_OK):
        raise OutputError(f"{option} {path}: you cannot write in the directory {directory}; "
                          f"choose a writable location")


def written(what, path):
    """The notice that ``what`` was written to ``path``: a progress message, so on stderr (results are on stdout)."""
    print(f"{what} written to {path}", file=sys.stderr, flush=True)


def open_hint(rrd=None, plan_path=None):
    """The one hint on how to look at what was written, on stderr. rerun's web viewer works on a machine
    without a display too (docs/cli.md, "Viewing from a remote or headless machine"); bound to 127.0.0.1 like
    every viewer climb starts (rerun's own default is every interface)."""
    if rrd is not None:
        rerun = _beside_python("rerun")
        hint = (f"open it with: {rerun} --web-viewer --bind {HOST} {rrd}   (in a browser, also without a display; "
                f"with one: {rerun} {rrd})")
    else:
        hint = (f"show it with: {_beside_python('climb')} replay {plan_path} --serve   (or --rrd FILE.rrd, or "
                f"--figure FILE.png)")
    print(hint, file=sys.stderr, flush=True)


def _beside_python(command):
    """``command`` as the user can type it: its name when it is on PATH, else the script installed beside this
    Python (a virtualenv that is not activated, as `make plan` runs it)."""
    if shutil.which(command) is not None:
        return command
    script = Path(sys.executable).parent / command
    return str(script) if script.is_file() else command
