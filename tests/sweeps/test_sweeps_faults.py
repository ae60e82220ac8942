"""Sweeps that cannot hang and keep their rules on any cluster (planner.sweeps.run, planner.sweeps.cluster), each
fault reproduced with real processes: `dask scheduler` and `dask worker` started outside climb with Dask's
defaults (a point retried until 3 worker deaths, two tasks held per single-thread worker), worker processes
killed by PID with SIGKILL, an HTTP server given as --scheduler, and Ctrl-C or SIGTERM to a real `climb sweep`
at several instants. The stand-in tasks take plan_point's place where the test is about the machinery; the
workers import them from this module (its directory is on their PYTHONPATH)."""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import dask
import psutil
import pyarrow.parquet as pq
import pytest

from distributed import Client, get_worker
from tests.interrupting import Child
from planner.base.errors import ClusterError
from planner.cli import main
from planner.sweeps import run
from planner.sweeps.cluster import HOST
from planner.sweeps.point import empty_row
from planner.sweeps.run import run_sweep
from planner.sweeps.spec import load_sweep
from tests.sweeps.test_sweeps_spec import BASE, sweep_file

DASK = Path(sys.executable).with_name("dask")
IMPORTABLE = {**os.environ, "PYTHONPATH": os.pathsep.join(path for path in sys.path if path)}   # this module too
HOLDING = ("waiting", "ready", "constrained", "executing", "long-running")   # a worker's tasks it holds to run


def masses(count):
    return f'''base = "{BASE}"
[[axes]]
key = "robot.base_mass"
range = [9.0, 11.0, {count}]
'''


def _ended(process, within_s=20.0):
    process.terminate()
    try:
        process.wait(timeout=within_s)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


class ExternalCluster:
    """A `dask scheduler` and ``workers`` `dask worker` processes of one thread on 127.0.0.1, as a user starts them:
    Dask's default settings (``nanny``: each worker restarted by its nanny when it dies)."""

    def __init__(self, directory, workers=2, nanny=True):
        file = directory / "scheduler.json"
        self.processes = [subprocess.Popen([DASK, "scheduler", "--host", HOST, "--port", "0", "--no-dashboard",
                                            "--scheduler-file", file], env=IMPORTABLE, stderr=subprocess.DEVNULL)]
        deadline = time.monotonic() + 60
        while not file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        self.address = json.loads(file.read_text())["address"]
        for i in range(workers):
            self.processes.append(subprocess.Popen(
                [DASK, "worker", self.address, "--nthreads", "1", "--no-dashboard", "--host", HOST, "--name", f"w{i}",
                 "--nanny" if nanny else "--no-nanny"], env=IMPORTABLE, stderr=subprocess.DEVNULL))
        self.client = Client(self.address, timeout="30s", set_as_default=False)
        self.client.wait_for_workers(workers, timeout=120)

    def worker_pids(self):
        """{worker address: the PID of its worker process}."""
        return self.client.run(os.getpid)

    def close(self):
        self.client.close()
        for process in reversed(self.processes):
            _ended(process)


@pytest.fixture(scope="module")
def external(tmp_path_factory):
    cluster = ExternalCluster(tmp_path_factory.mktemp("dask"))
    try:
        yield cluster
    finally:
        cluster.close()


def _started(options, point):
    """Leave a marker per start of ``point`` (counted over workers and restarts): calls/<id>.<pid>.<time>."""
    marker = os.path.join(options["out_dir"], "calls", f"{point.point_id}.{os.getpid()}.{time.monotonic_ns()}")
    os.makedirs(os.path.dirname(marker), exist_ok=True)
    open(marker, "w").close()


def starts(directory, point_id):
    calls = directory / "calls"
    return sum(name.startswith(f"{point_id}.") for name in os.listdir(calls)) if calls.is_dir() else 0


def slow_plan(point, axis_keys, **options):
    """A stand-in task of 0.4 s: its row says which process ran it and how many points that worker held."""
    _started(options, point)
    held = sum(task.state in HOLDING for key, task in list(get_worker().state.tasks.items())
               if str(key).startswith("climb-point-"))
    time.sleep(0.4)
    return {**empty_row(point, axis_keys, options["worker"]), "status": "optimal",
            "cost": point.values["robot.base_mass"], "iterations": held, "message": str(os.getpid())}


def kills_its_worker_at_the_second_point(point, axis_keys, **options):
    _started(options, point)
    if point.index == 1:
        os._exit(3)
    return slow_plan(point, axis_keys, **options)


def _wait_for(pattern, directory, within_s=60.0):
    """The first file of ``directory`` matching ``pattern``, once there is one."""
    deadline = time.monotonic() + within_s
    while not list(directory.glob(pattern)) and time.monotonic() < deadline:
        time.sleep(0.05)
    return next(directory.glob(pattern))


def finished_after_point_0_then_slow(point, axis_keys, **options):
    """Point 1's first start returns once point 0's row is stored (the file ``released``), leaving the file
    ``finished.<pid>`` as it returns; its next start takes 3 s. The other points as `slow_plan`."""
    _started(options, point)
    out = Path(options["out_dir"])
    if point.index == 1 and starts(out, point.point_id) == 1:
        _wait_for("released", out)
        (out / f"finished.{os.getpid()}").touch()
    elif point.index == 1:
        time.sleep(3.0)
    if point.index in (0, 1):
        return {**empty_row(point, axis_keys, options["worker"]), "status": "optimal", "message": str(os.getpid())}
    return slow_plan(point, axis_keys, **options)


def _table(directory):
    return pq.read_table(directory / "results.parquet").to_pylist()


# --- the rules of a sweep on a cluster started outside climb ------------------------------------------------------

def test_a_point_that_kills_its_worker_is_crashed_after_one_retry_on_any_scheduler(tmp_path, external):
    """The scheduler's allowed-failures is 3 (Dask's default): climb's rule, one retry, holds all the same."""
    spec = load_sweep(sweep_file(tmp_path, masses(3)))
    run_sweep(spec, tmp_path / "out", scheduler=external.address, task=kills_its_worker_at_the_second_point)
    table = _table(tmp_path / "out")
    assert [row["status"] for row in table] == ["optimal", "crashed", "optimal"], table
    assert "died while planning it (2 time(s)" in table[1]["message"]
    assert starts(tmp_path / "out", spec.points()[1].point_id) == 2     # a third start only records the crash
    external.client.wait_for_workers(2, timeout=120)       # the nannies restarted both


def test_a_single_thread_worker_holds_one_point_at_a_time(tmp_path, external):
    """Dask's worker-saturation of 1.1 gives a one-thread worker two tasks: a point killing its worker took the
    other with it."""
    spec = load_sweep(sweep_file(tmp_path, masses(6)))
    run_sweep(spec, tmp_path / "out", scheduler=external.address, task=slow_plan)
    assert {row["iterations"] for row in _table(tmp_path / "out")} == {1}        # points held per worker


def test_a_dead_worker_costs_no_stored_point_a_second_run(tmp_path, external):
    """Every future used to be kept to the end: the results a killed worker held were computed again."""
    spec = load_sweep(sweep_file(tmp_path, masses(8)))
    killed = []

    def kill_after_the_fourth(row, done, total):
        if done == 4:
            pid = int(row["message"])       # the process that planned it holds its result, if anything does
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    run_sweep(spec, tmp_path / "out", scheduler=external.address, task=slow_plan, on_row=kill_after_the_fourth)
    assert killed and [row["status"] for row in _table(tmp_path / "out")] == ["optimal"] * 8
    twice = [point.index for point in spec.points() if starts(tmp_path / "out", point.point_id) > 1]
    assert len(twice) <= 1, twice            # at most the point that worker was running
    external.client.wait_for_workers(2, timeout=120)


def test_a_result_lost_with_its_worker_before_it_was_fetched_is_waited_for_again(tmp_path, external):
    """Point 1's worker is killed after it finished, while the client is busy with point 0's row: Dask computes it
    again (3 s), and the client used to record the point as an error instead of waiting for it."""
    spec = load_sweep(sweep_file(tmp_path, masses(3)))
    out = tmp_path / "out"

    def kill_point_1_s_worker_at_point_0_s_row(row, done, total):
        if row["point"] == 0:
            (out / "released").touch()
            pid = int(_wait_for("finished.*", out).suffix[1:])
            time.sleep(0.3)                   # point 1's result is reported to the scheduler
            os.kill(pid, signal.SIGKILL)
            time.sleep(1.0)                   # the scheduler loses that result and starts point 1 again

    run_sweep(spec, out, scheduler=external.address, task=finished_after_point_0_then_slow,
              on_row=kill_point_1_s_worker_at_point_0_s_row)
    table = _table(out)
    assert [row["status"] for row in table] == ["optimal"] * 3, table
    assert starts(out, spec.points()[1].point_id) == 2
    external.client.wait_for_workers(2, timeout=120)


@pytest.mark.slow
def test_a_cluster_without_workers_ends_the_sweep_after_the_bound(tmp_path):
    """A worker without nanny killed mid-point: nothing restarts it. The sweep used to wait in future.result()
    without end; it stops once no worker has been alive for no_worker_s: the running point crashed, the
    points not planned without a row."""
    cluster = ExternalCluster(tmp_path, workers=1, nanny=False)
    try:
        spec = load_sweep(sweep_file(tmp_path, masses(4)))
        pids = list(cluster.worker_pids().values())

        def kill_at_the_first(row, done, total):
            if done == 1:                    # 0.2 s later the worker plans the second point
                threading.Timer(0.2, os.kill, args=(pids[0], signal.SIGKILL)).start()

        started = time.monotonic()
        with pytest.raises(ClusterError, match=r"no Dask worker was alive for 3 s .*: 1 running point\(s\) recorded "
                                               r"crashed, 2 not planned"):
            run_sweep(spec, tmp_path / "out", scheduler=cluster.address, task=slow_plan, on_row=kill_at_the_first,
                      no_worker_s=3.0)
        assert time.monotonic() - started < 30.0
    finally:
        cluster.close()
    assert [(row["point"], row["status"]) for row in _table(tmp_path / "out")] == [(0, "optimal"), (1, "crashed")]


@pytest.mark.slow
def test_a_local_cluster_survives_worker_restarts_slower_than_dask_s_lost_worker_timeout(tmp_path, monkeypatch):
    """Dask closes a nanny whose restarted worker is not back within distributed.deploy.lost-worker-timeout
    (15 s; 0.2 s here, as a loaded machine makes restarts slower): killing both workers left none and the sweep
    waiting forever. climb's local cluster sets its own."""
    monkeypatch.setenv("DASK_DISTRIBUTED__DEPLOY__LOST_WORKER_TIMEOUT", "0.2s")   # whichever way a user sets it
    monkeypatch.setitem(dask.config.config["distributed"]["deploy"], "lost-worker-timeout", "0.2s")
    spec = load_sweep(sweep_file(tmp_path, masses(8)))
    killed = []

    def kill_two_workers(row, done, total):
        pid = int(row["message"])
        if done in (1, 3) and pid not in killed:
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    run_sweep(spec, tmp_path / "out", workers=2, task=slow_plan, on_row=kill_two_workers, no_worker_s=60.0)
    assert len(killed) == 2 and [row["status"] for row in _table(tmp_path / "out")] == ["optimal"] * 8


# --- connecting -----------------------------------------------------------------------------------------------------

def test_a_scheduler_address_where_an_http_server_listens_is_exit_2_within_the_bound_and_writes_nothing(
        tmp_path, monkeypatch, capsys):
    """`python -m http.server` accepts the connection and never speaks Dask: climb sweep waited 10+ minutes, and
    the failed connect left sweep.json and an empty results.parquet that refused the retry. (The bound, 10 s,
    is 2 s here.)"""
    monkeypatch.setattr(run, "CONNECT_TIMEOUT_S", 2.0)
    server = subprocess.Popen([sys.executable, "-u", "-m", "http.server", "0", "--bind", HOST], text=True,
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, cwd=tmp_path)
    try:
        port = int(server.stdout.readline().split(" port ")[1].split()[0])
        started = time.monotonic()
        code = main(["sweep", str(sweep_file(tmp_path, masses(2))), "-o", str(tmp_path / "out"), "--scheduler",
                     f"tcp://{HOST}:{port}"])
        took = time.monotonic() - started
    finally:
        _ended(server)
    err = capsys.readouterr().err
    assert code == 2 and took < 10, (took, err)
    assert f"--scheduler tcp://{HOST}:{port}: cannot connect to a Dask scheduler" in err and "no answer within 2 s" in err
    assert not (tmp_path / "out").exists()


# --- Ctrl-C and SIGTERM to a real climb sweep -------------------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("marker, signum, status", [
    ("starting a local Dask cluster", signal.SIGINT, 130),      # climb ignored SIGINT while its workers started
    ("starting a local Dask cluster", signal.SIGTERM, 143),
    ("[1/8]", signal.SIGINT, 130),
])
def test_an_interrupt_stops_climb_sweep_cleanly(tmp_path, marker, signum, status):
    """To the whole process group, as a terminal sends it: the exit status, the summary, no traceback of the
    worker processes, no process left, and results.parquet readable once a row was stored (nothing at all
    before the cluster was reached)."""
    child = Child(["sweep", sweep_file(tmp_path, masses(8)), "-o", tmp_path / "out", "--workers", "1"])
    child.wait_for(marker)
    time.sleep(0.5)                      # the cluster process is started (its workers, too, after a row)
    family = [psutil.Process(child.process.pid), *psutil.Process(child.process.pid).children(recursive=True)]
    child.send(signum)
    code, out, err = child.finish(within_s=60)
    assert code == status and "climb: interrupted" in err and "Traceback" not in err, err
    _, alive = psutil.wait_procs(family, timeout=15)
    assert len(family) >= (3 if marker == "[1/8]" else 2) and alive == [], (family, alive)   # climb, cluster, worker
    if marker == "[1/8]":
        assert "interrupted after" in out and pq.read_table(tmp_path / "out" / "results.parquet").num_rows >= 1
    else:
        assert not (tmp_path / "out").exists()
