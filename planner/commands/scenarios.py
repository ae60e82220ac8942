"""climb scenarios [NAME] [-o FILE]: the scenarios that ship with climb.

Without NAME, one line per shipped scenario: its name and description. With NAME, the scenario is copied to FILE
(default ./NAME.toml, never over an existing file), with the terrain profile it reads (a profile path next
to it), so that it can be edited and planned: climb plan NAME.toml. climb plan NAME plans a shipped one
as it is.
"""

import argparse
import shutil
import tomllib
from pathlib import Path

from planner.base.errors import UsageError
from planner.commands.outputs import written
from planner.inputs.shipped import scenario_folder, shipped_scenarios

EXIT_STATUS = "exit status: 0 listed or copied; 2 an unknown NAME, or FILE exists or is not in an existing directory"


def register(subparsers):
    parser = subparsers.add_parser("scenarios", help="list the shipped scenarios, or copy one out to edit",
                                   description=__doc__, epilog=EXIT_STATUS,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("name", nargs="?", metavar="NAME", help="a shipped scenario to copy, e.g. zigzag_30")
    parser.add_argument("-o", "--output", type=Path, metavar="FILE", help="where to copy it (default ./NAME.toml)")
    parser.set_defaults(run=run)


def run(args):
    shipped = shipped_scenarios()
    if not shipped:
        raise UsageError("no shipped scenarios found: this climb was installed without its data files; reinstall "
                         "it with pip install (a wheel or the source tree)")
    if args.name is None:
        if args.output is not None:
            raise UsageError("-o: name the scenario to copy, e.g. climb scenarios zigzag_30 -o mine.toml")
        width = max(map(len, shipped))
        for name, path in shipped.items():
            print(f"{name:<{width}}  {_description(path)}")
        print(f"(in {scenario_folder()}; plan one with: climb plan NAME)")
        return 0
    name = args.name.removesuffix(".toml")
    if name not in shipped:
        raise UsageError(f"scenario {args.name!r}: not a shipped scenario; shipped: {', '.join(shipped)}")
    target = args.output or Path(f"{name}.toml")
    if target.exists():
        raise UsageError(f"-o: {target} exists; climb scenarios does not overwrite a file, choose another name")
    if not target.resolve().parent.is_dir():
        raise UsageError(f"-o: {target.parent} is not an existing directory")
    profile = _profile(shipped[name])
    if profile is not None and (target.parent / profile).exists():
        raise UsageError(f"-o: {target.parent / profile} (the terrain profile {name} reads) exists; copy it into "
                         f"another directory")
    if profile is not None:
        (target.parent / profile).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(shipped[name].parent / profile, target.parent / profile)
        written("terrain profile", target.parent / profile)
    shutil.copyfile(shipped[name], target)
    written("scenario", target)
    return 0


def _description(path):
    try:
        return tomllib.loads(path.read_text()).get("description", "")
    except (OSError, tomllib.TOMLDecodeError):
        return "(unreadable)"


def _profile(path):
    """The terrain profile file a shipped scenario reads (relative to it), or None."""
    profile = tomllib.loads(path.read_text()).get("terrain", {}).get("profile")
    return None if profile is None else Path(profile)
