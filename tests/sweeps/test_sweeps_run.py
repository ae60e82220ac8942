"""Sweeps on a Dask LocalCluster (planner.sweeps.run): determinism over workers, solver reuse, resume,
a dying worker, timeouts, Ctrl-C. The stand-in tasks below take plan_point's place where the test is about
the machinery, not the planning; they go to the workers by value (the test module is not importable there)."""

import json
import os
import sys
import time

import cloudpickle
import psutil
import pyarrow.parquet as pq
import pytest

from planner.cli import main
from planner.sweeps import run
from planner.sweeps.cluster import HOST, LocalSweepCluster
from planner.sweeps.point import empty_row, plan_point
from planner.sweeps.run import run_sweep
from planner.sweeps.spec import load_sweep

from tests.sweeps.test_sweeps_spec import BASE, sweep_file

cloudpickle.register_pickle_by_value(sys.modules[__name__])
BUILT = 0.05   # [s] a plan whose build_time_s is above this built a solver
MACHINE_COLUMNS = ("wall_s", "worker", "build_time_s")   # where and how fast: the rest must not depend on it
FOUR = f'''base = "{BASE}"
[[axes]]
key = "terrain.mu"
values = [0.5, 0.0]
[[axes]]
key = "terrain.segments[0][1]"
values = [25.0, 30.0]
also = [{{ key = "terrain.segments[1][1]", factor = -1.0 }}]
'''
MASSES = f'''base = "{BASE}"
[[axes]]
key = "robot.base_mass"
values = [10.0, 10.3, 10.6]
'''


@pytest.fixture(scope="module")
def local():
    """One two-worker local cluster for the tests of this module."""
    with LocalSweepCluster(2) as cluster:
        yield cluster


@pytest.fixture(scope="module")
def scheduler(local):
    """The address of the local cluster (climb sweep --scheduler ADDRESS)."""
    return local.scheduler_address


def test_the_local_cluster_listens_on_127_0_0_1_only(local):
    """Its scheduler's HTTP routes listened on 0.0.0.0 although the cluster was asked for 127.0.0.1."""
    processes = [psutil.Process(local.pid), *psutil.Process(local.pid).children(recursive=True)]
    listening = {conn.laddr.ip for process in processes for conn in process.net_connections("tcp")
                 if conn.status == psutil.CONN_LISTEN}
    assert listening == {HOST} and len(processes) >= 3      # the cluster's process and its two workers


def _machine_free(table):
    return table.drop_columns(list(MACHINE_COLUMNS)).to_pylist()


def fake_plan(point, axis_keys, *, timeout_s, out_dir, keep_plans, worker):
    """A stand-in task: a row without planning; its call leaves a marker file (counts the calls over workers)."""
    marker = os.path.join(out_dir, "calls", f"{point.point_id}.{time.monotonic_ns()}")
    os.makedirs(os.path.dirname(marker), exist_ok=True)
    open(marker, "w").close()
    return {**empty_row(point, axis_keys, worker), "status": "optimal", "cost": point.values["robot.base_mass"]}


def dies_at_the_middle_point(point, axis_keys, **options):
    if point.index == 1:
        os._exit(3)
    return fake_plan(point, axis_keys, **options)


def dies_once_at_the_middle_point(point, axis_keys, **options):
    marker = os.path.join(options["out_dir"], "died")
    if point.index == 1 and not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(3)
    return fake_plan(point, axis_keys, **options)


def hangs_at_the_first_point(point, axis_keys, **options):
    if point.index == 0:
        time.sleep(120)         # outside Ipopt: only the watchdog ends it
    return fake_plan(point, axis_keys, **options)


@pytest.mark.slow
def test_one_and_two_workers_give_the_same_table(tmp_path):
    """Four points of zigzag_30 (two planned, two certified infeasible without friction) on one and on two workers:
    equal tables but for the columns of where and how fast (MACHINE_COLUMNS)."""
    spec = load_sweep(sweep_file(tmp_path, FOUR))
    one = pq.read_table(run_sweep(spec, tmp_path / "one", workers=1).consolidate())
    two = pq.read_table(run_sweep(spec, tmp_path / "two", workers=2).consolidate())
    assert one.column("status").to_pylist() == ["optimal", "optimal", "infeasible", "infeasible"]
    assert one.column("failure_family").to_pylist()[2:] == ["certificate"] * 2
    assert _machine_free(one) == _machine_free(two)
    assert set(two.column("worker").to_pylist()) == {"0", "1"}


def test_a_worker_reuses_the_solver_of_a_structure(tmp_path, scheduler):
    """Three base masses share zigzag_30's structure: each worker builds its solver once at most."""
    spec = load_sweep(sweep_file(tmp_path, MASSES))
    table = run_sweep(spec, tmp_path / "out", scheduler=scheduler).read_table().to_pylist()
    assert [row["status"] for row in table] == ["optimal"] * 3
    for worker in {row["worker"] for row in table}:
        builds = [row["build_time_s"] for row in table if row["worker"] == worker]
        assert sum(build > BUILT for build in builds) <= 1, builds


def test_resume_plans_only_the_missing_points(tmp_path, scheduler):
    spec = load_sweep(sweep_file(tmp_path, MASSES))
    store = run_sweep(spec, tmp_path / "out", scheduler=scheduler, task=fake_plan)
    assert len(os.listdir(tmp_path / "out" / "calls")) == 3
    missing = spec.points()[1]
    (store.parts / f"{missing.point_id}.parquet").unlink()
    rows = []
    run_sweep(spec, tmp_path / "out", scheduler=scheduler, resume=True, task=fake_plan,
              on_row=lambda row, done, total: rows.append((row["point"], total)))
    assert rows == [(1, 1)] and len(os.listdir(tmp_path / "out" / "calls")) == 4
    assert pq.read_table(tmp_path / "out" / "results.parquet").column("point").to_pylist() == [0, 1, 2]


def test_a_point_that_kills_its_worker_is_crashed_and_the_others_finish(tmp_path, scheduler):
    spec = load_sweep(sweep_file(tmp_path, MASSES))
    table = run_sweep(spec, tmp_path / "out", scheduler=scheduler, task=dies_at_the_middle_point).read_table()
    assert table.column("status").to_pylist() == ["optimal", "crashed", "optimal"]
    assert "died while planning it" in table.column("message").to_pylist()[1]


def test_a_worker_killed_mid_sweep_loses_no_row(tmp_path, scheduler):
    spec = load_sweep(sweep_file(tmp_path, MASSES))
    table = run_sweep(spec, tmp_path / "out", scheduler=scheduler, task=dies_once_at_the_middle_point).read_table()
    assert table.column("status").to_pylist() == ["optimal"] * 3
    assert table.column("cost").to_pylist() == [10.0, 10.3, 10.6]


def test_a_point_stuck_outside_ipopt_is_a_timeout_and_the_sweep_goes_on(tmp_path, scheduler):
    spec = load_sweep(sweep_file(tmp_path, MASSES + "[sweep]\ntimeout_s = 0.5\n"))
    table = run_sweep(spec, tmp_path / "out", scheduler=scheduler, task=hangs_at_the_first_point,
                      hard_grace_s=0.5).read_table()
    assert table.column("status").to_pylist() == ["timeout", "optimal", "optimal"]
    assert "its worker process was ended" in table.column("message").to_pylist()[0]


def test_a_point_past_its_budget_in_ipopt_is_a_timeout(tmp_path, capfd):
    """The budget kept at Ipopt's iterates, in this process: the solve stops, the row says timeout, and
    CasADi's dump of the stopped solves stays off stderr, which works again afterwards."""
    point = load_sweep(sweep_file(tmp_path, MASSES)).points()[0]
    row = plan_point(point, ("robot.base_mass",), timeout_s=0.05)
    assert row["status"] == "timeout" and row["cost"] is None and "0.05 s" in row["message"]
    os.write(2, b"stderr is back\n")
    err = capfd.readouterr().err
    assert "climb_iteration_hook" not in err and err.endswith("stderr is back\n")


def test_ctrl_c_leaves_a_readable_table(tmp_path, scheduler):
    spec = load_sweep(sweep_file(tmp_path, MASSES))

    def interrupt(row, done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, tmp_path / "out", scheduler=scheduler, task=fake_plan, on_row=interrupt)
    table = pq.read_table(tmp_path / "out" / "results.parquet")
    assert table.num_rows == 1 and table.column("status").to_pylist() == ["optimal"]


def test_climb_sweep_on_a_scheduler_prints_the_summary_and_keeps_the_plans(tmp_path, scheduler, capsys):
    path = sweep_file(tmp_path, FOUR.replace("[25.0, 30.0]", "[30.0]") + '[sweep]\nkeep_plans = "planned"\n')
    assert main(["sweep", str(path), "-o", str(tmp_path / "out"), "--scheduler", scheduler]) == 0
    out, err = capsys.readouterr()
    assert "optimal          1" in out and "infeasible       1" in out and "total            2" in out
    assert f"results written to {tmp_path / 'out' / 'results.parquet'}" in err and "[2/2] 100 %" in err
    table = pq.read_table(tmp_path / "out" / "results.parquet").to_pylist()
    assert [row["plan_file"] for row in table] == [f"plans/{table[0]['point_id']}.plan.json", None]
    assert json.loads((tmp_path / "out" / table[0]["plan_file"]).read_text())["cost"] == table[0]["cost"]
    assert main(["sweep", str(path), "-o", str(tmp_path / "out"), "--scheduler", scheduler]) == 2
    assert "add --resume" in capsys.readouterr().err


def test_an_unreachable_scheduler_is_bad_input(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(run, "CONNECT_TIMEOUT_S", 1.0)
    path = sweep_file(tmp_path, MASSES)
    assert main(["sweep", str(path), "-o", str(tmp_path / "out"), "--scheduler", "tcp://127.0.0.1:9"]) == 2
    assert "--scheduler tcp://127.0.0.1:9: cannot connect" in capsys.readouterr().err


def test_climb_sweep_figure_draws_the_map(tmp_path, scheduler, capsys):
    pytest.importorskip("planner.sweeps.sweep_map")
    from PIL import Image
    path = sweep_file(tmp_path, FOUR.replace("[25.0, 30.0]", "[30.0]").replace("[0.5, 0.0]", "[0.0, 0.5]"))
    png = tmp_path / "map.png"
    assert main(["sweep", str(path), "-o", str(tmp_path / "out"), "--scheduler", scheduler, "--figure", str(png),
                 "--x", "terrain.mu"]) == 0
    assert f"figure written to {png}" in capsys.readouterr().err
    with Image.open(png) as image:
        assert image.format == "PNG" and min(image.size) > 200
