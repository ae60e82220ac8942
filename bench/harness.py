"""Timing helpers for benchmarks: medians of repeated runs, never single samples, and timed `climb` processes.

Machines are shared and noisy, so every number is the median of ``repeat`` runs,
each timing ``number`` calls; ratios are taken between numbers of one run.
`climb_process` runs a whole `climb` command in a fresh interpreter and reports its wall and CPU time and its
peak RSS (`python_process`). CPU time is the figure to compare on a shared machine: another process's load
stretches the wall time of a single-threaded child, not its CPU time.
"""

import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from dataclasses import dataclass
from pathlib import Path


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


# Peak RSS is reported by the child itself (VmHWM of /proc/self/status, at exit): the kernel's ru_maxrss of a
# child, from os.wait4 as from RUSAGE_CHILDREN, also counts the high-water mark of the process it was forked from,
# kept at exec (a 13 MB child of an 800 MB parent reports 800 MB), and after the corpus bench this parent holds
# gigabytes of solver caches. VmHWM belongs to the memory the child has after exec: its own pages only.
PEAK_FILE = "BENCH_PEAK_FILE"   # environment variable: where the child writes its VmHWM [kB]
_MEASURED_CHILD = """\
import atexit, os, runpy, sys

def report_peak():
    with open('/proc/self/status') as status:
        peak = next(line.split()[1] for line in status if line.startswith('VmHWM:'))
    with open(os.environ['BENCH_PEAK_FILE'], 'w') as out:
        out.write(peak)

atexit.register(report_peak)   # the first registered runs last, after the module's own exit handlers
module, sys.argv = sys.argv[1], sys.argv[1:]
runpy.run_module(module, run_name='__main__')
"""


@dataclass(frozen=True)
class ChildRun:
    """One Python child process: its wall time, exit code, output and peak resident memory."""

    seconds: float
    returncode: int
    stdout: str
    stderr: str
    peak_mb: float | None   # VmHWM of the child [MB]; None if it died before reporting it
    cpu_seconds: float = float("nan")   # user + system CPU time of the child and its own children [s]

    @property
    def failure(self):
        """The last line of stderr (the error), or the exit code when there is none."""
        lines = self.stderr.strip().splitlines()
        return lines[-1] if lines else f"exit {self.returncode}"


def python_process(module, args, cwd):
    """Run ``python -m MODULE ARGS`` in a fresh interpreter in ``cwd``; time it (start-up and imports included)
    and measure its peak RSS."""
    with tempfile.TemporaryDirectory(prefix="bench-peak-") as tmp:
        peak_file = Path(tmp) / "peak_kb"
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        done = subprocess.run([sys.executable, "-c", _MEASURED_CHILD, module, *map(str, args)], cwd=cwd,
                              capture_output=True, text=True, env={**os.environ, PEAK_FILE: str(peak_file)})
        seconds = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        peak = int(peak_file.read_text()) / 1024 if peak_file.exists() else None
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return ChildRun(seconds, done.returncode, done.stdout, done.stderr, peak, cpu)


def climb_process(args, cwd):
    """Run ``climb ARGS`` in a fresh Python process in ``cwd`` (`python_process`)."""
    return python_process("planner.cli", args, cwd)


def cpu_description(cpuinfo=None):
    """The CPU for the report: model name and number of logical CPUs (from /proc/cpuinfo's text ``cpuinfo``,
    read when None), and how many this process may use."""
    if cpuinfo is None:
        try:
            cpuinfo = Path("/proc/cpuinfo").read_text()
        except OSError:
            cpuinfo = ""
    fields = [line.partition(":") for line in cpuinfo.splitlines()]
    names = [value.strip() for key, _, value in fields if key.strip() == "model name"]
    logical = sum(key.strip() == "processor" for key, _, _ in fields) or os.cpu_count()
    name = names[0] if names else (platform.processor() or "unknown CPU")
    return f"{name}, {logical} logical CPUs ({len(os.sched_getaffinity(0))} usable by this process)"
