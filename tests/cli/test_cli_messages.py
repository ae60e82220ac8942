"""What a newcomer reads: the version, help texts in plain words, results on stdout and every notice, hint and
error on stderr, one hint on how to open a recording, margins that do not read as violations."""

import json
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from planner import cli
from planner.commands.plan import summary
from planner.plan.document import MARGINS
from planner.verify.knots import TOL, margin_text
from tests.planning import scenario_path, solved

ROOT = Path(__file__).resolve().parents[2]
STANCE = ROOT / "scenarios" / "stances" / "two_pads_flat.toml"
HELPED = ("plan", "replay", "verify", "export", "simulate", "region", "scenarios")   # figures has its own owner and tests
# a source reference in a help text: a dotted module path or a source file
SOURCE_REFERENCE = re.compile(r"\b(models|planner|viz|bench|tests)(\.[a-z_]+)+\b|\b[\w/]+\.py\b")


def _help(capsys, *argv):
    with pytest.raises(SystemExit) as exit_info:
        cli.main([*argv, "--help"])
    assert exit_info.value.code == 0
    return capsys.readouterr().out


def test_version_is_the_installed_distributions(capsys):
    expected = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["--version"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.strip() == f"climb {expected}"


@pytest.mark.parametrize("command", HELPED)
def test_help_is_plain_words_with_the_exit_status(capsys, command):
    text = _help(capsys, command)
    assert "`" not in text, text
    assert SOURCE_REFERENCE.search(text) is None, SOURCE_REFERENCE.search(text).group(0)
    assert "exit status" in text and re.search(r"\b0\b.*\b2\b", text.split("exit status", 1)[1], re.S)


def test_top_level_help_lists_the_commands_and_the_exit_status(capsys):
    text = _help(capsys)
    assert "`" not in text and SOURCE_REFERENCE.search(text) is None
    assert "exit status" in text and "--version" in text
    for command in (*HELPED, "figures"):
        assert command in text


def test_a_single_plan_prints_results_on_stdout_and_every_notice_and_one_hint_on_stderr(tmp_path, capsys):
    plan, rrd, figure = tmp_path / "plan.json", tmp_path / "plan.rrd", tmp_path / "plan.png"
    code = cli.main(["plan", str(scenario_path("zigzag_30")), "-o", str(plan), "--rrd", str(rrd),
                     "--figure", str(figure)])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert captured.out.startswith("zigzag_30: ") and "written" not in captured.out
    assert "open it with" not in captured.out and "  iteration " not in captured.out
    err = captured.err.splitlines()
    for notice in (f"plan written to {plan}", f"figure written to {figure}", f"rerun recording written to {rrd}"):
        assert notice in err, captured.err
    hints = [line for line in err if "rerun --web-viewer" in line or "open it with" in line]
    assert hints == [err[-1]], captured.err          # one hint, the last line
    assert hints[0].startswith(f"open it with: rerun --web-viewer --bind 127.0.0.1 {rrd}")
    assert plan.exists() and rrd.stat().st_size > 0 and figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.fixture(autouse=True)
def activated(monkeypatch):
    """The hints name climb and rerun as typed in an activated virtualenv (their scripts on PATH)."""
    monkeypatch.setenv("PATH", f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}")


def test_outside_an_activated_virtualenv_the_hint_names_the_scripts_beside_python(tmp_path, capsys, monkeypatch):
    """`make plan` runs .venv/bin/python without activating the virtualenv: the hint's commands must still run."""
    monkeypatch.setenv("PATH", str(tmp_path))          # neither climb nor rerun on it
    plan = tmp_path / "plan.json"
    assert cli.main(["plan", str(scenario_path("zigzag_30")), "-o", str(plan)]) == 0
    hint = capsys.readouterr().err.splitlines()[-1]
    climb = Path(sys.executable).parent / "climb"
    assert hint.startswith(f"show it with: {climb} replay {plan} --serve") and climb.is_file()


def test_a_plan_without_a_recording_hints_at_replay(tmp_path, capsys):
    plan = tmp_path / "plan.json"
    assert cli.main(["plan", str(scenario_path("zigzag_30")), "-o", str(plan)]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err[-2:] == [f"plan written to {plan}",
                        f"show it with: climb replay {plan} --serve   (or --rrd FILE.rrd, or --figure FILE.png)"]


def test_replay_writes_its_notices_and_the_hint_on_stderr(tmp_path, capsys):
    plan, rrd, figure = tmp_path / "plan.json", tmp_path / "replay.rrd", tmp_path / "replay.png"
    solved("zigzag_30")[1].write(plan)
    assert cli.main(["replay", str(plan), "--rrd", str(rrd), "--figure", str(figure)]) == 0
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.splitlines() == [
        f"figure written to {figure}", f"rerun recording written to {rrd}",
        f"open it with: rerun --web-viewer --bind 127.0.0.1 {rrd}   (in a browser, also without a display; "
        f"with one: rerun {rrd})"]
    assert rrd.stat().st_size > 0 and figure.stat().st_size > 0


def test_export_writes_its_notice_on_stderr(tmp_path, capsys):
    plan, csv = tmp_path / "plan.json", tmp_path / "plan.csv"
    solved("zigzag_30")[1].write(plan)
    assert cli.main(["export", str(plan), "--csv", str(csv)]) == 0
    captured = capsys.readouterr()
    rows = len(csv.read_text().splitlines()) - 1
    assert captured.out == "" and re.fullmatch(rf"{rows} samples, [\d.]+ s, written to {re.escape(str(csv))}\n",
                                               captured.err)


def test_export_of_a_failing_plan_prints_the_report_on_stdout_and_writes_nothing(tmp_path, capsys):
    plan, csv = tmp_path / "plan.json", tmp_path / "plan.csv"
    solved("zigzag_30")[1].write(plan)
    data = json.loads(plan.read_text())
    data["phases"][0]["knots"][1]["base"][0] += 0.5
    plan.write_text(json.dumps(data))
    assert cli.main(["export", str(plan), "--csv", str(csv)]) == 1
    captured = capsys.readouterr()
    assert captured.out.startswith(f"{plan} (zigzag_30): ") and "violation(s)" in captured.out
    assert captured.err == f"climb: nothing written: {plan} fails verification\n" and not csv.exists()


# --- the summary's margins ------------------------------------------------------------------------------------

@pytest.mark.parametrize("value, text", [(-9.9e-09, "0 at its bound"), (TOL, "0 at its bound"),
                                         (-TOL, "0 at its bound"), (3e-10, "0 at its bound"),
                                         (-2e-06, "-2e-06"), (0.0962, "0.0962"), (2.231, "2.23")])
def test_a_margin_within_the_check_tolerance_of_0_is_at_its_bound(value, text):
    assert margin_text(value) == text


def test_the_summary_names_every_margin_in_words_without_a_source_symbol():
    plan = solved("zigzag_30")[1]
    line = next(line for line in summary(plan).splitlines() if "smallest margins" in line)
    assert "planner." not in line and "MARGINS" not in line and f"within {TOL:g} of 0" in line
    worst = plan.worst_margins()
    assert set(worst) <= set(MARGINS) and worst
    for name, entry in worst.items():
        shown = "0 at its bound" if abs(entry["value"]) <= TOL else f"{entry['value']:.3g}"
        assert f"{name} {shown}" in line
    assert not re.search(r" -\d", line.split(":", 1)[1]), line    # this plan holds: no margin reads negative


# --- a reader that leaves --------------------------------------------------------------------------------------

def test_a_closed_stdout_ends_quietly_with_the_sigpipe_status():
    """climb region ... | head: the reader is gone before climb writes; no traceback, the shell's 141."""
    process = subprocess.Popen([sys.executable, "-m", "planner.cli", "region", str(STANCE)], cwd=ROOT,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    process.stdout.close()
    stderr = process.stderr.read().decode()
    assert process.wait(timeout=120) == 141 and stderr == ""
