"""How `climb plan` grows with the length of the climb: N = 1 ... 256 swings (issues 12 and 24).

Each length is planned by a fresh `climb plan bench/long_climb.toml --steps N` process
(`bench.harness.climb_process`): its wall and CPU time (start-up, selection, build, Ipopt, verification,
timing, writing), the build and Ipopt times and the iterations it stores in the plan file, and its peak
resident memory (VmHWM). The default scenario's process is timed in the same run (median of DEFAULT_RUNS),
so that the 256-swing process can be compared with it. Times are one run per length (a long climb is a
minute of CPU); ratios come from the same run. CPU times are the ones to compare on a shared machine.
"""

import json
import statistics
import tempfile
from pathlib import Path

from bench.harness import Result, at_most, climb_process

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = ROOT / "bench" / "long_climb.toml"
DEFAULT = ROOT / "scenarios" / "zigzag_30.toml"
LENGTHS = (1, 2, 4, 8, 16, 32, 64, 128, 256)
DEFAULT_RUNS = 5
ITERATIONS = 40            # Ipopt iterations at most, every length from 2 swings (issue 24)
WHOLE_CPU = (16, 2.5)      # [s] CPU of the whole 16-swing process
OUTSIDE = (64, 0.10)       # share of the 64-swing process outside the build and Ipopt
LONGEST = (256, 20.0)      # the 256-swing process against the default one (CPU)
PEAK = (256, 400.0)        # [MB] peak RSS at 256 swings


def _plan(args, directory, name):
    """(ClimbRun, solver record of the plan file or None)."""
    output = Path(directory) / f"{name}.json"
    run = climb_process(["plan", *args, "-o", output], cwd=ROOT)
    if run.returncode != 0 or not output.exists():
        return run, None
    return run, json.loads(output.read_text())["solver"]


def run() -> list[Result]:
    rows, solves, processes = [], {}, {}
    with tempfile.TemporaryDirectory() as directory:
        default = [_plan([DEFAULT], directory, f"default_{i}")[0] for i in range(DEFAULT_RUNS)]
        default_cpu = statistics.median(r.cpu_seconds for r in default)
        rows.append(Result("default `climb plan` process, CPU", default_cpu, "s",
                           note=f"median of {DEFAULT_RUNS}; wall {statistics.median(r.seconds for r in default):.3f} s"))
        for swings in LENGTHS:
            process, solver = _plan([SCENARIO, "--steps", swings], directory, f"plan_{swings}")
            if solver is None:
                rows.append(Result(f"{swings} swings: whole `climb plan`", float("nan"), "s", "", False,
                                   f"failed: {process.failure}"))
                continue
            solves[swings], processes[swings] = solver, process
            outside = process.seconds - solver["build_time_s"] - solver["solve_time_s"]
            note = (f"CPU {process.cpu_seconds:.3f} s; build {solver['build_time_s']:.3f} s, Ipopt "
                    f"{solver['solve_time_s']:.3f} s, outside both {outside:.3f} s; {solver['selection_rounds']} "
                    f"selection rounds; peak RSS {process.peak_mb:.0f} MB")
            rows.append(Result(f"{swings} swings: whole `climb plan`", process.seconds, "s", note=note))
            iterations = f"{swings} swings: Ipopt iterations"
            rows.append(at_most(iterations, solver["iterations"], "iterations", ITERATIONS) if swings >= 2
                        else Result(iterations, solver["iterations"], "iterations"))
    if WHOLE_CPU[0] in processes:
        rows.append(at_most(f"{WHOLE_CPU[0]} swings: whole process, CPU", processes[WHOLE_CPU[0]].cpu_seconds, "s",
                            WHOLE_CPU[1]))
    if OUTSIDE[0] in processes:
        process, solver = processes[OUTSIDE[0]], solves[OUTSIDE[0]]
        share = 1.0 - (solver["build_time_s"] + solver["solve_time_s"]) / process.seconds
        rows.append(at_most(f"{OUTSIDE[0]} swings: share of the process outside build and Ipopt", share, "-",
                            OUTSIDE[1], "start-up, guess, selection, exact checks, plan, verification, timing, write"))
    if LONGEST[0] in processes:
        process = processes[LONGEST[0]]
        rows.append(at_most(f"{LONGEST[0]} swings: whole process / default process (CPU)",
                            process.cpu_seconds / default_cpu, "x", LONGEST[1]))
        rows.append(at_most(f"{PEAK[0]} swings: peak RSS of `climb plan`", process.peak_mb, "MB", PEAK[1],
                            "VmHWM of the child process"))
    if 2 in solves and 64 in solves:
        rows.append(at_most("Ipopt t(64 swings) / t(2 swings)", solves[64]["solve_time_s"] / solves[2]["solve_time_s"],
                            "x", 40.0, "near-linear growth of the solve"))
    return rows
