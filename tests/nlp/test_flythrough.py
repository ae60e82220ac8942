"""The fly-through timing (`planner.plan.timing.optimal`): rests where the model needs them, blends, the time law, and
`climb verify` failing where it must.

The independent references: the closed-form bang-bang time of a straight rest-to-rest motion under one
acceleration interval, toppra's time-optimal parameterisation of the same blended path under the same box
(`tests/plan/test_timing_toppra.py` writes the box from Newton-Euler), and the exact rolling potential of the swing
stance (`tests/models/test_tilted_sliding.py`).
"""

import dataclasses
import json
import math

import numpy as np
import pytest

from planner import cli
from planner.inputs.scenario import load_scenario
from planner.nlp.solve import solve
from planner.plan.document import plan_from_solution
from planner.plan.motion import intervals
from planner.plan.timing import time_plan
from planner.plan.timing.topp import Rows, time_optimal
from tests.planning import played_faster, scenario_path, solved
from tests.sample_columns import sample_columns, set_sample_columns


@pytest.fixture(scope="module")
def default():
    return solved("zigzag_30")[1]


def test_the_default_plan_rests_only_at_liftoff_touchdown_and_its_ends(default):
    samples, motions = default.trajectory["samples"], intervals(default)
    rests = {0, len(motions)} | {k for k, m in enumerate(motions) if m.rests[0]} | \
            {k + 1 for k, m in enumerate(motions) if m.rests[1]}
    blends = default.timing["blends"]
    assert all(blends[k] == 0 for k in rests)
    flown = [k for k in range(1, len(motions)) if k not in rests]
    assert flown and all(blends[k] > 0 for k in flown)          # every other knot of the default plan is blended
    for k in range(len(motions) + 1):
        at = np.flatnonzero(np.isclose(samples.s, k, rtol=0, atol=1e-12))
        speeds = np.abs(samples.s_dot[at]) if len(at) else np.interp([k], samples.s, np.abs(samples.s_dot))
        assert (speeds.max() == 0) == (k in rests), k
    # the blends change the path: a blended knot is not visited, its corner is cut by at most a quarter of it
    configurations = [np.vstack([m.base[0], m.pads[0]]) for m in motions] + [np.vstack([motions[-1].base[1],
                                                                                     motions[-1].pads[1]])]
    positions = samples.positions
    for k in flown:
        nearest = np.abs(positions - configurations[k]).max(axis=(1, 2)).min()
        corner = configurations[k - 1] - 2 * configurations[k] + configurations[k + 1]
        assert 0 < nearest <= blends[k] * np.abs(corner).max() / 4 + 1e-9


def test_fly_through_is_at_most_0_6_of_stop_and_go_on_the_same_path_and_budget(default):
    scenario = load_scenario(scenario_path("zigzag_30"))
    stop = dataclasses.replace(scenario, timing=dataclasses.replace(scenario.timing, profile="stop-and-go"))
    fly, slow = time_plan(default, scenario)[0]["total"], time_plan(default, stop)[0]["total"]
    assert fly <= 0.6 * slow


def test_a_straight_rest_to_rest_motion_takes_the_bang_bang_time():
    """One cell-free check of the time law: u in [-d, a] on s in [0, 1] (constant rows) from rest to rest takes
    sqrt(2 (a + d) / (a d)); the grid is fine, the profile exact up to its discretisation."""
    for a, d in ((2.0, 2.0), (3.0, 0.5), (0.2, 5.0)):
        grid = np.linspace(0.0, 1.0, 401)
        n = len(grid) - 1
        alpha = np.tile(np.array([1.0, -1.0]), (n, 2, 1))       # u <= a, -u <= d
        rows = Rows(alpha=alpha, beta=np.zeros_like(alpha), gamma=np.tile(np.array([a, d]), (n, 2, 1)))
        x, u = time_optimal(grid, rows)
        total = np.sum(2 * np.diff(grid) / (np.sqrt(x[:-1]) + np.sqrt(x[1:])))
        assert total == pytest.approx(math.sqrt(2 * (a + d) / (a * d)), rel=1e-3)
        assert u.max() == pytest.approx(a) and u.min() == pytest.approx(-d)


def test_the_default_plan_played_faster_fails_its_budget_naming_phase_and_time(default, tmp_path, capsys):
    data = default.to_dict()
    good = tmp_path / "good.json"
    good.write_text(json.dumps(data))
    assert cli.main(["verify", str(good)]) == 0
    fast = tmp_path / "fast.json"
    fast.write_text(json.dumps(played_faster(data, 1 / 1.5)))
    assert cli.main(["verify", str(fast)]) == 1
    out = capsys.readouterr().out
    assert "inertial_budget" in out and "t = " in out and "outside the box" in out


def test_a_forged_time_law_is_refused(default, tmp_path, capsys):
    """Samples moved in time but not along their law: s_dot no longer integrates to s."""
    data = default.to_dict()
    columns = sample_columns(data)
    columns["s_dot"][50:60] *= 1.1
    set_sample_columns(data, columns)
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(data))
    assert cli.main(["verify", str(path)]) == 1
    assert "do not follow the stored path acceleration" in capsys.readouterr().out


def test_a_blend_larger_than_its_geometry_allows_is_refused(default, tmp_path, capsys):
    """A corner whose blend the planner shrank: its largest blend fails the exact geometry
    (`planner.plan.timing.blends.blend_failures`), and a plan file that claims it is rejected."""
    data = default.to_dict()
    shrunk = [k for k, b in enumerate(data["timing"]["blends"]) if 0 < b < 0.4]
    assert shrunk
    data["timing"]["blends"][shrunk[0]] = 0.4
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(data))
    assert cli.main(["verify", str(path)]) == 1
    assert "blend_geometry" in capsys.readouterr().out


def test_a_plan_robust_only_at_rest_slides_too_far_while_it_moves(tmp_path, capsys):
    """The must-show: the quasi-static plan (no inertial budget: the external part is the whole box, so the NLP's
    sliding cone is Lemma 6.2's), timed with half the box as inertial budget, stays inside the box at every
    sample, yet its swings rock out of the cone tilted by their inertial wrench: verify names the swing, the
    time and the amount. The plan planned with the budget passes (`default`)."""
    scenario = load_scenario(scenario_path("zigzag_30"))
    still = dataclasses.replace(scenario, external=scenario.disturbance)
    plan = plan_from_solution(solve(still))
    assert plan.timing["total"] is None                         # no budget: untimed
    timing, trajectory = time_plan(plan, scenario)              # the shipped budget: half the box
    data = dataclasses.replace(plan, scenario=scenario.to_dict(), timing=timing, trajectory=trajectory,
                               status="optimal").to_dict()
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(data))
    assert cli.main(["verify", str(path)]) == 1
    out = capsys.readouterr().out
    sliding = [line for line in out.splitlines() if "dynamic_sliding" in line]
    assert sliding and "swing of leg" in out and "t = " in out and "outside Lemma 6.2's cone" in out, out
    assert not [line for line in out.splitlines() if "inertial_budget" in line]   # inside the box all along


def test_the_stored_peaks_and_reserve_are_recomputed(default, tmp_path, capsys):
    data = default.to_dict()
    reserve = data["timing"]["reserve"]
    assert reserve["p"] >= 0.025 - 1e-9 and reserve["q"] >= 0.01 - 1e-9   # at least the external part
    data["timing"]["peaks"]["pad_speed"] *= 0.5
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(data))
    assert cli.main(["verify", str(path)]) == 1
    assert "timing.peaks.pad_speed" in capsys.readouterr().out
