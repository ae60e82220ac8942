"""Outputs are written atomically: a failure at any point of a write leaves the previous file intact and no
temporary file behind (planner.base.atomic.write_atomically, used by Plan.write and climb plan)."""

import json
import os
import stat
from pathlib import Path

import pytest

from planner.base import atomic

from planner import cli
from planner.base.atomic import write_atomically
from tests.planning import solved

ROOT = Path(__file__).resolve().parents[2]
GOOD = "previous good plan\n"


@pytest.fixture
def target(tmp_path):
    path = tmp_path / "plan.json"
    path.write_text(GOOD)
    return path


def leftovers(directory):
    return sorted(p.name for p in directory.iterdir() if p.name != "plan.json")


def test_writes_and_replaces(target):
    write_atomically(target, "new\n")
    assert target.read_text() == "new\n" and leftovers(target.parent) == []
    write_atomically(target, b"\x00bytes")
    assert target.read_bytes() == b"\x00bytes"


@pytest.mark.parametrize("where", ["write", "fsync", "replace"])
@pytest.mark.parametrize("error", [OSError("disk full"), KeyboardInterrupt()])
def test_failure_mid_write_keeps_the_previous_file(target, monkeypatch, where, error):
    def fail(*args, **kwargs):
        raise error
    if where == "write":
        data = "x" * 10_000
        real_fdopen = os.fdopen

        def fdopen(*args, **kwargs):
            handle = real_fdopen(*args, **kwargs)
            real_write = handle.write

            def write(text):
                real_write(text[:100])       # half a file reaches the disk, then the write fails
                raise error
            handle.write = write
            return handle
        monkeypatch.setattr(atomic.os, "fdopen", fdopen)
    else:
        data = "new\n"
        monkeypatch.setattr(atomic.os, where, fail)
    with pytest.raises(type(error)):
        write_atomically(target, data)
    assert target.read_text() == GOOD
    assert leftovers(target.parent) == []


def test_failure_on_a_new_path_leaves_nothing(tmp_path, monkeypatch):
    monkeypatch.setattr(atomic.os, "replace", lambda *a: (_ for _ in ()).throw(OSError("boom")))
    with pytest.raises(OSError):
        write_atomically(tmp_path / "sub" / "plan.json", "data")
    assert list((tmp_path / "sub").iterdir()) == []


def test_plan_write_failing_serialization_keeps_the_previous_plan(target, monkeypatch):
    plan = solved("zigzag_30")[1]
    import planner.plan.document as plan_module

    def broken(*args, **kwargs):
        raise TypeError("Object of type SX is not JSON serializable")
    monkeypatch.setattr(plan_module.json, "dumps", broken)
    with pytest.raises(TypeError):
        plan.write(target)
    assert target.read_text() == GOOD and leftovers(target.parent) == []


def test_plan_write_interrupted_at_rename_keeps_the_previous_plan(target, monkeypatch):
    plan = solved("zigzag_30")[1]
    monkeypatch.setattr(atomic.os, "replace", lambda *a: (_ for _ in ()).throw(KeyboardInterrupt()))
    with pytest.raises(KeyboardInterrupt):
        plan.write(target)
    assert target.read_text() == GOOD and leftovers(target.parent) == []


def test_interrupted_climb_plan_keeps_the_previous_plan(target, monkeypatch, capsys):
    from planner.strategy import attempts as strategy

    def interrupted(scenario, listener=None, **options):
        raise KeyboardInterrupt
    monkeypatch.setattr(strategy, "solve", interrupted)
    assert cli.main(["plan", str(ROOT / "scenarios" / "zigzag_30.toml"), "-o", str(target)]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert target.read_text() == GOOD and leftovers(target.parent) == []


def test_failed_climb_plan_keeps_the_previous_plan(target, capsys, tmp_path_factory):
    # the shipped infeasible scenario with one solve attempt (of five): a real failed `climb plan`, a fifth of
    # the solves; tests/inputs/test_hostile_scenarios.py runs the shipped file with every attempt
    icy = (ROOT / "scenarios" / "icy_infeasible.toml").read_text()
    assert "\n[solver]\n" in icy
    scenario = tmp_path_factory.mktemp("scenario") / "icy_one_attempt.toml"     # not beside the target
    scenario.write_text(icy.replace("\n[solver]\n", "\n[solver]\nattempts = 1\n"))
    assert cli.main(["plan", str(scenario), "-o", str(target)]) == 3
    capsys.readouterr()
    assert target.read_text() == GOOD and leftovers(target.parent) == []


def test_a_written_plan_is_complete_json(tmp_path):
    path = tmp_path / "plan.json"
    solved("zigzag_30")[1].write(path)
    assert json.loads(path.read_text())["schema"] == "climb.plan/4"


def test_written_files_get_the_usual_permissions(tmp_path):
    umask = os.umask(0o022)
    os.umask(umask)
    path = tmp_path / "plan.json"
    write_atomically(path, "x")
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask


@pytest.mark.parametrize("flag, suffix", [("-o", ".json"), ("--rrd", ".rrd"), ("--figure", ".png")])
def test_unwritable_output_is_exit_2_naming_the_file(tmp_path, capsys, flag, suffix):
    blocked = tmp_path / "not_a_dir"
    blocked.write_text("a file, so nothing can be created below it")
    target = blocked / f"out{suffix}"
    args = ["plan", str(Path(__file__).parents[2] / "scenarios" / "zigzag_30.toml"), "-o", str(tmp_path / "p.json")]
    args += ["-o", str(target)] if flag == "-o" else [flag, str(target)]
    assert cli.main(args) == 2        # checked before the solve (tests/cli/test_cli_outputs.py)
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err == f"climb: {flag} {target}: {blocked} is not a directory; choose another path", err
    with pytest.raises(OSError) as info:    # and the writer itself, for API callers
        write_atomically(target, "x")
    assert str(info.value).startswith(f"{target}: cannot be written")
    assert not target.exists() and sorted(p.name for p in blocked.parent.iterdir() if p.name.startswith(".")) == []


def test_files_of_one_run_are_all_written_or_none(target):
    """climb plan's plan file, figure and recording (planner.base.atomic.all_or_none): Ctrl-C after the first two files
    puts the previous plan back and removes the new picture; a block that ends keeps all and leaves no link."""
    picture = target.parent / "plan.png"
    with pytest.raises(KeyboardInterrupt):
        with atomic.all_or_none() as outputs:
            write_atomically(outputs.protect(target), "new plan\n")
            write_atomically(outputs.protect(picture), b"png")
            raise KeyboardInterrupt
    assert target.read_text() == GOOD and leftovers(target.parent) == []
    with atomic.all_or_none() as outputs:
        write_atomically(outputs.protect(target), "new plan\n")
        write_atomically(outputs.protect(picture), b"png")
    assert target.read_text() == "new plan\n" and leftovers(target.parent) == ["plan.png"]
