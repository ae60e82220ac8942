"""Batch planning (`climb plan A.toml B.toml ... -o DIR`, `planner.batch.plan_many`): one plan file per
scenario, a summary table, exit codes, refusals before any work, independence from failing scenarios,
and plans identical to planning each scenario alone."""

import contextlib
import io
import json
import subprocess
import sys
from pathlib import Path

import pytest

from planner import batch, cli
from planner.batch import BAD_INPUT, ERROR, INFEASIBLE, NOT_SOLVED, PLANNED, BatchResult, plan_many
from planner.commands.plan_batch import exit_code
from planner.inputs.scenario import load_scenario
from planner.plan.reader import read_plan
from planner.strategy.attempts import plan_scenario
from tests.planning import INFEASIBLE as ICY, scenario_path

ROOT = Path(__file__).resolve().parents[2]

DEFAULT = scenario_path("zigzag_30")
TIMINGS = ("solve_time_s", "build_time_s")


def _variant(directory, name, text=None, **replacements):
    """A scenario file ``directory/name.toml``: ``text`` (default zigzag_30) with ``old=new`` replacements."""
    text = DEFAULT.read_text() if text is None else text
    for old, new in replacements.values():
        assert old in text
        text = text.replace(old, new)
    path = directory / f"{name}.toml"
    path.write_text(text)
    return path


def heavier(directory):
    """zigzag_30 with a 10.1 kg base: the same problem structure, so the batch reuses zigzag_30's solver."""
    return _variant(directory, "heavier", mass=("base_mass = 10.0", "base_mass = 10.1"))


def certified_infeasible(directory, name="icy"):
    """icy_infeasible with strong equilibrium: certified infeasible at the first liftoff, before any solve."""
    return _variant(directory, name, scenario_path(ICY).read_text(), weak=('equilibrium = "weak"', ""))


def not_solved(directory):
    """zigzag_30 with 5 Ipopt iterations and one attempt: no plan, and no certificate."""
    return _variant(directory, "short", solver=("[cost]", "[solver]\nmax_iter = 5\nattempts = 1\n\n[cost]"))


def run_climb(argv):
    """``climb argv`` in this process: (exit code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return code, out.getvalue(), err.getvalue()


def without_timings(data):
    data = json.loads(json.dumps(data))
    for key in TIMINGS:
        data["solver"].pop(key)
    return data


@pytest.fixture(scope="module")
def planned_batch(tmp_path_factory):
    """``climb plan zigzag_30.toml heavier.toml -o DIR``: (directory, exit code, stdout, stderr)."""
    tmp = tmp_path_factory.mktemp("batch")
    out = tmp / "plans"          # created by the batch
    code, stdout, stderr = run_climb(["plan", str(DEFAULT), str(heavier(tmp)), "-o", str(out)])
    return out, code, stdout, stderr


def test_batch_writes_one_plan_file_per_scenario_and_a_summary(planned_batch):
    out, code, stdout, stderr = planned_batch
    assert code == 0, stderr
    assert sorted(p.name for p in out.iterdir()) == ["heavier.plan.json", "zigzag_30.plan.json"]   # no temporaries
    lines = stdout.splitlines()
    assert lines[0].split() == ["scenario", "status", "cost", "iterations", "wall", "[s]"]
    rows = {line.split()[0]: line.split() for line in lines[1:]}
    assert set(rows) == {"zigzag_30", "heavier", "total"}
    for stem in ("zigzag_30", "heavier"):
        plan = read_plan(out / f"{stem}.plan.json")
        assert rows[stem][1] == PLANNED and float(rows[stem][2]) == pytest.approx(plan.cost, rel=1e-9)
        assert int(rows[stem][3]) == sum(a["iterations"] for a in plan.solver["attempts"])
    assert lines[-1].startswith("total") and "2 of 2 planned" in lines[-1]
    assert "[1/2]" in stderr and "[2/2]" in stderr and "iteration" in stderr     # headers and progress lines


def test_batch_plans_are_the_plans_of_single_runs(planned_batch, tmp_path):
    """heavier reused zigzag_30's solver in the batch, and its plan is the one a fresh process makes; the
    same holds for zigzag_30 against plan_scenario in this process."""
    out, code, _, stderr = planned_batch
    assert code == 0, stderr
    batched = {stem: json.loads((out / f"{stem}.plan.json").read_text()) for stem in ("zigzag_30", "heavier")}
    assert batched["heavier"]["solver"]["build_time_s"] < 0.05       # the cached solver, not a new build
    alone = tmp_path / "heavier.json"
    done = subprocess.run([sys.executable, "-m", "planner.cli", "plan", str(heavier(tmp_path)), "-o", str(alone)],
                          capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert done.returncode == 0, done.stderr
    fresh = json.loads(alone.read_text())
    assert fresh["cost"] == batched["heavier"]["cost"]
    assert json.dumps(without_timings(fresh)) == json.dumps(without_timings(batched["heavier"]))
    single = plan_scenario(load_scenario(DEFAULT)).plan.to_dict()
    assert single["cost"] == batched["zigzag_30"]["cost"]
    assert without_timings(single) == without_timings(batched["zigzag_30"])


def test_one_failing_scenario_never_stops_the_others(tmp_path, monkeypatch):
    """Bad input, a missing file, a certified infeasibility, an unexpected exception and a failed solve come
    first; the last scenario is still planned, and only its file is written."""
    bad = _variant(tmp_path, "bad", mass=("base_mass = 10.0", "base_mass = -1.0"))
    boom = _variant(tmp_path, "boom", renamed=('name = "zigzag_30"', 'name = "boom"'))

    def plan_or_raise(scenario, listener=None):
        if scenario.name == "boom":
            raise RuntimeError("a bug")
        return plan_scenario(scenario, listener)

    monkeypatch.setattr(batch, "plan_scenario", plan_or_raise)
    sources = [bad, tmp_path / "missing.toml", certified_infeasible(tmp_path), boom, not_solved(tmp_path),
               heavier(tmp_path)]
    out = tmp_path / "out"
    code, stdout, stderr = run_climb(["plan", *map(str, sources), "-o", str(out)])
    assert code == 2                                  # some scenario file was bad input
    rows = {line.split()[0]: line for line in stdout.splitlines()[1:]}
    for stem, status in [("bad", BAD_INPUT), ("missing", BAD_INPUT), ("icy", INFEASIBLE), ("boom", ERROR),
                         ("short", NOT_SOLVED), ("heavier", PLANNED)]:
        assert rows[stem].split(None, 1)[1].startswith(status), rows[stem]
    assert "1 of 6 planned" in rows["total"] and "2 bad input" in rows["total"]
    assert [p.name for p in out.iterdir()] == ["heavier.plan.json"]
    assert "bad.toml: key 'robot.base_mass': must be a number > 0, got -1" in stderr
    assert "missing.toml: no such file" in stderr
    assert "no plan exists" in stderr                              # the certificate
    assert "unexpected RuntimeError: a bug" in stderr and "Traceback" not in stderr
    assert "Maximum_Iterations_Exceeded" in stderr and "may still have a plan" in stderr


def test_without_bad_input_a_failure_exits_1_and_a_directory_means_batch_mode(tmp_path):
    out = tmp_path / "new"          # created: its parent exists
    code, stdout, stderr = run_climb(["plan", str(certified_infeasible(tmp_path)), "-o", f"{out}/"])
    assert code == 1 and out.is_dir() and not any(out.iterdir())     # one scenario, -o ending in "/"
    assert stdout.splitlines()[1].split()[:2] == ["icy", INFEASIBLE] and "0 of 1 planned" in stdout
    code, stdout, _ = run_climb(["plan", str(certified_infeasible(tmp_path, "icy")),
                                 str(certified_infeasible(tmp_path, "icy_too")), "-o", str(out)])
    assert code == 1 and not any(out.iterdir()) and "(2 infeasible)" in stdout


def test_keep_failed_writes_the_failed_plan_of_a_scenario_object(tmp_path):
    """plan_many of a `Scenario` (not a file) names its plan file after the scenario's name."""
    scenario = load_scenario(not_solved(tmp_path))
    assert scenario.name == "zigzag_30"
    [result] = plan_many([scenario], tmp_path / "out", keep_failed=True)
    assert result.status == NOT_SOLVED and result.plan_path == tmp_path / "out" / "zigzag_30.plan.json"
    assert read_plan(result.plan_path).status == "failed"
    [result] = plan_many([scenario])                       # no directory: the failed plan is not kept
    assert result.status == NOT_SOLVED and result.plan is None and result.plan_path is None


def test_two_scenarios_with_one_stem_are_refused_before_any_work(tmp_path):
    first, second = (tmp_path / d / "x.toml" for d in ("a", "b"))
    for path in (first, second):
        path.parent.mkdir()
        path.write_text(DEFAULT.read_text())
    out = tmp_path / "out"
    code, stdout, stderr = run_climb(["plan", str(first), str(second), "-o", str(out)])
    assert code == 2 and stdout == "" and not out.exists()
    assert f"climb: {first} and {second} would both be planned into x.plan.json" in stderr
    code, _, stderr = run_climb(["plan", str(first), str(first), "-o", str(out)])
    assert code == 2 and f"{first} is given twice" in stderr and not out.exists()


@pytest.mark.parametrize("option", [["--rrd", "x.rrd"], ["--figure", "x.png"], ["--spawn"], ["--serve"]])
def test_per_plan_options_are_refused_in_batch_mode(tmp_path, option):
    code, stdout, stderr = run_climb(["plan", str(DEFAULT), str(heavier(tmp_path)), "-o", str(tmp_path / "out"),
                                      *option])
    assert code == 2 and stdout == "" and not (tmp_path / "out").exists()
    assert f"climb: {option[0]}: a per-plan option, not available in batch mode" in stderr
    assert "climb replay DIR/<stem>.plan.json" in stderr


def test_batch_mode_needs_a_writable_directory(tmp_path):
    code, _, stderr = run_climb(["plan", str(DEFAULT), str(heavier(tmp_path))])
    assert code == 2 and "2 scenarios need -o DIR" in stderr
    file = tmp_path / "plan.json"
    file.write_text("{}")
    code, _, stderr = run_climb(["plan", str(DEFAULT), str(heavier(tmp_path)), "-o", str(file)])
    assert code == 2 and f"{file}: exists and is not a directory" in stderr


def test_batch_mode_creates_dir_only_inside_an_existing_directory(tmp_path, monkeypatch):
    """-o DIR may be new, but a missing parent is a typo more often than a wish: exit 2 before any work."""
    monkeypatch.setattr(batch, "plan_one", lambda *args, **kwargs: pytest.fail("planned despite a bad -o DIR"))
    out = tmp_path / "missing" / "plans"
    code, stdout, stderr = run_climb(["plan", str(DEFAULT), str(heavier(tmp_path)), "-o", str(out)])
    assert code == 2 and stdout == "" and not (tmp_path / "missing").exists()
    assert stderr == (f"climb: -o {out}: the directory {out.parent} does not exist; create it first "
                      f"(mkdir -p {out.parent}) or choose another path\n")


def test_ctrl_c_stops_the_batch_with_the_summary_so_far(tmp_path, monkeypatch):
    def plan_or_interrupt(scenario, listener=None):
        if scenario.name != "icy_infeasible":
            raise KeyboardInterrupt
        return plan_scenario(scenario, listener)

    monkeypatch.setattr(batch, "plan_scenario", plan_or_interrupt)
    sources = [certified_infeasible(tmp_path), heavier(tmp_path)]
    code, stdout, stderr = run_climb(["plan", *map(str, sources), "-o", str(tmp_path / "out")])
    assert code == 130 and "climb: interrupted" in stderr
    assert "interrupted after 1 of 2 scenarios" in stdout and not any((tmp_path / "out").iterdir())


def test_exit_code_rules():
    def results(*statuses):
        return [BatchResult(f"s{i}.toml", f"s{i}", status) for i, status in enumerate(statuses)]

    assert exit_code(results(PLANNED, PLANNED)) == 0
    assert exit_code(results(PLANNED, INFEASIBLE, NOT_SOLVED, ERROR)) == 1
    assert exit_code(results(PLANNED, NOT_SOLVED, BAD_INPUT)) == 2
