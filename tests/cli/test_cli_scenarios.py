"""climb scenarios: the shipped scenarios listed and copied out; climb plan NAME (`planner.inputs.shipped`)."""

import tomllib
from pathlib import Path

import pytest

from planner import cli
from planner.inputs.shipped import scenario_argument, shipped_scenarios

ROOT = Path(__file__).resolve().parents[2]


def test_every_scenario_file_is_listed_with_its_description(capsys):
    assert cli.main(["scenarios"]) == 0
    out = capsys.readouterr().out
    files = sorted((ROOT / "scenarios").glob("*.toml"))
    assert [p.stem for p in files] == list(shipped_scenarios())
    for path in files:
        line, = [line for line in out.splitlines() if line.split()[0] == path.stem]
        assert tomllib.loads(path.read_text())["description"] in line


def test_a_copy_is_the_shipped_file_with_its_profile_and_never_overwrites(tmp_path, capsys):
    target = tmp_path / "mine.toml"
    assert cli.main(["scenarios", "rocky_climb", "-o", str(target)]) == 0
    assert target.read_text() == (ROOT / "scenarios" / "rocky_climb.toml").read_text()
    assert (tmp_path / "profiles" / "rocky_slope.csv").read_bytes() == (
        ROOT / "scenarios" / "profiles" / "rocky_slope.csv").read_bytes()
    capsys.readouterr()
    assert cli.main(["scenarios", "zigzag_30", "-o", str(target)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(target) in err and "exists" in err
    assert target.read_text() == (ROOT / "scenarios" / "rocky_climb.toml").read_text()


def test_an_unknown_name_lists_the_shipped_ones(tmp_path, capsys):
    assert cli.main(["scenarios", "zigzag_31", "-o", str(tmp_path / "x.toml")]) == 2
    err = capsys.readouterr().err.strip()
    assert "'zigzag_31'" in err and "zigzag_30" in err and not (tmp_path / "x.toml").exists()


@pytest.mark.parametrize("text, expected", [("zigzag_30", ROOT / "scenarios" / "zigzag_30.toml"),
                                            ("zigzag_30.toml", ROOT / "scenarios" / "zigzag_30.toml"),
                                            ("nowhere/zigzag_30.toml", Path("nowhere/zigzag_30.toml")),
                                            ("no_such_scenario", Path("no_such_scenario"))])
def test_a_scenario_argument_is_a_file_or_a_shipped_name(text, expected, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)               # no file of that name here
    assert scenario_argument(text) == expected


def test_a_file_beside_the_user_wins_over_a_shipped_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "zigzag_30.toml").write_text("# mine\n")
    assert scenario_argument("zigzag_30.toml") == Path("zigzag_30.toml")
