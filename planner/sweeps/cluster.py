"""The local Dask cluster of `climb sweep`: a scheduler and single-threaded worker processes on 127.0.0.1, run by
a process of its own session (``python -m planner.sweeps.cluster N``, `LocalSweepCluster`).

Ctrl-C in a terminal reaches every process of the foreground process group. Worker processes spawned by
climb itself were in it: to spare them the KeyboardInterrupt, climb ignored SIGINT while it started them
(a spawned Python keeps an ignored SIGINT), and a Ctrl-C in those seconds was lost. Here the cluster's
processes run in a session of their own (``start_new_session``): no terminal signal reaches them, climb keeps
Ctrl-C and SIGTERM as always (`planner.base.interrupts`) and closes the cluster itself. The cluster process prints
its scheduler's address, then closes the cluster and exits when its stdin reaches end of file: when climb
closes it, and also when climb dies any other way (even by SIGKILL), so no cluster outlives its sweep (its
worker processes end with it, as Dask's do when their parent goes).

Its settings, for that process alone: workers of one thread; a point "crashed" once ALLOWED_FAILURES deaths
of its worker make Dask give up (`planner.sweeps.run` enforces the same rule on any scheduler); a worker holds
one task at a time (worker-saturation 1.0); no statistical profiler (a stack sample every 10 ms, for the
dashboard; it costs CPU time); every address on 127.0.0.1, the scheduler's HTTP routes (health, metrics)
included (on a free port; Dask's "0.0.0.0" default listened on every interface); and a nanny waits
LOST_WORKER_TIMEOUT for its restarted worker (Dask's 15 s closed the nanny of a worker that restarted more
slowly on a loaded machine, and the cluster ended with no worker).
"""

import logging
import os
import queue
import subprocess
import sys
import threading

import dask
from distributed import LocalCluster
from distributed.diagnostics.plugin import WorkerPlugin

from planner.base.errors import ClusterError

ALLOWED_FAILURES = 1          # worker deaths a point may cause before it is "crashed": one retry elsewhere
HOST = "127.0.0.1"
LOST_WORKER_TIMEOUT = "1h"    # a nanny's wait for its restarted worker; climb's own bound is run.NO_WORKER_S
START_TIMEOUT_S = 120.0       # [s] for the cluster to start (its workers import climb), on a loaded machine
CLOSE_TIMEOUT_S = 30.0        # [s] for it to close before its process is killed


def usable_cores():
    """The cores this process may run on (its CPU affinity), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:          # not on Linux
        return max(1, os.cpu_count() or 1)


class LocalSweepCluster:
    """A local cluster of ``workers`` worker processes (default: the usable cores) in a process of its own session
    (module docstring): ``scheduler_address``, ``pid`` (of that process), `close` (also on leaving a ``with``)."""

    def __init__(self, workers=None, start_timeout_s=START_TIMEOUT_S):
        self.workers = workers or usable_cores()
        # this process's import path, as a spawned process gets it: the cluster unpickles what this process can
        environment = {**os.environ, "PYTHONPATH": os.pathsep.join(path for path in sys.path if path)}
        self.process = subprocess.Popen([sys.executable, "-m", __name__, str(self.workers)], stdin=subprocess.PIPE,
                                        stdout=subprocess.PIPE, text=True, start_new_session=True, env=environment)
        self.pid = self.process.pid
        try:
            self.scheduler_address = self._address(start_timeout_s)
        except BaseException:       # Ctrl-C while it starts: no clean close to wait for, its workers end with it
            self.close(timeout_s=1.0)
            raise

    def _address(self, timeout_s):
        """The first line the cluster process prints, its scheduler's address (`ClusterError` when it does not)."""
        line = queue.Queue()
        threading.Thread(target=lambda: line.put(self.process.stdout.readline()), daemon=True).start()
        try:
            address = line.get(timeout=timeout_s).strip()
        except queue.Empty:
            raise ClusterError(f"the local Dask cluster did not start within {timeout_s:g} s; try fewer --workers, "
                              f"or plan on a cluster of your own with --scheduler") from None
        if not address:
            raise ClusterError(f"the local Dask cluster failed to start (its process ended with status "
                              f"{self.process.wait()}; Dask's message is above)")
        return address

    def close(self, timeout_s=CLOSE_TIMEOUT_S):
        """Close the cluster: end of file on its stdin, then, past ``timeout_s``, SIGKILL to its process."""
        try:
            self.process.stdin.close()
        except BrokenPipeError:     # it ended already
            pass
        try:
            self.process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.process.kill()     # ours, by its id; its workers end with it
            self.process.wait()
        self.process.stdout.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class WorkerSetup(WorkerPlugin):
    """A worker plugin of the local cluster: the worker imports the planner as it starts (about a second), not at
    its first point."""

    name = "climb-worker-setup"

    def setup(self, worker):
        import planner.strategy.attempts  # noqa: F401


def serve(workers):
    """The cluster process: start the cluster, print its scheduler's address, close it at end of file on stdin."""
    dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES,
                     "distributed.scheduler.worker-saturation": 1.0,
                     "distributed.worker.profile.enabled": False,
                     "distributed.deploy.lost-worker-timeout": LOST_WORKER_TIMEOUT})
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.CRITICAL, host=HOST, scheduler_kwargs={"dashboard_address": f"{HOST}:0"},
                           plugins={WorkerSetup()})
    try:
        print(cluster.scheduler_address, flush=True)
        sys.stdin.read()
    finally:
        cluster.close()


if __name__ == "__main__":
    serve(int(sys.argv[1]))
