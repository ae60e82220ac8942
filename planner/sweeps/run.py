"""Plan the points of a sweep on a Dask cluster (`dask.distributed`) and store each row as it arrives.

`run_sweep` starts a local cluster (`planner.sweeps.cluster`: one single-threaded worker process per usable
core, or ``workers``) or connects to the scheduler at ``scheduler``, and only then writes to the output
directory. It hands out one point per live worker process and collects each as it finishes: the client
writes the row the moment it arrives (`SweepStore`) and releases the point's result, so a worker that dies
loses no stored row and makes Dask recompute nothing stored (a result that dies with its worker before the client
fetched it is computed again, and waited for as a running point). Ctrl-C (KeyboardInterrupt) closes the cluster
and leaves the stored rows and results.parquet readable.

Each worker process plans its points one after the other with `planner.sweeps.point.plan_point` (one at a
time even on a worker of several threads: the planner's caches of transcriptions and Ipopt solvers are per
process), so they are built once per structure and worker and reused by its later points (a solve never
starts from another point's solution, so the table does not depend on which worker planned what).

The rules hold on any scheduler, whatever its own settings, because they are kept here, per task:

- one point per worker: no more points are handed out than there are worker processes, so a point that
  kills its worker takes no other point with it;
- a point whose worker dies is retried once elsewhere, then it is "crashed": each start of a point is
  counted in the scheduler's metadata (``climb-sweep-<run>``), and a start past ALLOWED_FAILURES + 1 returns
  a crashed row at once (a scheduler's own allowed-failures may end it sooner, as Dask's KilledWorker);
- no wait without end: with no worker alive for NO_WORKER_S (a cluster whose workers all died and did not
  come back), the sweep stops with `ClusterError` (exit 1): a point that was running is "crashed", the
  others get no row (``--resume`` plans them);
- the time budget of a point: ``timeout_s`` is kept at Ipopt's iterates (`plan_point`); should the point
  still run HARD_GRACE_S later (stuck outside Ipopt), a watchdog thread of the worker reports it and ends the
  worker process (its nanny starts a new one); the client then cancels the point and records it "timeout".

Connecting is bounded too: CONNECT_TIMEOUT_S of wall clock, whatever listens at the address (Dask's own
timeout does not hold against a server that accepts the connection and never answers, e.g. an HTTP server).
"""

import os
import queue
import threading
import time
import uuid
from collections import deque
from contextlib import contextmanager

import dask
from distributed import Client, get_worker
from distributed.scheduler import KilledWorker
from distributed.utils import sync

from planner.base import interrupts
from planner.base.errors import ClusterError, UsageError
from planner.sweeps.cluster import ALLOWED_FAILURES, HOST, LocalSweepCluster, usable_cores
from planner.sweeps.point import CRASHED, ERROR, TIMEOUT, bad_input_row, empty_row, plan_point
from planner.sweeps.store import SweepStore

HARD_GRACE_S = 30.0      # [s] past timeout_s, a point still running ends its worker process
NO_WORKER_S = 120.0      # [s] with no worker alive this long, the sweep stops (restarts took over 15 s under load)
CONNECT_TIMEOUT_S = 10.0  # [s] to reach a scheduler
TICK_S = 0.5             # [s] how often the client looks at the cluster while no point finishes
TIMEOUT_TOPIC = "climb-sweep-timeout"
EXIT_OVERRUN = 70        # the exit status of a worker process ended by the watchdog
_ONE_POINT = threading.Lock()   # in a worker process: the point being planned (module docstring)


def connect(address, what, timeout_s=None):
    """A `distributed.Client` of the scheduler at ``address`` (``what`` names it in the message), or `UsageError`
    (exit 2) within ``timeout_s`` (default CONNECT_TIMEOUT_S) of wall clock: Client(...) runs in a thread of its
    own, given up on after that."""
    timeout_s = CONNECT_TIMEOUT_S if timeout_s is None else timeout_s
    made, given_up = {}, threading.Event()

    def make():
        try:
            with dask.config.set({"distributed.comm.timeouts.connect": f"{timeout_s}s"}):
                client = Client(address, timeout=f"{timeout_s}s", set_as_default=False)
        except Exception as error:      # noqa: BLE001 (any failure to connect is reported below)
            made["error"] = error
            return
        made["client"] = client
        if given_up.is_set():           # connected too late: nobody will use it
            client.close()

    thread = threading.Thread(target=make, name="climb-connect", daemon=True)
    thread.start()
    thread.join(timeout_s + 1.0)
    if "client" in made:
        return made["client"]
    given_up.set()
    why = made.get("error") or f"no answer within {timeout_s:g} s: is a Dask scheduler listening there?"
    raise UsageError(f"{what}: cannot connect to a Dask scheduler at {address} ({why}); give the address a dask "
                     f"scheduler prints, e.g. tcp://10.0.0.5:8786")


@contextmanager
def dask_client(workers=None, scheduler=None, on_stage=None):
    """A `distributed.Client` of the scheduler at ``scheduler``, or of a new `LocalSweepCluster`; closed at the end
    (with the local cluster). ``on_stage(text)``, if given, is told which of the two is under way."""
    if on_stage is not None:
        on_stage(f"connecting to the Dask scheduler at {scheduler}" if scheduler is not None else
                 f"starting a local Dask cluster of {workers or usable_cores()} worker process(es) on {HOST}")
    if scheduler is not None:
        client = connect(scheduler, f"--scheduler {scheduler}")
        try:
            yield client
        finally:
            client.close()
        return
    with LocalSweepCluster(workers) as cluster:
        client = connect(cluster.scheduler_address, "the local Dask cluster")
        try:
            yield client
        finally:
            client.close()


def run_point(task, point, axis_keys, *, run, timeout_s, hard_limit_s, out_dir, keep_plans):
    """What a worker runs for one point: ``task`` (`plan_point` or a stand-in with its signature), one point at a
    time per process, its starts counted and under the watchdog of the module docstring."""
    worker = get_worker()
    with _ONE_POINT:
        starts = _count_start(worker, [_run_key(run), point.point_id])
        if starts > ALLOWED_FAILURES + 1:
            return crashed_row(point, axis_keys, starts - 1, worker=str(worker.name))
        watchdog = threading.Timer(hard_limit_s, _overrun, args=(worker, point.point_id))
        watchdog.daemon = True
        watchdog.start()
        try:
            return task(point, axis_keys, timeout_s=timeout_s, out_dir=out_dir, keep_plans=keep_plans,
                        worker=str(worker.name))
        finally:
            watchdog.cancel()


def _run_key(run):
    return f"climb-sweep-{run}"


def _count_start(worker, keys):
    """This start of a point, counted in the scheduler's metadata at ``keys``: how many it has had, this one
    included (a point runs on one worker at a time, so the count needs no lock)."""
    starts = sync(worker.loop, worker.scheduler.get_metadata, keys=keys, default=0) + 1
    sync(worker.loop, worker.scheduler.set_metadata, keys=keys, value=starts)
    return starts


def crashed_row(point, axis_keys, deaths, worker="", why=""):
    """The row of a point whose worker process died ``deaths`` times while planning it."""
    return {**empty_row(point, axis_keys, worker=worker), "status": CRASHED,
            "message": f"its worker process died while planning it ({deaths} time(s): a crash, the memory limit or a "
                       f"kill){why}"}


def _overrun(worker, point_id):
    worker.log_event(TIMEOUT_TOPIC, {"point_id": point_id})
    time.sleep(1.0)             # the event goes out in the worker's next batch (milliseconds)
    os._exit(EXIT_OVERRUN)


def run_sweep(spec, out_dir, *, workers=None, scheduler=None, resume=False, on_row=None, on_stage=None,
              task=plan_point, hard_grace_s=HARD_GRACE_S, no_worker_s=NO_WORKER_S):
    """Plan every point of ``spec`` (a `SweepSpec`) missing from ``out_dir`` (module docstring); the sweep's
    `SweepStore`, its results.parquet written. ``on_row(row, done, total)`` is called after each stored row
    (the progress); ``total`` counts the points to plan in this run; ``on_stage(text)`` when the cluster is
    being started or reached. Nothing is written to ``out_dir`` before the cluster is reached (but for a sweep
    whose every point is bad input, which needs no cluster)."""
    points = spec.points()
    store = SweepStore(out_dir, spec.axis_keys)
    store.check(spec, resume)
    stored = store.stored_ids()
    todo = [point for point in points if point.point_id not in stored]
    progress = _Counter(len(todo), on_row)
    valid = [point for point in todo if point.scenario is not None]
    if not valid:
        with _opened(store, spec, points):
            _add_bad_input(store, spec, todo, progress)
        return store
    with dask_client(workers, scheduler, on_stage) as client, _opened(store, spec, points):
        _add_bad_input(store, spec, todo, progress)
        _collect(client, spec, valid, store, progress, task, hard_grace_s, no_worker_s)
    return store


@contextmanager
def _opened(store, spec, points):
    """The store opened for this sweep (its directory, sweep.toml and sweep.json written), and its results.parquet
    written at the end, whatever ends it."""
    store.open(spec)
    try:
        yield store
    finally:
        store.consolidate(points)


def _add_bad_input(store, spec, todo, progress):
    for point in todo:
        if point.scenario is None:
            progress.add(store, bad_input_row(point, spec.axis_keys))


class _Counter:
    def __init__(self, total, on_row):
        self.total, self.done, self.on_row = total, 0, on_row

    def add(self, store, row):
        store.write_row(row)
        self.done += 1
        if self.on_row is not None:
            self.on_row(row, self.done, self.total)


class _Workerless:
    """The watchdog of a cluster without workers: how long none has been alive."""

    def __init__(self, bound_s):
        self.bound_s, self.since = bound_s, None

    def expired(self, workers):
        """Whether no worker has been alive for longer than the bound (``workers`` alive now)."""
        if workers:
            self.since = None
            return False
        self.since = self.since or time.monotonic()
        return time.monotonic() - self.since > self.bound_s


def _collect(client, spec, points, store, progress, task, hard_grace_s, no_worker_s):
    """Hand out ``points``, one per live worker, and store each row as it arrives (module docstring)."""
    run = uuid.uuid4().hex
    waiting, running, by_id, overrun = deque(points), {}, {}, set()
    finished = queue.Queue()        # futures, as they finish (their done-callbacks run in Dask's threads)
    workerless = _Workerless(no_worker_s)

    async def on_timeout_event(event):
        _, message = event
        overrun.add(message["point_id"])
        future = by_id.get(message["point_id"])
        if future is not None:      # before the worker exits, so that Dask does not hand the point out again
            await client.cancel([future], asynchronous=True)

    client.subscribe_topic(TIMEOUT_TOPIC, on_timeout_event)
    out_dir = str(store.directory.resolve())
    try:
        while waiting or running:
            interrupts.check()
            workers = len(client.nthreads())
            while waiting and len(running) < workers:
                point = waiting.popleft()
                future = client.submit(run_point, task, point, spec.axis_keys, run=run, timeout_s=spec.timeout_s,
                                       hard_limit_s=spec.timeout_s + hard_grace_s, out_dir=out_dir,
                                       keep_plans=spec.keep_plans, key=f"climb-point-{run[:8]}-{point.point_id}",
                                       pure=False)
                running[future], by_id[point.point_id] = point, future
                future.add_done_callback(finished.put)
            try:
                future = finished.get(timeout=TICK_S)
            except queue.Empty:
                if workerless.expired(workers):
                    _stop_workerless(client, spec, run, running, waiting, store, progress, no_worker_s)
                continue
            if not future.done():   # its result went with its worker before it was fetched: Dask computes it again
                future.add_done_callback(finished.put)
                continue
            point = running.pop(future)
            del by_id[point.point_id]
            row = _row(future, point, spec, hard_grace_s, overrun)
            future.release()        # its result is stored: Dask keeps and recomputes nothing of it
            progress.add(store, row)
    except KeyboardInterrupt:
        client.cancel(list(running))
        raise
    finally:
        client.unsubscribe_topic(TIMEOUT_TOPIC)
    client.set_metadata(_run_key(run), None)     # the start counts of this run


def _stop_workerless(client, spec, run, running, waiting, store, progress, bound_s):
    """No worker alive for longer than ``bound_s``: every running point that had started is crashed (its worker
    died with it), the others get no row; `ClusterError`."""
    crashed = 0
    for point in running.values():
        starts = client.get_metadata([_run_key(run), point.point_id], default=0)
        if starts:
            progress.add(store, crashed_row(point, spec.axis_keys, starts, why=(
                f"; no worker was alive in the {bound_s:g} s after to retry it")))
            crashed += 1
    client.cancel(list(running))
    unplanned = len(waiting) + len(running) - crashed
    raise ClusterError(f"no Dask worker was alive for {bound_s:g} s (the cluster lost every worker and none came "
                       f"back): {crashed} running point(s) recorded crashed, {unplanned} not planned (no row; run "
                       f"again with --resume once the cluster has workers)")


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
        return crashed_row(point, spec.axis_keys, error.allowed_failures + 1, why=f" ({error})")
    except Exception as error:      # noqa: BLE001 (the task failed outside plan_point's own handling)
        return {**row, "status": ERROR, "message": f"{type(error).__name__}: {error}"}
    return {**row, "status": ERROR, "message": f"the point ended as {future.status}"}
