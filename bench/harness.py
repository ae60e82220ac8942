"""Timing helpers for benchmarks: medians of repeated runs, never single samples, and timed `climb` processes.

Machines are shared and noisy, so every number is the median of ``repeat`` runs,
each timing ``number`` calls; ratios are taken between numbers of one run.
`climb_process` runs a whole `climb` command in a fresh interpreter and reports its peak RSS.
"""

import statistics
import subprocess
import sys
import time
import tracemalloc
from dataclasses import dataclass


@dataclass(frozen=True)
class Result:
    """One benchmark row of the report."""

    name: str
    value: float
    unit: str
    target: str = ""       # e.g. "<= 50 us"; empty when there is none
    met: bool | None = None
    note: str = ""


def median_seconds(fn, repeat=7, number=None, min_time=0.05):
    """Median over ``repeat`` runs of the time of one call of ``fn`` [s].

    ``number`` calls per run; when None it is chosen so one run takes ``min_time``.
    """
    if number is None:
        number = 1
        while True:
            start = time.perf_counter()
            for _ in range(number):
                fn()
            if time.perf_counter() - start >= min_time or number >= 1 << 20:
                break
            number *= 2
    samples = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - start) / number)
    return statistics.median(samples)


def peak_memory_bytes(fn):
    """Peak Python heap allocation [bytes] during one call of ``fn`` (tracemalloc)."""
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def at_most(name, value, unit, limit, note=""):
    """A row whose target is ``value <= limit``."""
    return Result(name, value, unit, f"<= {limit:g} {unit}", value <= limit, note)


def at_least(name, value, unit, limit, note=""):
    """A row whose target is ``value >= limit``."""
    return Result(name, value, unit, f">= {limit:g} {unit}", value >= limit, note)


# The child reports its own peak from /proc: ru_maxrss of a child also counts the parent's pages it was forked
# from (Linux keeps the pre-exec high-water mark), which after the corpus bench is gigabytes of solver caches.
_CLIMB_CHILD = ("import runpy, sys\n"
                "sys.argv = ['climb'] + sys.argv[1:]\n"
                "try:\n    runpy.run_module('planner.cli', run_name='__main__')\n"
                "except SystemExit as done:\n    code = done.code\n"
                "peak = next(l for l in open('/proc/self/status') if l.startswith('VmHWM:'))\n"
                "print(int(peak.split()[1]), file=sys.stderr)\n"
                "sys.exit(code)\n")


@dataclass(frozen=True)
class ClimbRun:
    """One `climb` child process: its wall time, exit code, output and peak resident memory."""

    seconds: float
    returncode: int
    stdout: str
    stderr: str             # without the peak line the child adds
    peak_mb: float | None   # VmHWM of the child [MB]; None if it died before reporting it

    @property
    def failure(self):
        """The last line of stderr (the error), or the exit code when there is none."""
        lines = self.stderr.strip().splitlines()
        return lines[-1] if lines else f"exit {self.returncode}"


def climb_process(args, cwd):
    """Run ``climb ARGS`` in a fresh Python process in ``cwd`` and time it (start-up and imports included)."""
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", _CLIMB_CHILD, *map(str, args)], cwd=cwd, capture_output=True,
                          text=True)
    seconds = time.perf_counter() - start
    lines = done.stderr.rstrip("\n").split("\n")
    peak = int(lines.pop()) / 1024 if lines and lines[-1].isdigit() else None
    return ClimbRun(seconds, done.returncode, done.stdout, "\n".join(lines), peak)
