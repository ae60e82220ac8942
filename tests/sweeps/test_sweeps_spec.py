"""Sweep files (planner.sweeps.spec): expansion into points, linked keys, seeded samples, bad files."""

from pathlib import Path

import pytest

from planner.base.errors import ScenarioError
from planner.cli import main
from planner.sweeps.spec import load_sweep, point_id

ROOT = Path(__file__).resolve().parents[2]
BASE = ROOT / "scenarios" / "zigzag_30.toml"
MU_ANGLE = f'''base = "{BASE}"
[[axes]]
key = "terrain.mu"
values = [0.5, 0.3]
[[axes]]
key = "terrain.segments[0][1]"
range = [20.0, 30.0, 3]
also = [{{ key = "terrain.segments[1][1]", factor = -1.0 }}]
'''


def sweep_file(tmp_path, text, name="sweep.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_the_grid_runs_through_the_axes_in_order_the_last_fastest(tmp_path):
    points = load_sweep(sweep_file(tmp_path, MU_ANGLE)).points()
    assert [(p.values["terrain.mu"], p.values["terrain.segments[0][1]"]) for p in points] == [
        (0.5, 20.0), (0.5, 25.0), (0.5, 30.0), (0.3, 20.0), (0.3, 25.0), (0.3, 30.0)]
    assert [p.index for p in points] == list(range(6))


def test_a_point_s_scenario_has_its_overrides_and_the_linked_key(tmp_path):
    point = load_sweep(sweep_file(tmp_path, MU_ANGLE)).points()[4]     # mu 0.3, +-25 deg
    assert point.overrides == {"terrain.mu": 0.3, "terrain.segments[0][1]": 25.0, "terrain.segments[1][1]": -25.0}
    scenario = point.scenario
    assert set(scenario.terrain.mu) == {0.3}
    (x0, y0), (x1, y1), (x2, y2) = scenario.terrain.vertices[:3]
    assert (y1 - y0) / (x1 - x0) == pytest.approx(0.46630765815)      # tan 25 deg up, then down
    assert (y2 - y1) / (x2 - x1) == pytest.approx(-0.46630765815)


def test_the_base_path_is_relative_to_the_sweep_file(tmp_path):
    (tmp_path / "sweeps").mkdir()
    (tmp_path / "zigzag.toml").write_text(BASE.read_text())
    spec = load_sweep(sweep_file(tmp_path / "sweeps", MU_ANGLE.replace(str(BASE), "../zigzag.toml")))
    assert spec.base_path.resolve() == (tmp_path / "zigzag.toml").resolve() and len(spec.points()) == 6


def test_point_ids_depend_on_the_overrides_only(tmp_path):
    """The same point in a sweep with its axes in another order has the same id (what --resume matches)."""
    reordered = MU_ANGLE.replace("values = [0.5, 0.3]", "values = [0.3, 0.9, 0.5]")
    first = {p.point_id: p.overrides for p in load_sweep(sweep_file(tmp_path, MU_ANGLE, "a.toml")).points()}
    second = {p.point_id: p.overrides for p in load_sweep(sweep_file(tmp_path, reordered, "b.toml")).points()}
    assert len(first) == 6 and all(second[i] == overrides for i, overrides in first.items())
    assert point_id({"terrain.mu": 0.5}) != point_id({"terrain.mu": 0.5000001})


def test_seeded_samples_are_reproducible_and_inside_the_axis_intervals(tmp_path):
    text = MU_ANGLE + "[sample]\nn = 12\nseed = 7\n"
    first, again = (load_sweep(sweep_file(tmp_path, text, f"{n}.toml")).points() for n in ("a", "b"))
    other = load_sweep(sweep_file(tmp_path, text.replace("seed = 7", "seed = 8"), "c.toml")).points()
    assert [p.values for p in first] == [p.values for p in again] and len(first) == 12
    assert [p.values for p in first] != [p.values for p in other]
    assert all(0.3 <= p.values["terrain.mu"] <= 0.5 and 20 <= p.values["terrain.segments[0][1]"] <= 30 for p in first)
    assert all(p.overrides["terrain.segments[1][1]"] == -p.values["terrain.segments[0][1]"] for p in first)


def test_a_point_whose_values_make_an_invalid_scenario_carries_the_message(tmp_path):
    points = load_sweep(sweep_file(tmp_path, MU_ANGLE.replace("[0.5, 0.3]", "[0.5, -0.1]"))).points()
    bad = [p for p in points if p.scenario is None]
    assert [p.values["terrain.mu"] for p in bad] == [-0.1] * 3
    assert "terrain.mu = -0.1" in bad[0].error and "key 'terrain.mu': must be a number >= 0" in bad[0].error


def test_the_sweep_settings_have_defaults_and_are_read(tmp_path):
    assert (load_sweep(sweep_file(tmp_path, MU_ANGLE, "a.toml")).keep_plans,
            load_sweep(sweep_file(tmp_path, MU_ANGLE, "a.toml")).timeout_s) == ("none", 600.0)
    spec = load_sweep(sweep_file(tmp_path, MU_ANGLE + '[sweep]\ntimeout_s = 5\nkeep_plans = "planned"\n', "b.toml"))
    assert (spec.keep_plans, spec.timeout_s) == ("planned", 5.0)


BAD_FILES = {
    "misspelt top-level key": (MU_ANGLE.replace("[[axes]]", "[[axis]]", 1), "key 'axis': is not a known key; did you mean 'axes'?"),
    "misspelt axis key": (MU_ANGLE.replace("values =", "valuse ="), "key 'axes[0].valuse': is not a known key"),
    "a key not in the base": (MU_ANGLE.replace('"terrain.mu"', '"robot.wings"'), "'robot.wings' is not in the base scenario; an axis"),
    "a misspelt key": (MU_ANGLE.replace('"terrain.mu"', '"terrain.muu"'), "'terrain.muu' is not in the base scenario (did you mean terrain.mu?)"),
    "a misspelt robot key": (MU_ANGLE.replace('"terrain.mu"', '"robot.pad_mas"'), "(did you mean robot.pad_mass?)"),
    "an index past the end": (MU_ANGLE.replace("segments[1][1]", "segments[2][1]"), "'terrain.segments[2][1]' is not in the base scenario"),
    "a list key": (MU_ANGLE.replace('"terrain.mu"', '"disturbance.p"'), "sweep one of its items, e.g. disturbance.p[0]"),
    "values and range": (MU_ANGLE.replace("range = [20.0, 30.0, 3]", "range = [20.0, 30.0, 3]\nvalues = [1.0]"), "give exactly one of 'values'"),
    "a range without n": (MU_ANGLE.replace("[20.0, 30.0, 3]", "[20.0, 30.0]"), "must be [lo, hi, n]"),
    "a reversed range": (MU_ANGLE.replace("[20.0, 30.0, 3]", "[30.0, 20.0, 3]"), "lo <= hi"),
    "a key set twice": (MU_ANGLE.replace("segments[1][1]", "segments[0][1]"), "is set by more than one axis"),
    "a point given twice": (MU_ANGLE.replace("[0.5, 0.3]", "[0.5, 0.5]"), "are the same point"),
    "a bad keep_plans": (MU_ANGLE + '[sweep]\nkeep_plans = "some"\n', "key 'sweep.keep_plans': must be one of 'none', 'planned', 'all'"),
    "a missing base": (MU_ANGLE.replace(str(BASE), "nowhere.toml"), "nowhere.toml"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_a_bad_sweep_file_is_exit_2_with_one_line_naming_file_and_key(tmp_path, capsys, case):
    text, expected = BAD_FILES[case]
    path = sweep_file(tmp_path, text)
    assert main(["sweep", str(path), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and expected in err and "Traceback" not in err, err
    assert (str(path) in err or "nowhere.toml" in err) and not (tmp_path / "out").exists()


def test_load_sweep_raises_scenario_error(tmp_path):
    with pytest.raises(ScenarioError, match="is not a scenario key"):
        load_sweep(sweep_file(tmp_path, MU_ANGLE.replace('"terrain.mu"', '"terrain..mu"')))


@pytest.mark.parametrize("options, expected", [
    (["--x", "robot.base_mass", "--figure", "map.png"], "--x robot.base_mass: is not an axis"),
    (["--y", "terrain.mu"], "--x and --y choose the axes of the map: give them with --figure PNG"),
    (["--figure", "map.svg"], "--figure map.svg: must name a .png file"),
    (["--workers", "0"], "--workers 0: must be an integer >= 1"),
])
def test_bad_options_are_exit_2_before_any_work(tmp_path, capsys, monkeypatch, options, expected):
    monkeypatch.chdir(tmp_path)
    path = sweep_file(tmp_path, MU_ANGLE)
    assert main(["sweep", str(path), "-o", "out", *options]) == 2
    err = capsys.readouterr().err
    assert expected in err and err.count("\n") == 1, err
    assert not (tmp_path / "out").exists()


def test_the_package_and_the_command_line_do_not_import_dask():
    """Only a running sweep imports dask and distributed: climb --help stays fast."""
    import subprocess
    import sys
    code = ("import sys, planner, planner.cli, planner.sweeps.spec, planner.sweeps.store; "
            "print(sorted(m for m in ('dask', 'distributed') if m in sys.modules))")
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout == "[]\n"


class _Terminal:
    def __init__(self):
        self.text = ""

    def isatty(self):
        return True

    def write(self, text):
        self.text += text

    def flush(self):
        pass


def test_the_progress_line_is_redrawn_in_place_on_a_terminal():
    from planner.commands.sweep import SweepProgress
    terminal = _Terminal()
    progress = SweepProgress(terminal)
    for done in (1, 2):
        progress({"point": done - 1, "status": "optimal"}, done, 4)
    progress.close()
    lines = terminal.text.split("\r\033[K")
    assert lines[0] == "" and lines[1].startswith("[1/4]  25 %") and "ETA 0:00:" in lines[2]
    assert terminal.text.endswith("point 1: optimal\n") and dict(progress.counts) == {"optimal": 2}


def test_without_a_terminal_progress_prints_about_twenty_lines(capsys):
    import io
    from planner.commands.sweep import SweepProgress
    stream = io.StringIO()
    progress = SweepProgress(stream)
    for done in range(1, 101):
        progress({"point": done - 1, "status": "timeout"}, done, 100)
    lines = stream.getvalue().splitlines()
    assert len(lines) == 20 and lines[-1].startswith("[100/100] 100 %") and "\r" not in stream.getvalue()
