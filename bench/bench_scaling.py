"""How `climb plan` grows with the length of the climb: N = 1 ... 256 swings (issue 12).

Each length is planned by a fresh `climb plan bench/long_climb.toml --steps N` process
(`bench.harness.climb_process`): its wall time (start-up, selection, build, Ipopt,
verification, timing, writing), the build and Ipopt times and iterations it stores in
the plan file, and its peak resident memory (VmHWM). The solve ratio t(64) / t(2) says
whether Ipopt stays near-linear in the length; times are one run each (a long climb is
minutes of CPU), ratios come from the same run.
"""

import json
import tempfile
from pathlib import Path

from bench.harness import Result, at_most, climb_process

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = ROOT / "bench" / "long_climb.toml"
LENGTHS = (1, 2, 4, 8, 16, 32, 64, 128, 256)
TARGETS = {16: ("build", 0.15), 64: ("whole", 2.5), 256: ("whole", 8.0)}   # [s], issue 12
PEAK_TARGET = (256, 400.0)                                                    # [MB] at 256 swings


def _plan(swings, directory):
    """(ClimbRun, solver record of the plan file or None)."""
    output = Path(directory) / f"plan_{swings}.json"
    run = climb_process(["plan", SCENARIO, "--steps", swings, "-o", output], cwd=ROOT)
    if run.returncode != 0 or not output.exists():
        return run, None
    return run, json.loads(output.read_text())["solver"]


def run() -> list[Result]:
    rows, solves = [], {}
    with tempfile.TemporaryDirectory() as directory:
        for swings in LENGTHS:
            process, solver = _plan(swings, directory)
            if solver is None:
                rows.append(Result(f"{swings} swings: whole `climb plan`", float("nan"), "s", "", False,
                                   f"failed: {process.failure}"))
                continue
            solves[swings] = solver["solve_time_s"]
            note = (f"build {solver['build_time_s']:.3f} s, Ipopt {solver['solve_time_s']:.3f} s, "
                    f"{solver['iterations']} iterations, {solver['selection_rounds']} selection rounds, "
                    f"peak RSS {process.peak_mb:.0f} MB")
            kind, limit = TARGETS.get(swings, (None, None))
            whole = f"{swings} swings: whole `climb plan`"
            rows.append(at_most(whole, process.seconds, "s", limit, note) if kind == "whole"
                        else Result(whole, process.seconds, "s", note=note))
            if kind == "build":
                rows.append(at_most(f"{swings} swings: solver build", solver["build_time_s"], "s", limit,
                                    "transcription and Ipopt solver, every selection round"))
            if swings == PEAK_TARGET[0]:
                rows.append(at_most(f"{swings} swings: peak RSS of `climb plan`", process.peak_mb, "MB",
                                    PEAK_TARGET[1], "VmHWM of the child process"))
    if 2 in solves and 64 in solves:
        rows.append(at_most("Ipopt t(64 swings) / t(2 swings)", solves[64] / solves[2], "x", 40.0,
                            "near-linear growth of the solve"))
    return rows
