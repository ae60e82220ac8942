"""The planner (planner/solve.py): Ipopt time of the default scenario and of 2-16 swings, the whole
`climb plan` process, peak memory.

Solve times are Ipopt alone (the solver is built once per structure and cached,
as in a re-solve); the process time includes Python start-up, imports, the
build and writing the plan file.
"""

import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench.harness import Result, at_most, peak_memory_bytes
from planner.scenario import load_scenario
from planner.solve import solve

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = ROOT / "scenarios" / "zigzag_30.toml"
LONG = ROOT / "scenarios" / "long_zigzag.toml"
SWINGS = (2, 4, 8, 16)


def _solve_times(scenario, repeat):
    """(median Ipopt time of re-solves, build time of the first solve, last solution)."""
    build = solve(scenario).build_time_s             # builds and caches the solver (0 if already cached)
    samples = []
    for _ in range(repeat):
        solution = solve(scenario)
        samples.append(solution.solve_time_s)
    return statistics.median(samples), build, solution


def _process(repeat=3):
    """Median wall time and peak RSS of `python -m planner.cli plan` on the default scenario."""
    times, peak = [], 0
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeat):
            start = time.perf_counter()
            done = subprocess.run([sys.executable, "-m", "planner.cli", "plan", str(DEFAULT), "-o",
                                   str(Path(tmp) / "plan.json")], cwd=ROOT, capture_output=True, text=True)
            times.append(time.perf_counter() - start)
            if done.returncode != 0:
                return None, done.stderr.strip().splitlines()[-1] if done.stderr else f"exit {done.returncode}"
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return (statistics.median(times), peak / 1024), ""


def run() -> list[Result]:
    rows = []
    default, build, solution = _solve_times(load_scenario(DEFAULT), repeat=7)
    rows.append(at_most("default scenario (zigzag_30) Ipopt solve", default, "s", 0.3,
                        f"{solution.iterations} iterations, {len(solution.transcription.knots)} knots, "
                        f"first build {build:.2f} s"))
    times = {}
    for swings in SWINGS:
        times[swings], build, solution = _solve_times(load_scenario(LONG, swings=swings), repeat=5)
        note = (f"{solution.iterations} iterations, {len(solution.transcription.knots)} knots, "
                f"first build {build:.2f} s")
        if swings == 16:
            rows.append(at_most(f"zigzag, {swings} swings, Ipopt solve", times[swings], "s", 1.5, note))
        else:
            rows.append(Result(f"zigzag, {swings} swings, Ipopt solve", times[swings], "s", note=note))
    rows.append(at_most("t(16 swings) / t(2 swings)", times[16] / times[2], "x", 12.0, "near-linear growth"))
    process, extra = _process()
    if process is None:
        rows.append(Result("whole `climb plan` process (default)", float("nan"), "s", "<= 3 s", False, extra))
    else:
        rows.append(at_most("whole `climb plan` process (default)", process[0], "s", 3.0, "median of 3"))
        rows.append(Result("peak RSS of `climb plan` (default)", process[1], "MB", note="ru_maxrss of the child"))
    scenario = load_scenario(DEFAULT)
    rows.append(Result("peak Python heap of a default solve", peak_memory_bytes(lambda: solve(scenario)) / 2**20,
                       "MB", note="tracemalloc, cached solver; CasADi/Ipopt C++ memory not included"))
    return rows
