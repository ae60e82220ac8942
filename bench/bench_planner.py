"""The planner (planner/nlp/solve.py): Ipopt time of the default scenario and of 2-16 swings, the whole
`climb plan` process, peak memory, and the extra cost of strong equilibrium over weak.

Solve times are Ipopt alone (the solver is built once per structure and cached,
as in a re-solve); the process time includes Python start-up, imports, the
build and writing the plan file. Strong and weak equilibrium (``stability.equilibrium``)
are solved alternately in one run, so their ratio does not see the machine's drift;
the whole ``solve()`` time beside Ipopt's includes the strong-mode selection
(`planner.nlp.strong_selection`) and the exact checks between knots.
"""

import statistics
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from bench.harness import Result, at_most, climb_process, peak_memory_bytes
from planner.inputs.scenario import load_scenario
from planner.nlp.solve import solve

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = ROOT / "scenarios" / "zigzag_30.toml"
LONG = ROOT / "scenarios" / "long_zigzag.toml"
SWINGS = (2, 4, 8, 16)
EQUILIBRIA = ("strong", "weak")   # stability.equilibrium; "strong" is the default


def _solve_times(scenario, repeat):
    """(median Ipopt time of re-solves, build time of the first solve, last solution)."""
    build = solve(scenario).build_time_s             # builds and caches the solver (0 if already cached)
    samples = []
    for _ in range(repeat):
        solution = solve(scenario)
        samples.append(solution.solve_time_s)
    return statistics.median(samples), build, solution


def _with_equilibrium(scenario, equilibrium):
    return replace(scenario, stability=replace(scenario.stability, equilibrium=equilibrium))


def _paired_times(scenario, repeat):
    """``{equilibrium: (median Ipopt time, median wall time of solve(), last solution)}``, strong and weak
    solves alternated (each solver built and cached before the first sample)."""
    variants = {name: _with_equilibrium(scenario, name) for name in EQUILIBRIA}
    for variant in variants.values():
        solve(variant)
    samples = {name: ([], []) for name in EQUILIBRIA}
    last = {}
    for _ in range(repeat):
        for name, variant in variants.items():
            start = time.perf_counter()
            last[name] = solve(variant)
            samples[name][1].append(time.perf_counter() - start)
            samples[name][0].append(last[name].solve_time_s)
    return {name: (statistics.median(ipopt), statistics.median(wall), last[name])
            for name, (ipopt, wall) in samples.items()}


def _solution_note(solution):
    rounds, per_iteration = solution.selection_rounds, solution.solve_time_s / max(solution.iterations, 1)
    note = (f"{solution.iterations} iterations, {per_iteration * 1e3:.1f} ms each, "
            f"{rounds} selection round{'s' if rounds != 1 else ''}")
    return note if solution.success else f"{note}; not solved: {solution.return_status}"


def _strong_vs_weak(label, scenario, repeat):
    """Rows of the extra cost of strong equilibrium on ``scenario``: Ipopt and solve() times, their ratios,
    the strong-equilibrium rows among all constraint rows."""
    times = _paired_times(scenario, repeat)
    (strong, strong_wall, s), (weak, weak_wall, w) = times["strong"], times["weak"]
    strong_rows, total = len(s.transcription.structure.strong_modes), len(s.transcription.lbg)
    per_iteration = (strong / max(s.iterations, 1)) / (weak / max(w.iterations, 1))
    return [
        Result(f"{label}, strong equilibrium, Ipopt solve", strong, "s", note=_solution_note(s)),
        Result(f"{label}, weak equilibrium, Ipopt solve", weak, "s", note=_solution_note(w)),
        Result(f"{label}, Ipopt t(strong) / t(weak)", strong / weak, "x",
               note=f"iterations {s.iterations} / {w.iterations}; per iteration {per_iteration:.2f} x; "
                    f"alternated, median of {repeat}"),
        Result(f"{label}, solve() t(strong) / t(weak)", strong_wall / weak_wall, "x",
               note=f"{strong_wall:.3f} s / {weak_wall:.3f} s: schedule, guess, mode selection, exact checks, Ipopt"),
        Result(f"{label}, strong-equilibrium rows", strong_rows, "rows",
               note=f"of {total} constraint rows ({100 * strong_rows / total:.1f} %); weak: "
                    f"{len(w.transcription.structure.strong_modes)} of {len(w.transcription.lbg)}"),
    ]


def _process(repeat=3):
    """Median wall time and peak RSS [MB] of a `climb plan` process on the default scenario."""
    times, peak = [], 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeat):
            done = climb_process(["plan", DEFAULT, "-o", Path(tmp) / "plan.json"], cwd=ROOT)
            if done.returncode != 0:
                return None, done.failure
            times.append(done.seconds)
            peak = max(peak, done.peak_mb)
    return (statistics.median(times), peak), ""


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
    rows += _strong_vs_weak("zigzag_30", load_scenario(DEFAULT), repeat=7)
    rows += _strong_vs_weak("zigzag, 16 swings", load_scenario(LONG, swings=16), repeat=5)
    process, extra = _process()
    if process is None:
        rows.append(Result("whole `climb plan` process (default)", float("nan"), "s", "<= 3 s", False, extra))
    else:
        rows.append(at_most("whole `climb plan` process (default)", process[0], "s", 3.0, "median of 3"))
        rows.append(Result("peak RSS of `climb plan` (default)", process[1], "MB", note="VmHWM of the child process (/proc)"))
    scenario = load_scenario(DEFAULT)
    rows.append(Result("peak Python heap of a default solve", peak_memory_bytes(lambda: solve(scenario)) / 2**20,
                       "MB", note="tracemalloc, cached solver; CasADi/Ipopt C++ memory not included"))
    return rows
