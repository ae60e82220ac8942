"""Batch mode of climb plan: ``climb plan A.toml B.toml ... -o DIR`` (docs/cli.md, "Batch planning").

Runs when more than one scenario is given, or when ``-o`` names an existing directory or ends with "/".
DIR is created when missing, but only inside an existing directory (checked before planning anything).
Every scenario is planned in this one process by `planner.batch.plan_many` into ``DIR/<stem>.plan.json``;
one failing scenario never stops the others. On stderr: a header per scenario, its progress line and
its result (with the full message of a failure). On stdout at the end: the summary table, one line per
scenario and a total line. Exit status: 0 when every scenario was planned, 2 when any scenario file was
bad input, 1 otherwise (something infeasible, not solved, not written or an error).
"""

import os
import sys
from collections import Counter
from pathlib import Path

from planner.base.errors import EXIT_BAD_INPUT, UsageError
from planner.batch import BAD_INPUT, PLANNED, STATUSES, plan_many
from planner.commands.outputs import check_batch_directory
from planner.commands.progress import ProgressLine

EXIT_NOT_ALL_PLANNED = 1
PER_PLAN = {"rrd": "--rrd", "spawn": "--spawn", "serve": "--serve", "figure": "--figure",
            "explain": "--explain"}   # refused in batch mode
COLUMNS = ("scenario", "status", "cost", "iterations", "wall [s]")


def is_batch(args):
    """Whether ``climb plan`` ``args`` ask for batch mode: several scenarios, or ``-o`` a directory."""
    output = args.output
    return len(args.scenario) > 1 or (output is not None and (output.endswith(("/", os.sep)) or Path(output).is_dir()))


def run_batch(args):
    """Plan ``args.scenario`` into the directory ``args.output``; print the summary; return the exit code."""
    count = len(args.scenario)
    refused = [flag for name, flag in PER_PLAN.items() if getattr(args, name)]
    if refused:
        raise UsageError(f"{', '.join(refused)}: a per-plan option, not available in batch mode ({count} scenario(s) "
                         f"into the directory {args.output or '?'}); plan one scenario with -o FILE to use it, "
                         f"or show a plan of the batch afterwards with: climb replay DIR/<stem>.plan.json "
                         f"[--rrd FILE | --spawn | --serve] [--figure PNG]")
    if args.output is None:
        raise UsageError(f"{count} scenarios need -o DIR: each plan is written to DIR/<scenario file stem>.plan.json")
    check_batch_directory(args.output)
    progress = BatchProgress(count)
    try:
        plan_many(args.scenario, args.output, swings=args.steps, keep_failed=args.keep_failed, keep_plans=False,
                  on_start=progress.start, on_done=progress.done)
    except KeyboardInterrupt:
        progress.close()
        print(summary_table(progress.results, given=count), flush=True)
        raise
    print(summary_table(progress.results))
    return exit_code(progress.results)


def exit_code(results):
    """0 when every scenario was planned, 2 when any was bad input, 1 otherwise."""
    if any(result.status == BAD_INPUT for result in results):
        return EXIT_BAD_INPUT
    return 0 if all(result.planned for result in results) else EXIT_NOT_ALL_PLANNED


class BatchProgress:
    """On stderr, per scenario: ``[i/n] FILE``, the `ProgressLine` of its solves, then its result line."""

    def __init__(self, total, stream=None):
        self.total, self.stream = total, sys.stderr if stream is None else stream
        self.line, self.results = None, []

    def start(self, index, source):
        print(f"[{index + 1}/{self.total}] {source}", file=self.stream, flush=True)
        self.line = ProgressLine(self.stream)
        return self.line

    def done(self, index, result):
        self.close()
        self.results.append(result)
        print(f"  {result_line(result)}", file=self.stream, flush=True)

    def close(self):
        if self.line is not None:
            self.line.close()
            self.line = None


def result_line(result):
    """One scenario's outcome in words: cost and plan file, or the status and the whole message."""
    if result.planned:
        where = "" if result.plan_path is None else f": {result.plan_path}"
        return (f"planned, cost {result.cost:.10g}, {result.iterations} Ipopt iterations, "
                f"{result.wall_time_s:.2f} s{where}")
    kept = "" if result.plan_path is None else f" (failed plan written to {result.plan_path})"
    return f"{result.status}: {result.error}{kept}"


def _cells(result):
    cost = "-" if result.cost is None else f"{result.cost:.10g}"
    iterations = "-" if result.iterations is None else str(result.iterations)
    return (result.stem, result.status, cost, iterations, f"{result.wall_time_s:.2f}")


def summary_table(results, given=None):
    """The summary: a header, one row per result (stem, status, cost, Ipopt iterations over every attempt,
    wall time) and a total row; ``given`` scenarios of which only ``results`` ran say it was interrupted."""
    rows = [COLUMNS] + [_cells(result) for result in results]
    planned = sum(result.planned for result in results)
    rows.append(("total", f"{planned} of {len(results)} planned", "",
                 str(sum(result.iterations or 0 for result in results)),
                 f"{sum(result.wall_time_s for result in results):.2f}"))
    widths = [max(len(row[i]) for row in rows) for i in range(len(COLUMNS))]
    lines = ["  ".join([row[0].ljust(widths[0]), row[1].ljust(widths[1])]
                       + [cell.rjust(width) for cell, width in zip(row[2:], widths[2:])]).rstrip()
             for row in rows]
    counts = Counter(result.status for result in results)
    others = ", ".join(f"{counts[status]} {status}" for status in STATUSES if status != PLANNED and counts[status])
    if others:
        lines[-1] += f"   ({others})"
    if given is not None and given > len(results):
        lines[-1] += f"; interrupted after {len(results)} of {given} scenarios"
    return "\n".join(lines)
