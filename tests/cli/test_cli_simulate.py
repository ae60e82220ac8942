"""climb simulate's bad input, interruption and missing extra: exit 2 (or 130) with one line naming the option,
the file or the extra and the fix, before any simulation, and nothing written. No run completes here."""

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from tests.legacy_plans import as_old_file
from planner import cli
from planner.commands import simulate as simulate_command
from tests.planning import solved

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def plan_file(tmp_path):
    path = tmp_path / "plan.json"
    solved("zigzag_30")[1].write(path)
    return path


@pytest.fixture
def no_run(monkeypatch):
    """Verifying and simulating fail the test: every refusal must come first."""
    import planner.sim

    monkeypatch.setattr(planner.sim, "simulate_plan", lambda *a, **k: pytest.fail("simulated despite bad input"),
                        raising=False)
    monkeypatch.setattr(simulate_command, "verify_plan", lambda *a, **k: pytest.fail("verified despite bad input"))


def _refused(capsys, argv, expected):
    assert cli.main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == f"climb: {expected}\n", captured.err


@pytest.mark.parametrize("option, value, relation", [("--speed", "0", "> 0"), ("--speed", "-2", "> 0"),
                                                     ("--speed", "nan", "> 0"), ("--speed", "inf", "> 0"),
                                                     ("--mu-scale", "-0.5", ">= 0"), ("--mu-scale", "nan", ">= 0")])
def test_a_bad_factor_is_refused_naming_the_option(capsys, plan_file, no_run, option, value, relation):
    _refused(capsys, ["simulate", str(plan_file), option, value],
             f"{option} {float(value)!r}: must be a finite number {relation}")


def test_output_paths_are_checked_before_verifying(tmp_path, capsys, plan_file, no_run):
    missing = tmp_path / "missing" / "sim.csv"
    _refused(capsys, ["simulate", str(plan_file), "--csv", str(missing)],
             f"--csv {missing}: the directory {missing.parent} does not exist; create it first "
             f"(mkdir -p {missing.parent}) or choose another path")
    wrong = tmp_path / "sim.txt"
    _refused(capsys, ["simulate", str(plan_file), "--rrd", str(wrong)],
             f"--rrd {wrong}: must name a .rrd file (got '.txt'); e.g. {tmp_path / 'sim.rrd'}")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]


def test_an_untimed_plan_is_refused(tmp_path, capsys, plan_file, no_run):
    old = tmp_path / "old.json"
    old.write_text(json.dumps(as_old_file(json.loads(plan_file.read_text()), "climb.plan/1")))
    _refused(capsys, ["simulate", str(old)], f"{old}: has no timed trajectory to simulate (it is a climb.plan/1 "
                                             f"plan, from before timing); plan the scenario again with climb plan")


def test_a_plan_that_fails_verification_is_not_simulated(tmp_path, capsys, plan_file, monkeypatch):
    import planner.sim

    monkeypatch.setattr(planner.sim, "simulate_plan", lambda *a, **k: pytest.fail("simulated a bad plan"),
                        raising=False)
    data = json.loads(plan_file.read_text())
    data["phases"][2]["knots"][1]["base"][1] -= 0.2          # the base moved: the stored motion no longer holds
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    out = tmp_path / "sim.csv"
    assert cli.main(["simulate", str(bad), "--csv", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"climb: {bad}: fails the re-check of climb verify (") and err.count("\n") == 1, err
    assert f"nothing simulated; see climb verify {bad}" in err and not out.exists()


def test_a_missing_mujoco_names_the_extra(tmp_path, plan_file):
    """Without MuJoCo (its import made to fail, as in an install without the extra) the command ends with one
    line naming climb[sim] and how to install it, exit 2, and writes nothing."""
    out = tmp_path / "sim.csv"
    code = ("import sys; sys.modules['mujoco'] = None\n"          # `import mujoco` then raises ImportError
            "from planner.cli import main\n"
            f"sys.exit(main(['simulate', {str(plan_file)!r}, '--csv', {str(out)!r}]))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("climb: climb simulate needs MuJoCo, the optional extra "
                                                   "climb[sim]") and lines[0].endswith("pip install 'climb[sim]'")
    assert done.stdout == "" and not out.exists()


def test_the_command_line_and_the_planner_do_not_import_mujoco():
    code = ("import sys, models, planner, planner.cli, planner.sim, planner.sim.report, viz\n"
            "planner.cli.build_parser()\n"
            "print(sorted(m for m in ('mujoco', 'planner.sim.engine') if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert done.stdout == "[]\n"


@pytest.mark.slow
def test_ctrl_c_stops_the_simulation_with_130_and_writes_nothing(tmp_path, plan_file):
    """SIGINT to the process group while MuJoCo runs (as a terminal sends it): exit 130, one line, no output
    file and no temporary file left."""
    climb = Path(sys.executable).with_name("climb")
    outputs = [tmp_path / "sim.csv", tmp_path / "sim.rrd"]
    process = subprocess.Popen([climb, "simulate", plan_file, "--csv", outputs[0], "--rrd", outputs[1]], text=True,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True,
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    first = process.stderr.readline()                      # "simulating ... s of climb in MuJoCo ..."
    os.killpg(process.pid, signal.SIGINT)
    out, err = process.communicate(timeout=120)
    assert first.startswith("simulating") and process.returncode == 130, (first, err)
    assert err == "climb: interrupted\n" and out == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]
