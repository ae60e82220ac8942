"""Scenario files: every shipped one loads; every bad one ends in one ScenarioError naming file and key."""

import dataclasses
import math
import re
from pathlib import Path

import pytest

from planner.base.errors import ScenarioError
from planner.golden import scenario_paths
from planner.inputs.scenario import Foothold, Gait, Robot, load_scenario

ZIGZAG = Path(__file__).resolve().parents[2] / "scenarios" / "zigzag_30.toml"


@pytest.fixture
def variant(tmp_path):
    """Write the default scenario with ``old`` replaced by ``new`` (regex) and return its path."""
    def _variant(old, new, count=1):
        text, replaced = re.subn(old, new, ZIGZAG.read_text(), count=count, flags=re.M)
        assert replaced, f"pattern {old!r} not in zigzag_30.toml"
        path = tmp_path / "variant.toml"
        path.write_text(text)
        return path
    return _variant


@pytest.mark.parametrize("path", scenario_paths(), ids=lambda p: p.stem)
def test_every_shipped_scenario_loads(path):
    scenario = load_scenario(path)
    assert scenario.name == path.stem
    assert len(scenario.swing_targets()) == (scenario.gait.swings or 0)      # a [goal]: chosen by the search
    assert (scenario.gait.swings is None) == (scenario.goal is not None)
    assert scenario.to_dict()["name"] == path.stem


def test_default_is_section_vi_c():
    """Sec. VI-C: 1 m segments at +-30 deg, 10 kg base, 1 kg pads, 2.5 m pads, 0.2 m tolerance."""
    s = load_scenario(ZIGZAG)
    terrain = s.terrain_model
    assert all(terrain.length(i) == pytest.approx(1.0) for i in range(terrain.segment_count))
    assert {round(math.degrees(terrain.angle(i)), 9) for i in range(terrain.segment_count)} == {30.0, -30.0}
    assert (s.robot.base_mass, s.robot.pad_mass, s.robot.pad_radius) == (10.0, 1.0, 2.5)
    assert s.stability.sliding_tolerance == 0.2
    # one full cycle: two swings, each rear leg to the front, ending one terrain period ahead
    assert s.swing_targets() == [(0, 3), (1, 4)]


def test_steps_override_and_its_errors(tmp_path):
    assert load_scenario(ZIGZAG, swings=5).gait.swings == 5
    with pytest.raises(ScenarioError, match=r"zigzag_30.toml: key 'gait.swings': .*only 8 segments.*--steps 7"):
        load_scenario(ZIGZAG, swings=7)


@pytest.mark.parametrize("old, new, message", [
    (r"^base_mass = 10.0", "base_mass = -1", r"key 'robot.base_mass': must be a number > 0, got -1"),
    (r"^base_mass = 10.0", 'base_mass = "heavy"', r"key 'robot.base_mass': must be a number > 0, got 'heavy'"),
    (r"^reach = \[0.3, 1.8\]", "reach = [1.8, 0.3]", r"key 'robot.reach': must be \[lo, hi\] with lo <= hi"),
    (r"^pad_radius = 2.5", "pad_radius = 2.5\nlegs = 4", r"key 'robot.legs': must be 3"),
    (r"^foothold_margin = 0.2", "foothold_margn = 0.2", r"key 'robot.foothold_margn': is not a known key; did you mean 'foothold_margin'"),
    (r"segment = 2, s = 0.5", "segment = 9, s = 0.5", r"key 'start.footholds\[2\].segment': must be a segment index in \[0, 7\]"),
    (r"segment = 2, s = 0.5", "segment = 2, s = 0.95", r"key 'start.footholds\[2\].s': must lie on segment 2 .* in \[0.2, 0.8\] m"),
    (r"^footholds = .*", "footholds = [{ segment = 0, s = 0.5 }, { segment = 2, s = 0.5 }, { segment = 4, s = 0.5 }]",
     r"key 'start.footholds': the normals of segments \[0, 2, 4\] do not positively span the vertical"),
    (r"^footholds = .*", "footholds = [{ segment = 0, s = 0.5 }, { segment = 1, s = 0.5 }, { segment = 5, s = 0.5 }]",
     r"key 'start.footholds': no base position is within robot.reach\[1\] = 1.8 m of all three pads"),
    (r"^order = \[0, 1, 2\]", "order = [0, 3]", r"key 'gait.order': must be a non-empty list of leg indices in \[0, 2\]"),
    (r"^order = \[0, 1, 2\]", "order = [0, 1, 2]\ntargets = [3]", r"key 'gait.targets': needs a target segment for each of the 2 swings"),
    (r"^order = \[0, 1, 2\]", "order = [0, 1, 2]\ntargets = [3, 12]", r"key 'gait.targets\[1\]': must be a segment index in \[0, 7\], got 12"),
    (r"^mu = 0.5", "mu = [0.5, 0.5, 0.5]", r"key 'terrain.mu': needs a single number or one value per segment \(2\), got 3"),
    (r"^mu = 0.5", "mu = -0.1", r"key 'terrain.mu': must be a number >= 0"),
    (r"^segments = .*", "segments = [[1.0, 30.0], [0.0, -30.0]]", r"key 'terrain.segments\[1\]': length must be > 0 m"),
    (r"^segments = .*", "segments = [[1.0, 30.0], [1.0, 95.0]]", r"key 'terrain.segments\[1\]': angle must be in \(-90, 90\) deg"),
    (r"^segments = .*", "vertices = [[0, 0], [1, 0]]\nsegments = [[1.0, 30.0]]", r"key 'terrain.segments': give exactly one of"),
    (r"^p = \[-0.05, 0.05\]", "p = [0.05, -0.05]", r"key 'disturbance.p': must be \[lo, hi\] with lo <= hi"),
    (r"^sliding_tolerance = 0.2", "sliding_tolerance = 0", r"key 'stability.sliding_tolerance': must be a number > 0"),
    (r"^stance = 4", "stance = 1", r"key 'knots.stance': must be an integer in \[2, 50\], got 1"),
    (r"^swing = 5", "swing = 2.5", r"key 'knots.swing': must be an integer in \[2, 50\], got 2.5"),
    (r"^smoothness = 0.1", "smoothness = -1", r"key 'cost.smoothness': must be a number >= 0"),
    (r"^repeat = 4", "repeat = 100000000", r"key 'terrain.repeat': must be an integer in \[1, 10000\], got 100000000"),
    (r"^repeat = 4", "repeat = 6000", r"key 'terrain.repeat': 2 segments repeated 6000 times make 12000; at most 10000"),
    (r"^stance = 4", "stance = 100000", r"key 'knots.stance': must be an integer in \[2, 50\], got 100000"),
    (r"^swings = 2", "swings = 301", r"key 'gait.swings': must be an integer in \[1, 300\], got 301"),
    (r"^foothold_margin = 0.2", "foothold_margin = 0.6",
     r"key 'robot.foothold_margin': must be < half the length of segment 0 \(1 m\)"),
    (r"^\[cost\]", "[costs]", r"key 'costs': is not a known key; did you mean 'cost'"),
])
def test_bad_values_name_file_key_and_what_is_allowed(variant, old, new, message):
    path = variant(old, new)
    with pytest.raises(ScenarioError, match=re.escape(str(path)) + ": " + message):
        load_scenario(path)


def test_plan_size_is_capped(tmp_path):
    """A plan too large to build in reasonable time and memory is refused up front, also through --steps."""
    text = ZIGZAG.read_text()
    for old, new in (("repeat = 4", "repeat = 100"), ("stance = 4", "stance = 20")):
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "huge.toml"
    path.write_text(text)
    assert load_scenario(path).gait.swings == 2
    with pytest.raises(ScenarioError, match=re.escape(str(path)) + r": key 'gait.swings': 120 swings with "
                       r"knots.stance = 20 and knots.swing = 5 make 3020 knots; at most 3000 are allowed "
                       r"\(with --steps 120\)"):
        load_scenario(path, swings=120)


def test_missing_section_and_missing_key(variant):
    with pytest.raises(ScenarioError, match=r"variant.toml: key 'knots': is missing"):
        load_scenario(variant(r"^\[knots\]\nstance = 4\nswing = 5\n", ""))
    with pytest.raises(ScenarioError, match=r"variant.toml: key 'robot.pad_mass': is missing"):
        load_scenario(variant(r"^pad_mass = .*\n", ""))


def test_unreadable_files(tmp_path):
    with pytest.raises(ScenarioError, match="no such file"):
        load_scenario(tmp_path / "absent.toml")
    broken = tmp_path / "broken.toml"
    broken.write_text("[robot\nbase_mass = 1")
    with pytest.raises(ScenarioError, match=r"broken.toml: is not valid TOML"):
        load_scenario(broken)


def test_dataclasses_validate_on_construction():
    """The frozen dataclasses check themselves, also when built in code (no file involved)."""
    with pytest.raises(ScenarioError, match=r"key 'robot.reach'"):
        Robot(base_mass=1, pad_mass=1, pad_radius=0, reach=(1.0, 0.5), base_clearance=0, pad_clearance=0,
              foothold_margin=0)
    with pytest.raises(ScenarioError, match=r"key 'gait.swings'"):
        Gait(swings=0, order=(0, 1, 2))
    scenario = load_scenario(ZIGZAG)
    with pytest.raises(dataclasses.FrozenInstanceError):
        scenario.name = "x"
    with pytest.raises(ScenarioError, match=r"key 'start.footholds\[0\].s'"):
        dataclasses.replace(scenario, start=(Foothold(0, 5.0),) + scenario.start[1:])
