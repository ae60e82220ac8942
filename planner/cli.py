"""The climb command line: one subcommand per module in planner/commands.

Errors the user can fix end with one line on stderr and the exit code of
planner.base.errors (2: bad input file, 3: no plan); never a traceback.
"""

import argparse
import os
import signal
import sys

from models.errors import ClimbError, ModelInputError

from planner.base.errors import EXIT_BAD_INPUT
from planner.base.interrupts import Terminated, exit_status, watched
from planner.commands import export, figures, plan, region, replay, scenarios, simulate, sweep, verify

COMMANDS = (plan, replay, verify, export, simulate, region, figures, sweep, scenarios)
EXIT_BROKEN_PIPE = 128 + signal.SIGPIPE   # the shell's status of a tool ended by SIGPIPE
EPILOG = """exit status: 0 done; 1 a plan fails verification (verify, export) or the simulated robot fails
(simulate) or, in batch mode, not every scenario was planned (a sweep: some point crashed); 2 bad input (a
file, an option, an output path, a missing extra); 3 no plan found; 130 interrupted (Ctrl-C), 143 terminated
(SIGTERM).
climb COMMAND --help describes each command and its exit status."""


class _VersionAction(argparse.Action):
    """--version: the installed distribution's version ("climb 0.1.0"), looked up only when asked for (reading
    the package metadata costs every other command tens of milliseconds); a never-installed tree says so."""

    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, help="print climb's version and exit", **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        from importlib.metadata import PackageNotFoundError, version

        try:
            text = f"climb {version('climb')}"
        except PackageNotFoundError:
            text = "climb (not installed: no version)"
        print(text)                 # a result: on stdout, as argparse's own version action prints it
        parser.exit()


def build_parser():
    parser = argparse.ArgumentParser(
        prog="climb", description="Plan quasi-static climbs of a multi-legged robot and inspect them.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action=_VersionAction)
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.register(subparsers)
    return parser


def main(argv=None):
    """Run one climb command; returns the process exit code."""
    args = build_parser().parse_args(argv)
    try:
        with watched():
            return args.run(args) or 0
    except ModelInputError as error:
        print(f"climb: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ClimbError as error:
        print(f"climb: {error}", file=sys.stderr)
        return getattr(error, "exit_code", EXIT_BAD_INPUT)
    except KeyboardInterrupt as interrupt:    # Ctrl-C, or SIGTERM (planner.base.interrupts), in any phase
        print("climb: interrupted (SIGTERM)" if isinstance(interrupt, Terminated) else "climb: interrupted",
              file=sys.stderr)
        return exit_status(interrupt)
    except BrokenPipeError:
        # the reader of stdout left (climb verify PLAN | head): stop quietly, as a shell tool does on SIGPIPE;
        # stdout goes to /dev/null so that Python's flush at exit does not fail again
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_BROKEN_PIPE


if __name__ == "__main__":
    sys.exit(main())
