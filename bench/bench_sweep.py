"""Sweeps on Dask (`climb sweep`, planner/sweeps): points per second on one and two local workers, and the
cost of Dask per point against planning the same points in one process (`planner.batch.plan_many`).

COUNT base masses of zigzag_30 (9.5 to 11 kg), one problem structure, so every worker builds its solver
once and reuses it. The LocalCluster is started first and timed apart (its workers import climb as they
start); each sweep is then timed whole, to its results.parquet. The in-process run plans the same
`Scenario` objects one after the other, its solver built once. Per-point overhead: (t(1 worker) -
t(in process)) / COUNT. The sweep on 2 workers is compared with batch mode on one core (issue 29's target:
1.5x). On a machine shared with other work the wall-clock ratios say little, so the CPU time of each worker
is measured too: the busier worker's is the sweep's wall time when every worker has a core to itself.
Sweeps are single samples (each takes seconds). The tables of one and two workers must be equal but for
where and how fast, and their costs those of the in-process run to the last bits (Dask's workers run BLAS
on one thread, this process may use more).
"""

import os
import resource
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from distributed import Client

from bench.harness import Result, at_least, at_most
from planner.batch import plan_many
from planner.sweeps.cluster import LocalSweepCluster
from planner.sweeps.run import run_sweep
from planner.sweeps.spec import load_sweep

ROOT = Path(__file__).resolve().parent.parent
COUNT = 16
SWEEP = f'''base = "{ROOT / "scenarios" / "zigzag_30.toml"}"
[[axes]]
key = "robot.base_mass"
range = [9.5, 11.0, {COUNT}]
'''
MACHINE_COLUMNS = ["wall_s", "worker", "build_time_s"]


def _cpu_seconds():
    """This process's CPU time [s] (run on each worker)."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _timed_sweep(spec, directory, workers):
    """(start of the cluster [s], the sweep on it [s], the largest CPU time of a worker in it [s], its table)."""
    start = time.perf_counter()
    with LocalSweepCluster(workers) as cluster, Client(cluster.scheduler_address) as client:
        started, before = time.perf_counter(), client.run(_cpu_seconds)
        store = run_sweep(spec, directory, scheduler=cluster.scheduler_address)
        swept, after = time.perf_counter(), client.run(_cpu_seconds)
    cpu = max(after[worker] - before[worker] for worker in after)
    return started - start, swept - started, cpu, store.read_table()


def run() -> list[Result]:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "sweep.toml").write_text(SWEEP)
        spec = load_sweep(tmp / "sweep.toml")
        start, cpu_before = time.perf_counter(), _cpu_seconds()
        named = [replace(point.scenario, name=f"point_{point.index}") for point in spec.points()]   # one stem each
        alone = plan_many(named, keep_plans=False)
        in_process, cpu_in_process = time.perf_counter() - start, _cpu_seconds() - cpu_before
        start_one, one, cpu_one, table_one = _timed_sweep(spec, tmp / "one", 1)
        start_two, two, cpu_two, table_two = _timed_sweep(spec, tmp / "two", 2)
    planned = sum(status in ("optimal", "feasible") for status in table_two.column("status").to_pylist())
    differ = sum(a != b for a, b in zip(table_one.drop_columns(MACHINE_COLUMNS).to_pylist(),
                                        table_two.drop_columns(MACHINE_COLUMNS).to_pylist()))
    gaps = [abs(a.cost - b) / abs(a.cost) for a, b in zip(alone, table_one.column("cost").to_pylist())]
    return [
        Result("start of a LocalCluster of 1 / 2 workers", start_one, "s", note=f"2 workers: {start_two:.1f} s"),
        Result(f"sweep of {COUNT} points on 1 local worker", COUNT / one, "points/s", note=f"{one:.1f} s"),
        Result(f"sweep of {COUNT} points on 2 local workers", COUNT / two, "points/s",
               note=f"{two:.1f} s; {planned} of {COUNT} planned"),
        at_least("sweep speed-up: t(1 worker) / t(2 workers)", one / two, "x", 1.4,
                 f"2 cores, shared with the scheduler, the client and whatever else runs (load average "
                 f"{os.getloadavg()[0]:.1f} at the end)"),
        Result("speed-up on free cores: CPU(1 worker) / the largest CPU of a worker of 2", cpu_one / cpu_two, "x",
               note=f"CPU time {cpu_one:.1f} s on 1 worker, {cpu_two:.1f} s on the busier of 2: what the wall "
                    f"ratio is when each worker has a core of its own"),
        Result(f"the same {COUNT} points in one process (plan_many)", COUNT / in_process, "points/s",
               note=f"{in_process:.1f} s, CPU time {cpu_in_process:.1f} s"),
        at_least("sweep on 2 workers against batch mode on one core: points/s ratio", in_process / two, "x", 1.5,
                 f"the same {COUNT} points, this run; load average {os.getloadavg()[0]:.1f}"),
        Result("the same on free cores: CPU of batch mode / the largest CPU of a worker of 2", cpu_in_process / cpu_two,
               "x", note="what the ratio above is when each worker has a core of its own: the sweep's extra CPU per "
                         "point (each worker builds its own solvers, Dask's messages) is what keeps it below 2"),
        at_most("Dask overhead per point: (t(1 worker) - t(in process)) / points", (one - in_process) / COUNT, "s",
                0.25, "task transfer, a Parquet part per row, BLAS on one thread; the cluster's start excluded"),
        at_most("rows that differ between 1 and 2 workers", differ, "rows", 0,
                "all columns but wall_s, worker and build_time_s"),
        at_most("largest relative cost difference to plan_many", max(gaps), "", 1e-12, "rounding only"),
    ]
