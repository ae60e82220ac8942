"""`climb replay PLAN [--rrd FILE | --spawn | --serve] [--figure PNG]`: show a saved plan.

Logs the plan file in rerun's fixed entity tree (viz/entities.py) with the default blueprint:
to an .rrd file (written atomically), to a native viewer (--spawn, the default when no option
is given), or to rerun's web viewer on 127.0.0.1 (--serve). --figure draws the whole plan with
matplotlib instead of, or as well as, the recording.
"""

import sys

from viz.options import add_viewer_arguments, wants_viewer

from ..plan_reader import read_plan


def register(subparsers):
    parser = subparsers.add_parser("replay", help="show a plan file in the rerun viewer or as a figure",
                                   description=__doc__)
    parser.add_argument("plan", help="plan file (.json) written by `climb plan`")
    add_viewer_arguments(parser)
    parser.set_defaults(run=run)


def run(args):
    from viz.live import Sink
    from viz.recording import new_recording, send_plan, write_rrd

    plan = read_plan(args.plan)
    if args.figure:
        from viz.plan_figure import write_plan_figure

        print(f"figure written to {write_plan_figure(plan, args.figure)}")
        if not wants_viewer(args):
            return 0
    if args.rrd:
        write_rrd(plan, args.rrd)
        print(f"rerun recording written to {args.rrd} (open it with: rerun {args.rrd})")
        return 0
    rec = new_recording()
    sink = Sink(rec, spawn=not args.serve, serve=args.serve, out=sys.stdout)
    send_plan(rec, plan, sink)
    sink.close()
    return 0
