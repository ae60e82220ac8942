"""Plan the points of a sweep on a Dask cluster (`dask.distributed`) and store each row as it arrives.

`run_sweep` starts a `LocalCluster` (one single-threaded worker process per usable core, or ``workers``) or
connects to the scheduler at ``scheduler``, submits one task per point still missing from the store, and
collects them with `as_completed`. The client writes every row the moment it arrives (`SweepStore`), so
a worker that dies loses no finished row, and Ctrl-C (KeyboardInterrupt) closes the cluster and leaves
the stored rows and results.parquet readable.

Each worker process plans its points one after the other with `planner.sweeps.point.plan_point`, so the
transcriptions and Ipopt solvers that planner caches per process are built once per structure and worker
and reused by its later points (a solve never starts from another point's solution, so the table does
not depend on which worker planned what). A point whose worker process dies is given to another worker;
after ALLOWED_FAILURES such deaths it is "crashed" (Dask's KilledWorker) and the sweep goes on.

Time budget of a point: ``timeout_s`` is kept at Ipopt's iterates (`plan_point`). Should the point still run
HARD_GRACE_S later (stuck outside Ipopt), a watchdog thread of the worker reports it and ends the worker
process (its nanny starts a new one); the client then cancels the point and records it as "timeout".
"""

import logging
import os
import signal
import threading
import time
from contextlib import contextmanager

import dask
from distributed import Client, LocalCluster, as_completed, get_worker
from distributed.diagnostics.plugin import WorkerPlugin
from distributed.scheduler import KilledWorker

from ..errors import UsageError
from .point import CRASHED, ERROR, TIMEOUT, bad_input_row, empty_row, plan_point
from .store import SweepStore

ALLOWED_FAILURES = 1     # worker deaths a point may cause before it is "crashed": one retry elsewhere
HARD_GRACE_S = 30.0      # [s] past timeout_s, a point still running ends its worker process
TIMEOUT_TOPIC = "climb-sweep-timeout"
CONNECT_TIMEOUT = "10s"  # to reach a --scheduler
EXIT_OVERRUN = 70        # the exit status of a worker process ended by the watchdog


def usable_cores():
    """The cores this process may run on (its CPU affinity), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:          # not on Linux
        return max(1, os.cpu_count() or 1)


def local_cluster(workers=None):
    """A quiet `LocalCluster` on 127.0.0.1: ``workers`` single-threaded worker processes (default: the usable
    cores), no dashboard, a point "crashed" after ALLOWED_FAILURES worker deaths. A worker holds one point at a
    time (worker-saturation 1.0; Dask's default gives a single-threaded worker two), so a point that kills its
    worker takes no other point with it: only the point being planned counts the death. Dask's statistical
    profiler of the running task (a stack sample every 10 ms, for the dashboard) is off: it costs CPU time.

    Ctrl-C in a terminal reaches every process of the foreground group; it is the client's to handle (it
    closes the cluster), so the worker processes ignore SIGINT: from birth (spawned while this process
    ignores it; a spawned Python keeps an ignored SIGINT) and, for workers started later, by `WorkerSetup`.
    """
    with dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES,
                          "distributed.scheduler.worker-saturation": 1.0,
                          "distributed.worker.profile.enabled": False}), _interrupts_ignored():
        return LocalCluster(n_workers=workers or usable_cores(), threads_per_worker=1, processes=True,
                            dashboard_address=None, silence_logs=logging.CRITICAL, host="127.0.0.1",
                            # no dashboard, but the scheduler's HTTP routes (health, metrics) on a free port, not
                            # on 8787, which another cluster may hold (Dask then warns on stderr)
                            scheduler_kwargs={"dashboard_address": ":0"},
                            plugins={WorkerSetup()})


@contextmanager
def _interrupts_ignored():
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


class WorkerSetup(WorkerPlugin):
    """A Dask worker plugin of `local_cluster`: the worker process ignores SIGINT, and imports the planner as it
    starts (about a second), not at its first point."""

    name = "climb-worker-setup"

    def setup(self, worker):
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        import planner.strategy  # noqa: F401


@contextmanager
def dask_client(workers=None, scheduler=None):
    """A `distributed.Client` of the scheduler at ``scheduler``, or of a new `local_cluster`; closed at the end
    (with the local cluster)."""
    cluster = None
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as error:
            raise UsageError(f"--scheduler {scheduler}: cannot connect to a Dask scheduler there ({error}); give "
                             f"the address a dask scheduler prints, e.g. tcp://10.0.0.5:8786") from None
    else:
        cluster = local_cluster(workers)
        client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_point(task, point, axis_keys, *, timeout_s, hard_limit_s, out_dir, keep_plans):
    """What a worker runs for one point: ``task`` (`plan_point` or a stand-in with its signature) under the
    watchdog of the module docstring."""
    worker = get_worker()
    watchdog = threading.Timer(hard_limit_s, _overrun, args=(worker, point.point_id))
    watchdog.daemon = True
    watchdog.start()
    try:
        return task(point, axis_keys, timeout_s=timeout_s, out_dir=out_dir, keep_plans=keep_plans,
                    worker=str(worker.name))
    finally:
        watchdog.cancel()


def _overrun(worker, point_id):
    worker.log_event(TIMEOUT_TOPIC, {"point_id": point_id})
    time.sleep(1.0)             # the event goes out in the worker's next batch (milliseconds)
    os._exit(EXIT_OVERRUN)


def run_sweep(spec, out_dir, *, workers=None, scheduler=None, resume=False, on_row=None, task=plan_point,
              hard_grace_s=HARD_GRACE_S):
    """Plan every point of ``spec`` (a `SweepSpec`) missing from ``out_dir`` (module docstring); the sweep's
    `SweepStore`, its results.parquet written. ``on_row(row, done, total)`` is called after each stored row
    (the progress); ``total`` counts the points to plan in this run."""
    points = spec.points()
    store = SweepStore(out_dir, spec.axis_keys)
    store.open(spec, resume)
    stored = store.stored_ids()
    todo = [point for point in points if point.point_id not in stored]
    progress = _Counter(len(todo), on_row)
    try:
        for point in todo:
            if point.scenario is None:
                progress.add(store, bad_input_row(point, spec.axis_keys))
        valid = [point for point in todo if point.scenario is not None]
        if valid:
            with dask_client(workers, scheduler) as client:
                _collect(client, spec, valid, store, progress, task, hard_grace_s)
    finally:
        store.consolidate(points)
    return store


class _Counter:
    def __init__(self, total, on_row):
        self.total, self.done, self.on_row = total, 0, on_row

    def add(self, store, row):
        store.write_row(row)
        self.done += 1
        if self.on_row is not None:
            self.on_row(row, self.done, self.total)


def _collect(client, spec, points, store, progress, task, hard_grace_s):
    overrun = set()
    futures = {}

    async def on_timeout_event(event):
        _, message = event
        overrun.add(message["point_id"])
        future = next((f for f, p in futures.items() if p.point_id == message["point_id"]), None)
        if future is not None:
            await client.cancel([future], asynchronous=True)

    client.subscribe_topic(TIMEOUT_TOPIC, on_timeout_event)
    out_dir = str(store.directory.resolve())
    for point in points:
        future = client.submit(run_point, task, point, spec.axis_keys, timeout_s=spec.timeout_s,
                               hard_limit_s=spec.timeout_s + hard_grace_s, out_dir=out_dir,
                               keep_plans=spec.keep_plans, key=f"climb-point-{point.point_id}", pure=False)
        futures[future] = point
    try:
        for future in as_completed(list(futures)):
            point = futures[future]
            progress.add(store, _row(future, point, spec, hard_grace_s, overrun))
    except KeyboardInterrupt:
        client.cancel(list(futures))
        raise
    finally:
        client.unsubscribe_topic(TIMEOUT_TOPIC)


def _row(future, point, spec, hard_grace_s, overrun):
    """The row of a finished future; the statuses of a lost worker and of the watchdog are set here."""
    if future.status == "finished":
        return future.result()
    row = empty_row(point, spec.axis_keys, worker="")
    if point.point_id in overrun:
        return {**row, "status": TIMEOUT,
                "message": f"still running {hard_grace_s:g} s past its timeout_s of {spec.timeout_s:g} s (outside "
                           f"Ipopt): its worker process was ended"}
    try:
        future.result()
    except KilledWorker as error:
        return {**row, "status": CRASHED,
                "message": f"its worker process died while planning it, on every retry (a crash or the "
                           f"memory limit): {error}"}
    except Exception as error:      # noqa: BLE001 (the task failed outside plan_point's own handling)
        return {**row, "status": ERROR, "message": f"{type(error).__name__}: {error}"}
    return {**row, "status": ERROR, "message": f"the point ended as {future.status}"}
