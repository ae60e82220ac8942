"""`climb region`: the table and JSON carry the models' regions; bad stances exit 2 with one line."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from models import equilibrium, stability
from planner.cli import main
from planner.stance import load_stance

STANCES = sorted((Path(__file__).parents[1] / "scenarios" / "stances").glob("*.toml"))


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
    path = Path(__file__).parents[1] / "scenarios" / "stances" / "stairs_liftoff.toml"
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
