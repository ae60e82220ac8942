"""climb sweep SWEEP.toml -o OUTDIR: plan every point of a parameter sweep on a Dask cluster.

A sweep file names a base scenario and axes over its keys (a grid, or seeded random samples); every point
is planned and verified as climb plan would plan it, and recorded as one row of a Parquet table: its
status, cost and cost terms, smallest margins, Ipopt iterations, climb time, the failure's constraint
family, and the time it took. The file format is in scenarios/README.md, "Sweep files".

The points run on a Dask LocalCluster of --workers single-threaded worker processes (default: one per
usable core), or on the cluster of --scheduler ADDRESS; a worker reuses the solvers it built for points
of one problem structure. Each row is written to OUTDIR/parts/ as it arrives, so an interrupted sweep
loses no finished point and --resume plans only the missing ones. At the end (also after Ctrl-C) the
whole table is written to OUTDIR/results.parquet, with a copy of the sweep file beside it; with
[sweep] keep_plans, the plan files go to OUTDIR/plans/. --figure PNG draws the map of two axes: cost
where a plan was found, failures marked by status and family, and, for friction against a mirrored
zigzag angle, where a closed-form necessary condition already rules a plan out.

Point statuses: optimal and feasible (verified plans), infeasible (certified), not_solved (no attempt
verified, which proves nothing), bad_input (the point's values make an invalid scenario), timeout (past
[sweep] timeout_s), crashed (its worker process died on every try), error (a bug in climb).
"""

import argparse
import sys
import time
from collections import Counter

from planner.base.errors import ClusterError, UsageError
from planner.commands.outputs import PNG_SUFFIX, check_batch_directory, check_output_file, written

EXIT_STATUS = """exit status: 0 every point ran, whatever its status; 1 some point crashed or ended in an error, or
the cluster had no worker for 2 minutes (the points not planned have no row); 2 bad input (the sweep file,
its base scenario, an option, the output directory, a --scheduler that does not answer within 10 s); 130
interrupted, 143 terminated (the rows finished so far are kept: run again with --resume)."""
EXIT_FAILED_POINTS = 1
PROGRESS_LINES = 20        # without a terminal: about this many progress lines per sweep


def register(subparsers):
    parser = subparsers.add_parser("sweep", help="plan a parameter sweep (a grid or samples) on a Dask cluster",
                                   description=__doc__, epilog=EXIT_STATUS,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sweep", metavar="SWEEP", help="sweep file (.toml), e.g. scenarios/sweeps/zigzag_mu_angle.toml")
    parser.add_argument("-o", "--output", metavar="OUTDIR", required=True,
                        help="directory of the results (created if missing, inside an existing directory)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N",
                       help="worker processes of the local Dask cluster (default: one per usable core)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="plan on an existing Dask cluster, e.g. tcp://10.0.0.5:8786 (its workers must have climb "
                            "installed and, to keep plans, write to OUTDIR)")
    parser.add_argument("--resume", action="store_true",
                        help="plan only the points OUTDIR has no row for (same base scenario and axes)")
    parser.add_argument("--figure", metavar="PNG", help="draw the map of the sweep into this .png file")
    parser.add_argument("--x", metavar="KEY", help="the axis key across the map (default: the first axis)")
    parser.add_argument("--y", metavar="KEY", help="the axis key up the map (default: the second axis)")
    parser.set_defaults(run=run)


def run(args):
    """Check the options and outputs, run the sweep, print the summary; the exit code."""
    from planner.sweeps.spec import load_sweep

    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers {args.workers}: must be an integer >= 1")
    if (args.x or args.y) and not args.figure:
        raise UsageError("--x and --y choose the axes of the map: give them with --figure PNG")
    check_batch_directory(args.output, writes="the sweep's results (parts/, results.parquet)")
    if args.figure:
        check_output_file(args.figure, "--figure", PNG_SUFFIX)
    spec = load_sweep(args.sweep)
    for option, key in (("--x", args.x), ("--y", args.y)):
        if key is not None and key not in spec.axis_keys:
            raise UsageError(f"{option} {key}: is not an axis of {spec.path}; its axes: {', '.join(spec.axis_keys)}")
    from planner.sweeps.run import run_sweep      # imports dask: only when a sweep runs
    from planner.sweeps.store import RESULTS, result_rows

    progress = SweepProgress()
    try:
        store = run_sweep(spec, args.output, workers=args.workers, scheduler=args.scheduler, resume=args.resume,
                          on_row=progress, on_stage=lambda text: print(text, file=sys.stderr, flush=True))
    except (KeyboardInterrupt, ClusterError) as error:     # the rows so far are stored; the summary says how many
        progress.close()
        print(summary(progress, stopped="stopped" if isinstance(error, ClusterError) else "interrupted"), flush=True)
        raise
    progress.close()
    results = store.directory / RESULTS
    written("results", results)
    print(summary(progress, rows=result_rows(store.directory)))
    if args.figure:
        from planner.sweeps.sweep_map import draw_sweep_map, sweep_necessary_condition

        necessary = sweep_necessary_condition(spec.scenario, spec.axes, args.x, args.y)   # friction x angle only
        draw_sweep_map(results, args.figure, args.x, args.y, necessary=necessary)
        written("figure", args.figure)
    statuses = progress.counts
    return EXIT_FAILED_POINTS if statuses["crashed"] or statuses["error"] else 0


class SweepProgress:
    """The progress line on stderr, called with each stored row: points done, rate, ETA, the last point's
    status; redrawn in place on a terminal, otherwise about PROGRESS_LINES lines per sweep."""

    def __init__(self, stream=None):
        self.stream = sys.stderr if stream is None else stream
        self.tty = self.stream.isatty()
        self.started, self.counts, self.done, self.total, self.last = time.perf_counter(), Counter(), 0, 0, None

    def __call__(self, row, done, total):
        self.counts[row["status"]] += 1
        self.done, self.total = done, total
        elapsed = time.perf_counter() - self.started
        rate = done / elapsed if elapsed > 0 else 0.0
        eta = (total - done) / rate if rate > 0 else 0.0
        self.last = (f"[{done:{len(str(total))}d}/{total}] {100 * done / max(total, 1):3.0f} %  {rate:.2f} points/s  "
                     f"ETA {_clock(eta)}  point {row['point']}: {row['status']}")
        if self.tty:
            self.stream.write("\r\033[K" + self.last)
            self.stream.flush()
        elif done == total or done % max(1, total // PROGRESS_LINES) == 0:
            print(self.last, file=self.stream, flush=True)

    @property
    def elapsed(self):
        return time.perf_counter() - self.started

    def close(self):
        if self.tty and self.last is not None:
            self.stream.write("\n")
            self.stream.flush()


def _clock(seconds):
    minutes, seconds = divmod(int(round(seconds)), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{seconds:02d}"


def summary(progress, stopped=None, rows=None):
    """The summary on stdout: points per status planned in this run, the total and the rate; ``stopped``: how the
    run ended early ("interrupted", "stopped"), if it did; ``rows``: the rows of the whole table (more than this
    run's after --resume)."""
    from planner.sweeps.point import STATUSES

    width = max(len(status) for status in STATUSES)
    lines = [f"{'status'.ljust(width)}  points"]
    lines += [f"{status.ljust(width)}  {progress.counts[status]:6d}" for status in STATUSES if progress.counts[status]]
    elapsed = progress.elapsed
    total = f"{'total'.ljust(width)}  {progress.done:6d}   {progress.done / elapsed if elapsed > 0 else 0:.2f} points/s " \
            f"over {elapsed:.1f} s"
    if rows is not None and rows != progress.done:
        total += f"; {rows} rows in the table with those of earlier runs"
    if stopped:
        total += f"; {stopped} after {progress.done} of {progress.total} points (run again with --resume)"
    return "\n".join(lines + [total])
