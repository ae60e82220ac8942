"""climb export PLAN --csv FILE: the plan's dense trajectory as CSV, for a robot controller.

One row per trajectory sample, in time order, at the rate the plan states (at least
timing.rate samples per second). The header names every column with its unit:

    t [s], phase, base_x [m], base_y [m], com_x [m], com_y [m], pad0_x [m], pad0_y [m], ...,
    loaded0, loaded1, loaded2, inertial_p [-], inertial_q [m], s [-], s_dot [1/s], s_ddot [1/s^2],
    base_vx [m/s], base_vy [m/s], pad0_vx [m/s], pad0_vy [m/s], ...

loadedN is 1 while leg N's pad rests on its foothold and carries load, 0 while it
swings; inertial_p, inertial_q are gravity plus the inertial wrench of the moving
masses in the box's homogeneous coordinates (weight-relative force, torque over
weight), without the external part. s is the time law: the plan's path parameter
(its knot index, fractional between knots) with its rate and its acceleration, which
holds until the next row; the velocities are the bodies' exact ones at the row's
instant, what a servo controller feeds forward. The plan is re-checked first, as by climb
verify (a controller must not run a plan that fails it); the CSV file must be in an
existing directory you can write in (checked before that), and it is written
atomically (no half-written file, ever).
"""

import argparse
import csv
import io
import sys

import numpy as np

from planner.base.atomic import write_atomically
from planner.base.errors import PlanFileError
from planner.commands.outputs import CSV_SUFFIX, check_output_file, written
from planner.commands.verify import EXIT_VIOLATIONS, format_report
from planner.plan.reader import read_plan
from planner.plan.timing.law import timed_motion
from planner.verify.knots import verify_plan


EXIT_STATUS = """exit status: 0 written; 1 the plan fails the re-check (its report on stdout, nothing written); 2 the
plan file is unreadable or has no trajectory with its time law (untimed, or a climb.plan/1 to /3 file), or the CSV path is not a
.csv file in an existing directory you can write in; 130 interrupted."""


def register(subparsers):
    parser = subparsers.add_parser("export", help="write a plan's timed trajectory as CSV for a controller",
                                   description=__doc__, epilog=EXIT_STATUS,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("plan", help="plan file (.json) written by climb plan")
    parser.add_argument("--csv", required=True, metavar="FILE", help="CSV file to write (.csv)")
    parser.set_defaults(run=run)


def run(args):
    plan = read_plan(args.plan)
    if plan.untimed_reason is not None:
        raise PlanFileError(f"{args.plan}: has no trajectory to export ({plan.untimed_reason}); plan the scenario "
                            f"again with climb plan")
    if plan.trajectory["samples"].s is None:
        raise PlanFileError(f"{args.plan}: its {plan.schema} trajectory has no time law (s, s_dot, s_ddot) to give "
                            f"the bodies' velocities from; plan the scenario again with climb plan")
    check_output_file(args.csv, "--csv", CSV_SUFFIX)
    report = verify_plan(plan)
    if not report.ok:
        print(format_report(report, args.plan), flush=True)
        print(f"climb: nothing written: {args.plan} fails verification", file=sys.stderr)
        return EXIT_VIOLATIONS
    write_atomically(args.csv, trajectory_csv(plan))
    samples = plan.trajectory["samples"]
    written(f"{len(samples)} samples, {samples.t[-1]:.4g} s,", args.csv)
    return 0


def header(legs):
    """The CSV column names, units in brackets."""
    pads = [f"pad{leg}_{axis} [m]" for leg in range(legs) for axis in "xy"]
    return (["t [s]", "phase", "base_x [m]", "base_y [m]", "com_x [m]", "com_y [m]", *pads,
             *(f"loaded{leg}" for leg in range(legs)), "inertial_p [-]", "inertial_q [m]",
             "s [-]", "s_dot [1/s]", "s_ddot [1/s^2]", "base_vx [m/s]", "base_vy [m/s]",
             *(f"pad{leg}_v{axis} [m/s]" for leg in range(legs) for axis in "xy")])


def trajectory_csv(plan):
    """The CSV text of ``plan``'s trajectory (module docstring)."""
    legs = len(plan.phases[0].knots[0].pads)
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(header(legs))
    s = plan.trajectory["samples"]
    n = len(s)
    numbers = np.column_stack([s.t, s.base, s.com, s.pads.reshape(n, -1)]).tolist()
    velocities = timed_motion(plan).at(s.t).velocities.reshape(n, -1)
    motion = np.column_stack([s.inertial, s.s, s.s_dot, s.s_ddot, velocities]).tolist()
    for row, phase, loaded, rest in zip(numbers, s.phase.tolist(), s.loaded.astype(int).tolist(), motion):
        writer.writerow([repr(row[0]), phase, *map(repr, row[1:]), *loaded, *map(repr, rest)])
    return out.getvalue()
