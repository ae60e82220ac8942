"""climb region: the table (in words) and JSON carry the models' regions; bad stances exit 2 with one line."""

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from models import equilibrium, stability
from planner.cli import main
from planner.commands.region import _linear, compute_regions, describe_region
from planner.inputs.stance import load_stance

STANCES_DIR = Path(__file__).parents[2] / "scenarios" / "stances"
STANCES = sorted(STANCES_DIR.glob("*.toml"))


@pytest.mark.parametrize("path", STANCES, ids=lambda p: p.stem)
def test_json_reports_the_regions_of_the_stance(path, capsys):
    assert main(["region", str(path), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    stance = load_stance(path)
    strip = equilibrium.feasible_region(stance.contacts, stance.wrench)
    for key, value in (("tau_min", strip.tau_min), ("tau_max", strip.tau_max)):
        assert report["strip"][key] == (pytest.approx(value) if math.isfinite(value) else None)
    stable = stability.stable_region(stance.contacts)
    assert report["stable"]["kind"] == stable.kind
    robust = equilibrium.robust_region(stance.contacts, stance.box)
    if report["robust"]["vertices"] is not None:
        # Every reported vertex is in the robust region (on its boundary).
        assert robust.contains(report["robust"]["vertices"]).all()


def test_infinite_bounds_are_written_as_null(tmp_path, capsys):
    stance = tmp_path / "floor_and_ceiling.toml"
    stance.write_text("[[contacts]]\npoint = [0, 0]\nnormal = [0, 1]\nmu = 0.0\n"
                      "[[contacts]]\npoint = [1, 0]\nnormal = [0, 1]\nmu = 0.0\n"
                      "[[contacts]]\npoint = [2, 1]\nnormal = [0, -1]\nmu = 0.0\n")
    assert main(["region", str(stance), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["strip"]["tau_max"] is None or report["strip"]["tau_min"] is None


def test_table_names_each_region(capsys):
    assert main(["region", str(STANCES[0])]) == 0
    out = capsys.readouterr().out
    for heading in ("frictional strip R(w)", "robust region R(W)", "frictionless equilibrium E", "stable region E^S"):
        assert heading in out


def test_bad_stance_exits_2_with_one_line_and_no_traceback(tmp_path):
    stance = tmp_path / "bad.toml"
    stance.write_text("[[contacts]]\npoint = [0, 0]\nnormal = [0, 1]\nmu = -1\n")
    result = subprocess.run([sys.executable, "-m", "planner.cli", "region", str(stance)],
                            capture_output=True, text=True)
    assert result.returncode == 2
    assert result.stdout == ""
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
    assert str(stance) in result.stderr and "'contacts[0].mu'" in result.stderr


def test_strong_equilibrium_of_the_stairs_liftoff_names_the_pivot_about_the_tread(capsys):
    """The reported weak-only mode is checked from first principles: with the riser pad off, the body pivots
    about the sticking tread pad, the riser pad lifts off, and the tread reaction stays in its cone."""
    path = Path(__file__).parents[2] / "scenarios" / "stances" / "stairs_liftoff.toml"
    assert main(["region", str(path), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)["strong_equilibrium"]
    stance = load_stance(path)
    riser, tread = stance.contacts
    com = np.array(stance.com)
    rho2 = np.mean([np.sum((np.array(c.point) - com) ** 2) for c in stance.contacts])   # the default inertia
    for vertex in report["vertices"]:
        assert vertex["weak"]
        force = np.array([vertex["p"], -1.0])                         # weight-relative, M = g = 1
        arm = com - np.array(tread.point)
        moment = arm[0] * force[1] - arm[1] * force[0] + vertex["q"]  # about the tread pad
        alpha = moment / (rho2 + arm @ arm)                            # I about the pad = I + M |arm|^2
        riser_arm = np.array(riser.point) - np.array(tread.point)
        lifts = np.array(riser.normal) @ (alpha * np.array([-riser_arm[1], riser_arm[0]])) > 0
        acceleration = alpha * np.array([-arm[1], arm[0]])             # of the COM, pivoting about the pad
        reaction = acceleration - force
        normal, tangent = reaction @ np.array(tread.normal), abs(reaction @ np.array(tread.tangent))
        pivots = lifts and normal >= 0 and tangent <= tread.mu * normal
        assert (["separate", "stick"] in vertex["modes"]) == pivots
        assert vertex["strong"] == (not vertex["modes"])
    assert {v["strong"] for v in report["vertices"]} == {True, False}


def test_a_block_on_the_floor_is_strongly_held(tmp_path, capsys):
    stance = tmp_path / "block.toml"
    stance.write_text("[[contacts]]\npoint = [-0.3, 0]\nnormal = [0, 1]\nmu = 0.5\n"
                      "[[contacts]]\npoint = [0.3, 0]\nnormal = [0, 1]\nmu = 0.5\n"
                      "[box]\np = [-0.1, 0.1]\nq = [-0.02, 0.02]\n[com]\npoint = [0.05, 0.4]\n")
    assert main(["region", str(stance)]) == 0
    out = capsys.readouterr().out
    assert out.count("strong: only the static response can start") == 4


# --- the table in words ---------------------------------------------------------------------------------------

NEGATIVE_ZERO = re.compile(r"(?<![\w.])-0(\.0*)?(?![\w.])")        # "-0", "-0.0000", not "-0.5" or "-0.05"
INTERNAL_NAMES = ("half_line", "half_plane", "x_interval", "y_max", "None")


@pytest.mark.parametrize("path", STANCES, ids=lambda p: p.stem)
def test_table_has_no_negative_zero_and_no_internal_names(path, capsys):
    assert main(["region", str(path)]) == 0
    out = capsys.readouterr().out
    assert NEGATIVE_ZERO.search(out) is None, out
    for name in INTERNAL_NAMES:
        assert name not in out, name
    report = compute_regions(load_stance(path))
    for region, heading in ((report["equilibrium"], "frictionless equilibrium E"), (report["stable"], "stable region")):
        [line] = [line for line in out.splitlines() if line.startswith(heading)]
        assert line.endswith(describe_region(region))


def test_the_two_pads_stance_reads_as_a_half_line_and_plain_inequalities(capsys):
    """two_pads_flat used to print "-1 x + -0 y <= 0.387081" and "half_line"."""
    assert main(["region", str(STANCES_DIR / "two_pads_flat.toml")]) == 0
    out = capsys.readouterr().out
    assert "unbounded: the COM may be anywhere with -x <= 0.387081 and x <= 0.163378" in out
    assert "stable region E^S, Rimon et al. Sec. V: a vertical half-line, COM x = -0.133976 m and y < 0.633726 m" in out
    assert "frictionless equilibrium E, Rimon et al. Prop. 5.1: a vertical line, COM x = -0.133976 m" in out


def test_a_symmetric_v_prints_zero_not_rounding_noise(capsys):
    assert main(["region", str(STANCES_DIR / "v_terrain.toml")]) == 0
    out = capsys.readouterr().out
    assert "(0, -0.4663)" in out and "e-17" not in out and "COM x = 0 m" in out


@pytest.mark.parametrize("a, b, text", [((-1.0, -0.0), 0.387081, "-x <= 0.387081"),
                                        ((0.5, -2.0), 1.0, "0.5 x - 2 y <= 1"),
                                        ((0.0, 1.0), -0.0, "y <= 0"), ((-0.25, 1.0), 2.0, "-0.25 x + y <= 2"),
                                        ((1e-15, 0.0), 3.0, "0 <= 3")])
def test_half_planes_as_inequalities(a, b, text):
    assert _linear(a, b) == text


@pytest.mark.parametrize("region, text", [
    ({"kind": "empty", "empty": True, "note": "the normals do not span"},
     "empty: no COM position (the normals do not span)"),
    ({"kind": "line", "empty": False, "x_interval": [-0.0, -0.0]}, "a vertical line, COM x = 0 m"),
    ({"kind": "half_line", "empty": False, "x_interval": [1.1, 1.1], "y_max": 3.0},
     "a vertical half-line, COM x = 1.1 m and y < 3 m"),
    ({"kind": "strip", "empty": False, "closed": True, "x_interval": [0.5, 1.5]},
     "a vertical strip, COM x in [0.5, 1.5] m"),
    ({"kind": "strip", "empty": False, "closed": False, "x_interval": [0.5, 1.5]},
     "a vertical strip, COM x in (0.5, 1.5) m"),
    ({"kind": "half_plane", "empty": False, "closed": True, "x_interval": [None, 2.0]},
     "a half-plane, COM x <= 2 m"),
    ({"kind": "half_plane", "empty": False, "closed": False, "x_interval": [-1.0, None]},
     "a half-plane, COM x > -1 m"),
    ({"kind": "plane", "empty": False, "x_interval": [None, None]}, "the whole plane: any COM position"),
], ids=lambda value: value["kind"] + str(value.get("closed", "")) if isinstance(value, dict) else "")
def test_every_kind_of_region_in_words(region, text):
    assert describe_region(region) == text


@pytest.mark.parametrize("text, key, hint", [
    ("[[contacts]]\npoint = [0, 0]\nnromal = [0, 1]\nmu = 0.5\n", "contacts[0].nromal", "did you mean 'normal'?"),
    ("[[contact]]\npoint = [0, 0]\nnormal = [0, 1]\nmu = 0.5\n", "contact", "did you mean 'contacts'?"),
    ("[[contacts]]\npoint = [0, 0]\nnormal = [0, 1]\nmu = 0.5\n[box]\np = [0, 0]\nqq = [0, 0]\n", "box.qq",
     "did you mean 'q'?"),
    ("[[contacts]]\npoint = [0, 0]\nnormal = [0, 1]\nmu = 0.5\n[com]\npoint = [0, 1]\nradius = 0.3\n", "com.radius",
     "allowed keys: point, radius_of_gyration"),
])
def test_a_misspelt_stance_key_is_named_not_reported_as_a_missing_one(tmp_path, capsys, text, key, hint):
    stance = tmp_path / "typo.toml"
    stance.write_text(text)
    assert main(["region", str(stance)]) == 2
    err = capsys.readouterr().err
    assert f"'{key}'" in err and hint in err and err.count("\n") == 1
