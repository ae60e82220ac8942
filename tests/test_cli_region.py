"""`climb region`: the table and JSON carry the models' regions; bad stances exit 2 with one line."""

import json
import math
import subprocess
import sys
from pathlib import Path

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
