"""Batch planning (`climb plan A.toml B.toml ... -o DIR`, planner/batch.py) against one process per scenario.

Twenty variants of the default scenario (zigzag_30) that differ only in the base mass, 9.5 to 11.4 kg, so
they share the problem structure and the batch builds its solvers once. Both ways run in the same bench
run, the separate processes first: the ratio of their total wall times is the speed-up. The per-scenario
medians are the wall times of the batch's summary table (reading, planning and writing one scenario) and
of the separate processes (start-up and imports included). The costs of both ways must be equal: a batch
only saves time.

A second batch of twenty varies the friction (0.50 to 0.69) and the masses too. These change the
strong-equilibrium rows, so many scenarios have a structure of their own, and `planner.nlp.solve` keeps every
solver it built: its peak RSS shows what the cache costs.
"""

import json
import statistics
import tempfile
from pathlib import Path

from bench.harness import Result, at_least, at_most, climb_process

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = ROOT / "scenarios" / "zigzag_30.toml"
COUNT = 20
BUILT = 0.05   # [s] a plan whose solver.build_time_s is above this built a solver


def shared_structure(i):
    """The replacements of variant ``i`` of zigzag_30 that keeps its structure: the base mass."""
    return {"base_mass = 10.0": f"base_mass = {9.5 + 0.1 * i:.1f}"}


def own_structures(i):
    """The replacements of variant ``i`` with other friction and masses (other structures for many)."""
    return {"mu = 0.5": f"mu = {0.5 + 0.01 * i:.2f}", "base_mass = 10.0": f"base_mass = {10 + 0.25 * (i % 4)}",
            "pad_mass = 1.0": f"pad_mass = {1 + 0.05 * (i % 3):.2f}"}


def variants(directory, replacements):
    """Write COUNT variants of zigzag_30 into ``directory`` (``replacements(i)``: {old: new}); their paths."""
    directory.mkdir(parents=True)
    text, paths = DEFAULT.read_text(), []
    for i in range(COUNT):
        variant = text
        for old, new in replacements(i).items():
            assert old in variant, old
            variant = variant.replace(old, new)
        paths.append(directory / f"zigzag_30_v{i:02d}.toml")
        paths[-1].write_text(variant)
    return paths


def _plans(directory, paths):
    return [json.loads((directory / f"{p.stem}.plan.json").read_text()) for p in paths]


def _table_times(stdout):
    """The wall time [s] of every scenario row of a batch's summary table."""
    return [float(row.split()[-1]) for row in stdout.strip().splitlines()[1:1 + COUNT]]


def _builds(plans):
    return sum(plan["solver"]["build_time_s"] > BUILT for plan in plans)


def run() -> list[Result]:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        paths = variants(tmp / "shared", shared_structure)
        (tmp / "alone").mkdir()
        alone = [climb_process(["plan", p, "-o", tmp / "alone" / f"{p.stem}.plan.json"], cwd=ROOT) for p in paths]
        batch = climb_process(["plan", *paths, "-o", tmp / "batch"], cwd=ROOT)
        mixed_paths = variants(tmp / "own", own_structures)
        mixed = climb_process(["plan", *mixed_paths, "-o", tmp / "mixed"], cwd=ROOT)
        failed = [done.failure for done in alone + [batch, mixed] if done.returncode != 0]
        if failed:
            return [Result("batch of 20 vs 20 processes", float("nan"), "x", ">= 5 x", False, failed[0])]
        separate, single_peak = sum(d.seconds for d in alone), max(d.peak_mb for d in alone)
        batched, mixed_plans = _plans(tmp / "batch", paths), _plans(tmp / "mixed", mixed_paths)
        differ = sum(a["cost"] != b["cost"] for a, b in zip(_plans(tmp / "alone", paths), batched))
        return [
            Result(f"{COUNT} separate `climb plan` processes", separate, "s",
                   note=f"median {statistics.median(d.seconds for d in alone):.2f} s per process"),
            Result(f"one `climb plan` of {COUNT} scenarios (batch)", batch.seconds, "s",
                   note=f"median {statistics.median(_table_times(batch.stdout)):.2f} s per scenario (summary "
                        f"table); solvers built for {_builds(batched)} of {COUNT} scenarios"),
            at_least("batch speed-up: t(separate) / t(batch)", separate / batch.seconds, "x", 5.0,
                     f"{COUNT} base-mass variants of zigzag_30 sharing one structure; separate processes first"),
            at_most("batch plans whose cost differs from the single run", differ, "plans", 0,
                    "a batch only saves time"),
            Result("peak RSS of the batch process", batch.peak_mb, "MB",
                   note=f"a single `climb plan`: {single_peak:.0f} MB (VmHWM); growth over {COUNT} scenarios "
                        f"{batch.peak_mb - single_peak:.0f} MB"),
            Result(f"peak RSS of a batch of {COUNT} with other structures", mixed.peak_mb, "MB",
                   note=f"friction and masses varied: solvers built for {_builds(mixed_plans)} of {COUNT} "
                        f"scenarios, every one kept by planner.nlp.solve; {mixed.seconds:.1f} s, median "
                        f"{statistics.median(_table_times(mixed.stdout)):.2f} s per scenario"),
        ]
