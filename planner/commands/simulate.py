"""climb simulate PLAN [--rrd FILE] [--csv FILE] [--json] [--speed F] [--mu-scale F] [--servos-only]: run a plan
on a simulated robot in MuJoCo and say whether it executes.

The robot is a multibody: a free planar base with the scenario's mass, three legs of
servoed hip and length joints with the pad masses at their ends, feet kept parallel to
the body, curved soles of the scenario's pad radius, Coulomb friction of each terrain
segment. It follows the
plan's timed trajectory from the first knot to the last, its servos pressing each resting
pad with the contact force the plan balanced (its internal squeeze included) on top of
tracking the joint references; --servos-only drops that feed-forward (position servos
alone share a three-pad stance's load by their deflections). What it does is measured: the
base's tracking error, every resting pad's slip and footprint travel along its segment,
separation and normal force, the body's rotation during swings, the servo forces, and
falls (a footprint off its segment, a pad on its sole's edge, a leg into the terrain,
the base on the terrain or below its clearance). The verdict applies stated thresholds
(base error 2 cm, slip 1 cm, footprint travel the scenario's sliding tolerance,
separation 1 mm, rotation the bounded-sliding bound); the first failure is named with
its phase and time.

The plan is re-checked first, as by climb verify: a plan that fails it is not simulated.
--speed F plays the plan F times faster; --mu-scale F multiplies every friction
coefficient by F (the plan itself is not changed). The summary goes to stdout (--json:
the whole result as JSON instead); --csv FILE writes the measured series, one row every
2 ms; --rrd FILE a rerun recording of the simulated robot drawn over the planned one on
the time timeline. Output files must be in an existing directory you can write in
(checked before the run) and are written atomically. Needs the optional extra
climb[sim] (MuJoCo): pip install 'climb[sim]'.
"""

import argparse
import json
import sys

from planner.base.atomic import write_atomically
from planner.base.errors import PlanFileError
from planner.commands.outputs import CSV_SUFFIX, RRD_SUFFIX, check_output_file, open_hint, written
from planner.plan.reader import read_plan
from planner.verify.knots import verify_plan

EXIT_FAILED = 1
EXIT_STATUS = """exit status: 0 the plan executes; 1 the simulated robot fails a check (the summary names the first
failure: phase, time, what); 2 bad input: the plan file is unreadable, untimed or fails the re-check of climb
verify, an option's value is not allowed, an output path is not a file in an existing directory you can
write in, or MuJoCo (climb[sim]) is not installed; 130 interrupted (nothing written)."""


def register(subparsers):
    parser = subparsers.add_parser("simulate", help="run a plan on a simulated robot (MuJoCo) and judge it",
                                   description=__doc__, epilog=EXIT_STATUS,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("plan", help="plan file (.json) written by climb plan")
    parser.add_argument("--rrd", metavar="FILE", help="rerun recording (.rrd) of the simulated robot over the plan")
    parser.add_argument("--csv", metavar="FILE", help="CSV file (.csv) of the measured series")
    parser.add_argument("--json", action="store_true", help="print the whole result as JSON on stdout")
    parser.add_argument("--speed", type=float, default=1.0, metavar="F",
                        help="play the plan F times faster (default 1)")
    parser.add_argument("--mu-scale", type=float, default=1.0, metavar="F",
                        help="multiply every terrain friction coefficient by F (default 1)")
    parser.add_argument("--servos-only", action="store_true",
                        help="position servos only: do not feed the plan's contact forces forward (its squeeze)")
    parser.set_defaults(run=run)


def run(args):
    from planner.sim.simulation import check_factor, check_simulable

    check_factor(args.speed, "--speed", 0.0, strict=True)
    check_factor(args.mu_scale, "--mu-scale", 0.0, strict=False)
    from planner.sim import engine      # noqa: F401  MuJoCo, the optional extra: a missing one is said at once
    plan = read_plan(args.plan)
    if args.rrd:
        check_output_file(args.rrd, "--rrd", RRD_SUFFIX)
    if args.csv:
        check_output_file(args.csv, "--csv", CSV_SUFFIX)
    check_simulable(plan, args.plan)
    _check_verified(plan, args.plan)
    from planner.sim import report, simulate_plan

    print(f"simulating {plan.timing['total'] / args.speed:.4g} s of climb in MuJoCo ...", file=sys.stderr, flush=True)
    sim = simulate_plan(plan, speed=args.speed, mu_scale=args.mu_scale, feedforward=not args.servos_only)
    if args.json:
        print(json.dumps({**report.to_dict(sim, args.plan), "wall_time": sim.wall_time}, indent=1))
    else:
        print(report.summary_text(sim, args.plan), flush=True)
    if args.csv:
        write_atomically(args.csv, report.csv_text(sim))
        written("simulated series", args.csv)
    if args.rrd:
        from planner.sim.recording import write_simulation_rrd

        written("rerun recording", write_simulation_rrd(sim, args.rrd))
        open_hint(args.rrd)
    return 0 if sim.verdict.executed else EXIT_FAILED


def _check_verified(plan, path):
    """`PlanFileError` (exit 2) unless ``plan`` passes the re-check of climb verify: an unsound plan is no test of
    the robot."""
    report = verify_plan(plan)
    if not report.ok:
        first = report.violations[0]
        raise PlanFileError(f"{path}: fails the re-check of climb verify ({len(report.violations)} violation(s), the "
                            f"first: {first.condition}); nothing simulated; see climb verify {path}")
