"""The scenarios that ship with climb: ``scenarios/`` of the source tree, installed by ``pip install`` as data
files under ``<prefix>/share/climb/scenarios`` (pyproject.toml, ``[tool.setuptools.data-files]``).

`climb plan zigzag_30` plans a shipped scenario by name, `climb scenarios` lists them and copies one out. The
source tree's folder comes first (a checkout, an editable install), then the installed data of this
interpreter's prefix and of the user scheme (``pip install --user``).
"""

import os
import sysconfig
from pathlib import Path

SUBDIRECTORY = Path("share") / "climb" / "scenarios"
SOURCE = Path(__file__).resolve().parents[2] / "scenarios"


def scenario_folder():
    """The folder of the shipped scenarios, or None when neither the source tree nor an install has one."""
    candidates = [SOURCE, Path(sysconfig.get_path("data")) / SUBDIRECTORY]
    user = f"{os.name}_user"
    if user in sysconfig.get_scheme_names():
        candidates.append(Path(sysconfig.get_path("data", user)) / SUBDIRECTORY)
    return next((folder for folder in candidates if (folder / "zigzag_30.toml").is_file()), None)


def shipped_scenarios():
    """``{name: path}`` of every shipped scenario file (the top folder's ``*.toml``), sorted by name."""
    folder = scenario_folder()
    return {} if folder is None else {path.stem: path for path in sorted(folder.glob("*.toml"))}


def scenario_argument(text):
    """A command line's scenario: the file ``text`` names when it exists or looks like a path, else the shipped
    scenario of that name (``zigzag_30`` or ``zigzag_30.toml``), else ``text`` as given (its loader says it is
    missing)."""
    path = Path(text)
    if path.exists() or len(path.parts) > 1:
        return path
    return shipped_scenarios().get(path.stem if path.suffix == ".toml" else text, path)
