"""climb replay PLAN [--rrd FILE | --spawn | --serve] [--figure PNG]: show a saved plan.

Shows the plan file in the rerun viewer, laid out as climb's default view (the
terrain, the robot at every knot, the regions, margins and forces over time):
in a native viewer window (--spawn, the default when no option is given), in
rerun's web viewer served on 127.0.0.1 (--serve: open the printed address in a
browser; Ctrl-C stops it), or into a recording file to open later (--rrd FILE).
--figure PNG draws the whole plan as a picture instead of, or as well as, the
recording.

Output files: --rrd FILE and --figure PNG must name a file in an existing
directory you can write in (checked before anything is drawn); each is written
atomically (no half-written file, ever).
"""

import argparse
import sys

from viz.options import add_viewer_arguments, wants_viewer

from planner.base.atomic import all_or_none
from planner.commands.outputs import PNG_SUFFIX, RRD_SUFFIX, check_output_file, open_hint, written
from planner.plan.reader import read_plan

EXIT_STATUS = """exit status: 0 shown or written; 2 bad input (the plan file, or an output path that is not a file in an
existing directory you can write in), or the viewer could not be started; 130 interrupted."""


def register(subparsers):
    parser = subparsers.add_parser("replay", help="show a plan file in the rerun viewer or as a figure",
                                   description=__doc__, epilog=EXIT_STATUS,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("plan", help="plan file (.json) written by climb plan")
    add_viewer_arguments(parser)
    parser.set_defaults(run=run)


def run(args):
    from viz.live import Sink
    from viz.recording import new_recording, send_plan, write_rrd

    plan = read_plan(args.plan)
    if args.rrd:
        check_output_file(args.rrd, "--rrd", RRD_SUFFIX)
    if args.figure:
        check_output_file(args.figure, "--figure", PNG_SUFFIX)
    if args.figure or args.rrd:
        with all_or_none() as outputs:     # both files or neither (an error or Ctrl-C leaves them as they were)
            if args.figure:
                from viz.plan_figure import write_plan_figure

                write_plan_figure(plan, outputs.protect(args.figure))
            if args.rrd:
                write_rrd(plan, outputs.protect(args.rrd))
        for what, path in (("figure", args.figure), ("rerun recording", args.rrd)):
            if path:
                written(what, path)
        if args.rrd:
            open_hint(args.rrd)
        if args.rrd or not wants_viewer(args):
            return 0
    rec = new_recording()
    sink = Sink(rec, spawn=not args.serve, serve=args.serve, out=sys.stderr)
    send_plan(rec, plan, sink)
    sink.close()
    return 0
