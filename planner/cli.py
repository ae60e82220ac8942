"""The `climb` command line: one subcommand per module in planner/commands.

Errors the user can fix end with one line on stderr and the exit code of
planner.errors (2: bad input file, 3: no plan); never a traceback.
"""

import argparse
import sys

from models.errors import ClimbError, ModelInputError

from .commands import export, figures, plan, region, replay, verify
from .errors import EXIT_BAD_INPUT

COMMANDS = (plan, replay, verify, export, region, figures)


def build_parser():
    parser = argparse.ArgumentParser(
        prog="climb", description="Plan quasi-static climbs of a multi-legged robot and inspect them.")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.register(subparsers)
    return parser


def main(argv=None):
    """Run one climb command; returns the process exit code."""
    args = build_parser().parse_args(argv)
    try:
        return args.run(args) or 0
    except ModelInputError as error:
        print(f"climb: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ClimbError as error:
        print(f"climb: {error}", file=sys.stderr)
        return getattr(error, "exit_code", EXIT_BAD_INPUT)
    except KeyboardInterrupt:
        print("climb: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
