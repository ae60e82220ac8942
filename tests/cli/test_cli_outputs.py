"""Output paths are checked before any solving or long work: a single plan's -o FILE, --rrd FILE and --figure PNG,
replay's and export's outputs must name a file (with its suffix) in an existing directory you can write in;
climb never creates folders for them. Each refusal is exit 2 with one line naming the option, the path and the
fix, and leaves nothing behind."""

import pytest

from planner import cli
from planner.commands import export as export_command
from planner.commands import plan as plan_command
from tests.planning import scenario_path, solved

SCENARIO = str(scenario_path("zigzag_30"))


@pytest.fixture
def no_solve(monkeypatch):
    """Planning fails the test: every refusal must come before the solve."""
    monkeypatch.setattr(plan_command, "plan_scenario", lambda *a, **k: pytest.fail("solved despite a bad path"))


@pytest.fixture
def plan_file(tmp_path):
    path = tmp_path / "plan.json"
    solved("zigzag_30")[1].write(path)
    return path


def _refused(capsys, argv, expected):
    assert cli.main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == f"climb: {expected}\n"


def _missing(option, path):
    return (f"{option} {path}: the directory {path.parent} does not exist; create it first "
            f"(mkdir -p {path.parent}) or choose another path")


@pytest.mark.parametrize("option, name", [("-o", "plan.json"), ("--rrd", "plan.rrd"), ("--figure", "plan.png")])
def test_a_single_plan_refuses_an_output_in_a_missing_directory_before_solving(tmp_path, capsys, no_solve,
                                                                               option, name):
    path = tmp_path / "missing" / name
    outputs = {"-o": tmp_path / "plan.json", option: path}
    _refused(capsys, ["plan", SCENARIO, *(str(a) for pair in outputs.items() for a in pair)], _missing(option, path))
    assert not (tmp_path / "missing").exists() and not (tmp_path / "plan.json").exists()


@pytest.mark.parametrize("option, name, suffix", [("-o", "plan.txt", ".json"), ("-o", "plans", ".json"),
                                                  ("--rrd", "plan.rr", ".rrd"),
                                                  ("--figure", "plan.jpg", ".png"), ("--figure", "plan", ".png")])
def test_a_single_plan_refuses_a_wrong_suffix_before_solving(tmp_path, capsys, no_solve, option, name, suffix):
    path = tmp_path / name
    got = repr(path.suffix) if path.suffix else "no suffix"
    argv = ["plan", SCENARIO, option, str(path)] + ([] if option == "-o" else ["-o", str(tmp_path / "p.json")])
    batch = f", or {path}/ to plan into that directory (batch mode)" if option == "-o" else ""
    _refused(capsys, argv, f"{option} {path}: must name a {suffix} file (got {got}); e.g. {path.with_suffix(suffix)}"
                           f"{batch}")
    assert list(tmp_path.iterdir()) == []


def test_an_output_that_is_a_directory_or_below_a_file_is_refused(tmp_path, capsys, no_solve):
    directory = tmp_path / "old.rrd"
    directory.mkdir()
    _refused(capsys, ["plan", SCENARIO, "-o", str(tmp_path / "p.json"), "--rrd", str(directory)],
             f"--rrd {directory}: is a directory; name a file inside it, e.g. {directory / 'out.rrd'}")
    file = tmp_path / "notes.txt"
    file.write_text("not a directory\n")
    figure = file / "plan.png"
    _refused(capsys, ["plan", SCENARIO, "-o", str(tmp_path / "p.json"), "--figure", str(figure)],
             f"--figure {figure}: {file} is not a directory; choose another path")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt", "old.rrd"]


def test_a_bad_scenario_is_reported_before_a_bad_output_path(tmp_path, capsys, no_solve):
    bad = tmp_path / "bad.toml"
    bad.write_text(scenario_path("zigzag_30").read_text().replace("base_mass = 10.0", "base_mass = 0"))
    assert cli.main(["plan", str(bad), "-o", str(tmp_path / "missing" / "p.json")]) == 2
    assert "key 'robot.base_mass'" in capsys.readouterr().err


@pytest.mark.parametrize("option, name", [("--rrd", "x.rrd"), ("--figure", "x.png")])
def test_replay_refuses_an_output_in_a_missing_directory_before_drawing(tmp_path, capsys, monkeypatch, plan_file,
                                                                        option, name):
    import viz.plan_figure
    import viz.recording

    monkeypatch.setattr(viz.recording, "write_rrd", lambda *a: pytest.fail("recorded despite a bad path"))
    monkeypatch.setattr(viz.plan_figure, "write_plan_figure", lambda *a: pytest.fail("drawn despite a bad path"))
    path = tmp_path / "missing" / name
    both = ["--figure", str(tmp_path / "ok.png")] if option == "--rrd" else ["--rrd", str(tmp_path / "ok.rrd")]
    _refused(capsys, ["replay", str(plan_file), option, str(path), *both], _missing(option, path))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]


def test_export_refuses_a_csv_path_before_verifying(tmp_path, capsys, monkeypatch, plan_file):
    monkeypatch.setattr(export_command, "verify_plan", lambda *a: pytest.fail("verified despite a bad path"))
    path = tmp_path / "missing" / "plan.csv"
    _refused(capsys, ["export", str(plan_file), "--csv", str(path)], _missing("--csv", path))
    wrong = tmp_path / "plan.txt"
    _refused(capsys, ["export", str(plan_file), "--csv", str(wrong)],
             f"--csv {wrong}: must name a .csv file (got '.txt'); e.g. {tmp_path / 'plan.csv'}")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]


def test_figures_refuse_a_missing_parent_or_a_file_before_drawing(tmp_path, capsys, monkeypatch):
    from planner.commands import figures as figures_command
    monkeypatch.setattr(figures_command, "catalogue", lambda: {"or_rimon_fig3": lambda *a: pytest.fail("drawn")})
    deep = tmp_path / "missing" / "figures"
    _refused(capsys, ["figures", "-o", str(deep), "--only", "or_rimon_fig3"], _missing("-o", deep))
    occupied = tmp_path / "taken"
    occupied.write_text("")
    _refused(capsys, ["figures", "-o", str(occupied), "--only", "or_rimon_fig3"],
             f"-o {occupied}: exists and is not a directory; it is to hold DIR/NAME.png, so name a directory")
    assert not deep.parent.exists()
