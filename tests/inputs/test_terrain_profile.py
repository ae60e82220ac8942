"""Terrain from data: ``[terrain] profile = "file.csv"`` (planner/inputs/terrain_profile.py) from the CSV file to the
plan
file, its figure and its recording, and the shipped generated profile (scenarios/profiles/rocky_slope.py).

The simplified terrain is checked against the raw points by hand here (vertices are raw points, every raw point
within the tolerance of the polyline, segment friction the least of the raw pieces); a plan's profile is
recomputed on reading, so tampered plans are refused.
"""

import copy
import json
import math
import subprocess
import sys
from pathlib import Path

import jsonschema
import matplotlib.pyplot as plt
import numpy as np
import pytest
import rerun.chunk as rc

from planner import cli
from planner.base.errors import PlanFileError, ScenarioError
from planner.inputs.scenario import load_scenario
from planner.inputs.terrain_profile import profile_summary, read_profile
from planner.plan.document import schema_path
from planner.plan.reader import plan_from_dict, read_plan, scenario_from_dict
from tests.planning import scenario_path, solved
from viz import recording
from viz.plan_figure import PROFILE_POINTS, draw_plan

ROOT = Path(__file__).resolve().parents[2]
PROFILES = ROOT / "scenarios" / "profiles"
SHIPPED = PROFILES / "rocky_slope.csv"
TEST_SCENARIO = ROOT / "tests" / "data" / "profile_scenario.toml"
TOLERANCE = 0.015


def scenario_with(folder, terrain, csv_text=None, robot_clearance=(0.3, 0.1)):
    """A copy of rough_slope.toml in ``folder`` whose [terrain] table is ``terrain``, beside profile.csv."""
    text = scenario_path("rough_slope").read_text()
    start, end = text.index("[terrain]"), text.index("[robot]")
    text = text[:start] + "[terrain]\n" + terrain + "\n\n" + text[end:]
    text = text.replace("swings = 4", "swings = 1")
    text = text.replace("base_clearance = 0.3", f"base_clearance = {robot_clearance[0]}")
    text = text.replace("pad_clearance = 0.1", f"pad_clearance = {robot_clearance[1]}")
    path = folder / "scenario.toml"
    path.write_text(text)
    if csv_text is not None:
        (folder / "profile.csv").write_text(csv_text)
    return path


def zigzag_csv(columns="x,y,mu", mu=True):
    """rough_slope's first faces, sampled every 5 cm with a little noise: rows of x, y (and mu)."""
    rng = np.random.default_rng(5)
    corners = np.array([(0, 0), (0.9, 0.63), (1.6, 0.45), (2.45, 0.92), (3.25, 0.78)])
    x = np.round(np.arange(0, 3.26, 0.05), 2)
    y = np.interp(x, *corners.T) + rng.normal(0, 0.002, len(x))
    rows = [f"{a:.3f},{b:.4f}" + (f",{0.6 + 0.1 * math.sin(a):.3f}" if mu else "") for a, b in zip(x, y)]
    return columns + "\n" + "\n".join(rows) + "\n"


PROFILE_TERRAIN = 'profile = "profile.csv"\ntolerance = 0.015'


# --- the CSV file --------------------------------------------------------------------------------------------

def test_a_csv_file_gives_points_and_mu_in_any_column_order(tmp_path):
    path = tmp_path / "p.csv"
    path.write_text("# a scan\nmu, y ,x\n0.5,1.0,0.0\n\n0.6,1.5,0.1\n# end\n0.7,1.2,0.3\n")
    assert read_profile(path) == (((0.0, 1.0), (0.1, 1.5), (0.3, 1.2)), (0.5, 0.6, 0.7))
    path.write_text("x,y\n0,0\n1,1\n")
    assert read_profile(path) == (((0.0, 0.0), (1.0, 1.0)), None)


BAD_CSV = {
    "missing file": (None, "no such file"),
    "bad number": ("x,y\n0,0\n0.1,abc\n0.2,0\n", "line 3: column y must be a finite number, got 'abc'"),
    "not finite": ("x,y\n0,0\n0.1,nan\n", "line 3: column y must be a finite number, got 'nan'"),
    "non-increasing x": ("x,y\n0,0\n0.1,0\n0.1,0.2\n", "line 4: x = 0.1 does not increase from 0.1; x must "
                                                      "increase strictly"),
    "missing column": ("x,mu\n0,0.5\n1,0.5\n", "line 1: the header has no column 'y'"),
    "unknown column": ("x,y,z\n0,0,0\n1,1,1\n", "line 1: unknown column 'z'; allowed columns: x, y and optionally mu"),
    "no header": ("0,0\n1,1\n", "line 1: unknown column '0' (the first row must be a header)"),
    "twice": ("x,y,x\n0,0,0\n", "line 1: column 'x' appears twice"),
    "short row": ("x,y\n0,0\n1\n", "line 3: has 1 values, the header names 2 columns (x, y)"),
    "one row": ("x,y\n0,0\n", "has 1 data row(s); at least 2 are needed"),
    "negative mu": ("x,y,mu\n0,0,0.5\n1,1,-0.1\n", "line 3: mu must be >= 0, got -0.1"),
}


@pytest.mark.parametrize("case", BAD_CSV)
def test_a_bad_csv_file_is_one_error_naming_scenario_key_file_and_line(tmp_path, case):
    text, expected = BAD_CSV[case]
    path = scenario_with(tmp_path, PROFILE_TERRAIN + ("\nmu = 0.6" if text and "mu" not in text else ""), text)
    with pytest.raises(ScenarioError) as error:
        load_scenario(path)
    message = str(error.value)
    assert message.startswith(f"{path}: key 'terrain.profile': {tmp_path / 'profile.csv'}: "), message
    assert expected in message and "\n" not in message


@pytest.mark.parametrize("case", ["missing file", "bad number", "non-increasing x", "missing column"])
def test_climb_plan_exits_2_with_one_line_for_a_bad_csv(tmp_path, capsys, case):
    text, expected = BAD_CSV[case]
    path = scenario_with(tmp_path, PROFILE_TERRAIN + "\nmu = 0.6", text)
    assert cli.main(["plan", str(path), "-o", str(tmp_path / "plan.json")]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("climb: ") and "terrain.profile" in err and expected in err
    assert not (tmp_path / "plan.json").exists()


# --- the [terrain] keys ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("terrain, key, expected", [
    (PROFILE_TERRAIN + "\nvertices = [[0, 0], [1, 0]]", "terrain.segments", "give exactly one of 'vertices'"),
    ('segments = [[1.0, 30.0], [1.0, -30.0]]\nmu = 0.5\ntolerance = 0.01', "terrain.tolerance",
     "only applies with 'profile'"),
    ('profile = "profile.csv"', "terrain.tolerance", "is missing"),
    (PROFILE_TERRAIN + "\nrepeat = 2", "terrain.repeat", "only applies with 'segments'"),
    (PROFILE_TERRAIN + "\nstart = [0, 0]", "terrain.start", "only applies with 'segments'"),
    ('profile = "profile.csv"\ntolerance = 0', "terrain.tolerance", "must be a number > 0"),
    (PROFILE_TERRAIN + "\nmu = 0.6", "terrain.mu", "has a mu column; give friction there or here, not both"),
    (PROFILE_TERRAIN.replace("0.015", "0.1"), "terrain.tolerance",
     "must be < robot.pad_clearance = 0.1 m and robot.base_clearance = 0.3 m"),
])
def test_profile_keys_are_checked(tmp_path, terrain, key, expected):
    path = scenario_with(tmp_path, terrain, zigzag_csv())
    with pytest.raises(ScenarioError, match=f"key '{key}': .*{expected}"):
        load_scenario(path)


def test_without_a_mu_column_terrain_mu_is_required_and_used(tmp_path):
    path = scenario_with(tmp_path, PROFILE_TERRAIN, zigzag_csv("x,y", mu=False))
    with pytest.raises(ScenarioError, match="key 'terrain.mu': is missing"):
        load_scenario(path)
    path = scenario_with(tmp_path, PROFILE_TERRAIN + "\nmu = 0.55", zigzag_csv("x,y", mu=False))
    terrain = load_scenario(path).terrain
    assert terrain.profile.mu is None and set(terrain.mu) == {0.55}


def test_a_tolerance_as_large_as_the_base_clearance_is_refused(tmp_path):
    path = scenario_with(tmp_path, PROFILE_TERRAIN, zigzag_csv(), robot_clearance=(0.015, 0.1))
    with pytest.raises(ScenarioError, match="key 'terrain.tolerance': .*voids it; got 0.015 m"):
        load_scenario(path)


def test_the_terrain_is_the_simplified_profile(tmp_path):
    points, mu = read_profile(SHIPPED)
    terrain = load_scenario(TEST_SCENARIO).terrain
    profile = terrain.profile
    assert profile.path == "../../scenarios/profiles/rocky_slope.csv" and profile.tolerance == TOLERANCE
    assert profile.points == points and profile.mu == mu
    raw = np.array(points)
    kept = list(profile.kept)
    assert terrain.vertices == tuple(points[k] for k in kept) and kept[0] == 0 and kept[-1] == len(points) - 1
    for k, (a, b) in enumerate(zip(kept[:-1], kept[1:])):          # by hand: each raw piece min(mu_i, mu_i+1)
        assert terrain.mu[k] == min(min(mu[i], mu[i + 1]) for i in range(a, b))
        direction = (raw[b] - raw[a]) / np.linalg.norm(raw[b] - raw[a])
        offsets = raw[a:b + 1] - raw[a]
        assert np.abs(offsets[:, 0] * direction[1] - offsets[:, 1] * direction[0]).max() <= TOLERANCE   # to the line
    assert 0 < profile.error <= TOLERANCE


def test_the_summary_line_states_counts_tolerance_and_error():
    terrain = load_scenario(TEST_SCENARIO).terrain
    assert profile_summary(terrain) == (
        f"terrain: 651 profile points (../../scenarios/profiles/rocky_slope.csv) simplified to "
        f"{terrain.segment_count} segments at tolerance 15 mm, largest error {1000 * terrain.profile.error:.1f} mm")
    assert profile_summary(load_scenario(scenario_path("rough_slope")).terrain) is None


# --- the shipped profile -------------------------------------------------------------------------------------

def test_the_generator_reproduces_the_shipped_csv_byte_for_byte(tmp_path):
    out = tmp_path / "rocky_slope.csv"
    subprocess.run([sys.executable, str(PROFILES / "rocky_slope.py"), "--output", str(out)], check=True)
    assert out.read_bytes() == SHIPPED.read_bytes()


def test_a_failing_generator_run_leaves_no_file(tmp_path):
    code = ("import sys, runpy; ns = runpy.run_path(sys.argv[1]); "
            "ns['main'].__globals__['profile'] = lambda: 1 / 0; ns['main'](['--output', sys.argv[2]])")
    out = tmp_path / "rocky_slope.csv"
    result = subprocess.run([sys.executable, "-c", code, str(PROFILES / "rocky_slope.py"), str(out)],
                            capture_output=True, text=True)
    assert result.returncode != 0 and "ZeroDivisionError" in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_the_shipped_profile_looks_measured():
    points, mu = read_profile(SHIPPED)
    raw, mu = np.array(points), np.array(mu)
    assert len(raw) >= 600 and raw[0, 0] == 0.0 and np.allclose(np.diff(raw[:, 0]), 0.02)
    assert 12.5 <= raw[-1, 0] <= 13.5 and raw[-1, 1] - raw[0, 1] > 1.0          # about 13 m, a net rise
    assert 0.45 <= mu.min() and mu.max() <= 0.85
    residual = raw[2:, 1] - 2 * raw[1:-1, 1] + raw[:-2, 1]                     # second differences: noise
    assert 0.002 < np.median(np.abs(residual)) < 0.02
    terrain = load_scenario(TEST_SCENARIO).terrain
    lengths = np.linalg.norm(np.diff(np.array(terrain.vertices), axis=0), axis=1)
    assert 20 <= len(lengths) <= 80 and (lengths < 0.3).sum() >= 5 and (lengths >= 0.3).sum() >= 10


# --- the plan file ---------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def plan_file(tmp_path_factory):
    """The test scenario planned by climb plan (2 fixed swings on the shipped profile)."""
    out = tmp_path_factory.mktemp("plan") / "plan.json"
    assert cli.main(["plan", str(TEST_SCENARIO), "-o", str(out)]) == 0
    return out


def test_the_profile_round_trips_through_the_plan_file(plan_file):
    plan = read_plan(plan_file)
    assert plan.status == "optimal"
    assert scenario_from_dict(plan.scenario) == load_scenario(TEST_SCENARIO)     # profile, kept and error too


def test_the_plan_file_validates_against_the_schema(plan_file):
    validator = jsonschema.Draft202012Validator(json.loads(schema_path().read_text()))
    data = json.loads(plan_file.read_text())
    assert list(validator.iter_errors(data)) == []
    data["scenario"]["terrain"]["profile"]["kept"] = "all"
    assert list(validator.iter_errors(data))


def _moved_point(d):
    """Move a dropped raw point by 10 cm: the recomputed simplification keeps it, the stored vertices do not."""
    profile = d["scenario"]["terrain"]["profile"]
    dropped = next(i for i in range(len(profile["points"])) if i not in profile["kept"])
    profile["points"][dropped][1] += 0.1


TAMPERED = {
    "a vertex moved": (lambda d: d["scenario"]["terrain"]["vertices"][3].__setitem__(1, 0.5),
                       "scenario.terrain.vertices", "must be the .* points of terrain.profile kept by Douglas-Peucker"),
    "a raw point moved": (_moved_point, "scenario.terrain.profile.kept", "must be the .* indices Douglas-Peucker keeps"),
    "a kept index dropped": (lambda d: d["scenario"]["terrain"]["profile"]["kept"].pop(2),
                             "scenario.terrain.profile.kept", "must be the .* indices"),
    "the error understated": (lambda d: d["scenario"]["terrain"]["profile"].update(error=0.001),
                              "scenario.terrain.profile.error", "must be the largest distance"),
    "a friction raised": (lambda d: d["scenario"]["terrain"]["mu"].__setitem__(0, 0.9),
                          "scenario.terrain.mu", "must be, per segment, the least mu of the profile points"),
    "x not increasing": (lambda d: d["scenario"]["terrain"]["profile"]["points"][5].__setitem__(0, 0.0),
                         "scenario.terrain.profile", "point 5: x must increase strictly"),
}


@pytest.mark.parametrize("case", TAMPERED)
def test_a_tampered_profile_plan_is_refused(plan_file, case):
    edit, field, expected = TAMPERED[case]
    data = json.loads(plan_file.read_text())
    edit(data)
    with pytest.raises(PlanFileError, match=f"field '{field}': {expected}"):
        plan_from_dict(data, source="plan.json")


def test_a_plan_without_a_profile_key_still_reads(plan_file):
    """Plans written before terrain profiles have no terrain.profile: the terrain is the vertices alone."""
    data = json.loads(plan_file.read_text())
    del data["scenario"]["terrain"]["profile"]
    assert plan_from_dict(copy.deepcopy(data)).scenario["terrain"]["vertices"] == data["scenario"]["terrain"][
        "vertices"]


# --- figure and recording ----------------------------------------------------------------------------------------

def test_the_figure_draws_the_raw_points_and_states_the_error(plan_file):
    plan = read_plan(plan_file)
    profile = plan.scenario["terrain"]["profile"]
    fig, ax = plt.subplots()
    try:
        draw_plan(plan, ax)
        dots = [line for line in ax.get_lines() if line.get_gid() == PROFILE_POINTS]
        assert len(dots) == 1 and dots[0].get_linestyle() == "None"
        assert np.array_equal(np.column_stack(dots[0].get_data()), np.array(profile["points"]))
        assert dots[0].get_label() == (f"measured points, largest error {1000 * profile['error']:.1f} mm from the "
                                       f"polyline (tolerance 15 mm)")
        assert dots[0].get_label() in [text.get_text() for text in ax.get_legend().get_texts()]
    finally:
        plt.close(fig)


def test_a_figure_without_a_profile_has_no_dots():
    fig, ax = plt.subplots()
    try:
        draw_plan(solved("zigzag_30")[1], ax)
        assert not [line for line in ax.get_lines() if line.get_gid() == PROFILE_POINTS]
    finally:
        plt.close(fig)


def test_the_recording_logs_the_raw_points_under_the_terrain(plan_file, tmp_path):
    """Those in the view's frame (the terrain stops at it), as read."""
    plan = read_plan(plan_file)
    path = recording.write_rrd(plan, tmp_path / "plan.rrd")
    reader = rc.RrdReader(str(path))
    chunks = [c for c in reader.stream() if str(c.entity_path).lstrip("/") == recording.TERRAIN_POINTS]
    assert len(chunks) == 1 and chunks[0].is_static
    positions = chunks[0].to_record_batch().column("Points2D:positions").to_pylist()
    points = np.array(plan.scenario["terrain"]["profile"]["points"], dtype=float)
    box = recording.view_box(plan)
    inside = points[(box.xmin <= points[:, 0]) & (points[:, 0] <= box.xmax)]
    assert 0 < len(inside) < len(points)
    assert np.array_equal(np.array(positions[0], dtype=float), inside.astype(np.float32))
