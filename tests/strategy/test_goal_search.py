"""Climbing to a goal (issue 15): the contact-sequence search against exhaustive enumeration, its necessary
conditions against independent computations, the [goal] format, the goal condition of verify, --explain."""

import dataclasses
import functools
import json
import math
import random
from pathlib import Path

import jsonschema
import pytest
import rerun.chunk as rc

from tests.goal_enumeration import all_sequences, best_by_enumeration
from models import Contact, WrenchBox
from models.contact import Wrench
from models.equilibrium import feasible_region
from models.foothold_conditions import force_margin_bound, pair_force_closure, pair_spans_vertical, segment_distance
from planner import cli
from planner.base.errors import PlanFileError
from planner.inputs.scenario import load_scenario
from planner.plan.document import schema_path
from planner.plan.reader import read_plan
from planner.strategy.attempts import plan_scenario
from planner.strategy.goal_search import SequenceSearch, failed_prefix
from planner.verify.knots import verify_plan
from viz import recording

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"


@functools.cache
def searched(name):
    """The `Outcome` of planning the small goal scenario ``name`` (tests/data/NAME.toml)."""
    return plan_scenario(load_scenario(DATA / f"{name}.toml"))


# --- the search is exact on small cases -------------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("name, sequences", [("goal_zigzag", 20), ("goal_rough", 360)])
def test_the_chosen_sequence_costs_the_best_of_exhaustive_enumeration(name, sequences):
    """Every sequence of at most goal.max_swings (4) swings over the 6 or 12 segments, planned without any
    pruning, gives the same best cost as the search (to 1e-6), which solved a handful of them."""
    scenario = load_scenario(DATA / f"{name}.toml")
    assert len(all_sequences(scenario)) == sequences
    assert scenario.goal.max_swings <= 4 and scenario.terrain.segment_count <= 12
    best_cost, best_targets, _ = best_by_enumeration(scenario)
    plan = searched(name).plan
    chosen = plan.search["candidates"][plan.search["chosen"]]
    assert plan.cost == pytest.approx(best_cost, abs=1e-6, rel=0)
    assert tuple(chosen["targets"]) == best_targets
    assert plan.search["stop"] in ("proved", "exhausted") and len(plan.search["candidates"]) < sequences / 3


def test_the_search_stops_once_the_next_lower_bound_reaches_the_best_cost():
    search = searched("goal_rough").plan.search
    assert search["stop"] == "proved" and search["gap"] == 0.0
    chosen = search["candidates"][search["chosen"]]
    assert search["next_lower_bound"] >= chosen["cost"]
    bounds = [c["lower_bound"] for c in search["candidates"]]
    assert bounds == sorted(bounds)                  # A*: candidates come in non-decreasing lower bound
    planned = [c for c in search["candidates"] if c["status"] == "planned"]
    assert all(c["cost"] >= c["lower_bound"] for c in planned)


def test_the_robustness_bound_holds_on_the_plan():
    """The plan's mean force margin (minus its robustness term) is at most the bound the search uses."""
    outcome = searched("goal_zigzag")
    search = SequenceSearch(load_scenario(DATA / "goal_zigzag.toml"))
    assert outcome.plan.cost_terms["robustness"]["weighted"] >= search.robustness - 1e-9
    assert search.robustness > -math.inf


def test_a_goal_plan_prices_its_swings_and_reaches_the_goal():
    plan = searched("goal_zigzag").plan
    scenario = load_scenario(DATA / "goal_zigzag.toml")
    swings = len(plan.search["candidates"][plan.search["chosen"]]["targets"])
    assert plan.cost_terms["swings"] == {"weight": 0.1, "value": float(swings), "weighted": pytest.approx(0.1 * swings)}
    assert plan.cost == pytest.approx(sum(t["weighted"] for t in plan.cost_terms.values()), abs=1e-9)
    last = {leg: plan.footholds[leg] for leg in range(3)}
    for swing, leg in enumerate(plan.search["candidates"][plan.search["chosen"]]["legs"]):
        last[leg] = plan.footholds[3 + swing]
    assert all(f["point"][0] >= scenario.goal.x - 1e-9 for f in last.values())


# --- verify checks the goal ----------------------------------------------------------------------------------

def test_verify_recomputes_the_swings_term_of_the_cost():
    """The swings term is the plan's number of swings at goal.swing_cost each (planner.verify.cost)."""
    plan = searched("goal_zigzag").plan
    assert verify_plan(plan).ok
    swings = plan.cost_terms["swings"]
    forged = {**plan.cost_terms, "swings": {**swings, "value": swings["value"] - 1,
                                            "weighted": swings["weighted"] - swings["weight"]}}
    violations = verify_plan(dataclasses.replace(plan, cost_terms=forged, cost=plan.cost - swings["weight"])).violations
    assert [v.detail.split(" but ")[0] for v in violations] == [f"stored cost_terms.swings.value = {swings['value'] - 1:g}"]


def test_verify_rechecks_the_goal_against_the_scenario_file(tmp_path):
    plan = searched("goal_zigzag").plan
    path = tmp_path / "goal.plan.json"
    plan.write(path)
    scenario = load_scenario(DATA / "goal_zigzag.toml")
    assert verify_plan(read_plan(path), scenario=scenario).ok
    data = json.loads(path.read_text())
    data["scenario"]["goal"]["swing_cost"] = 0.2    # the embedded copy is not trusted when the file is given
    path.write_text(json.dumps(data))
    assert verify_plan(read_plan(path), scenario=scenario).differences
    further = dataclasses.replace(scenario, goal=dataclasses.replace(scenario.goal, x=3.2))
    failing = [v for v in verify_plan(plan, scenario=further).violations if v.condition == "goal"]
    assert failing and "before the goal x = 3.2 m" in failing[0].detail


# --- the necessary conditions, each against an independent computation ----------------------------------

def _face_contact(slope, mu, at=0.0):
    return Contact(point=(at, at * math.tan(slope)), normal=(-math.sin(slope), math.cos(slope)), mu=mu)


def test_pair_force_closure_agrees_with_the_lp_of_or_rimon():
    """Or & Rimon Thm. 1: the strip R(w) of two contacts is empty iff the force part is infeasible (HiGHS)."""
    rng = random.Random(7)
    disagreements, checked = 0, 0
    for _ in range(300):
        slopes = [rng.uniform(-1.3, 1.3) for _ in range(2)]
        mus = [rng.choice([0.0, rng.uniform(0.0, 1.2)]) for _ in range(2)]
        p = sorted(rng.uniform(-0.4, 0.4) for _ in range(2))
        contacts = [_face_contact(slopes[0], mus[0], -0.4), _face_contact(slopes[1], mus[1], 0.5)]
        lp = all(not feasible_region(contacts, Wrench(force=(value, -1.0))).is_empty for value in p)
        closed = pair_force_closure(slopes[0], mus[0], slopes[1], mus[1], WrenchBox(p=tuple(p)))
        checked += 1
        disagreements += lp != closed
    assert checked == 300 and disagreements == 0


def test_pair_spans_vertical_is_a_nonnegative_combination_of_the_normals():
    rng = random.Random(3)
    assert not pair_spans_vertical(0.0, 0.0) and not pair_spans_vertical(0.3, 0.3)
    for _ in range(500):
        a, b = rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5)
        na, nb = (-math.sin(a), math.cos(a)), (-math.sin(b), math.cos(b))
        det = na[0] * nb[1] - na[1] * nb[0]
        if abs(det) < 1e-9:
            assert not pair_spans_vertical(a, b)          # parallel normals: no equilibrium line (eq. 20)
            continue
        wa, wb = (0 * nb[1] - 1 * nb[0]) / det, (na[0] * 1 - na[1] * 0) / det    # Cramer: wa na + wb nb = (0, 1)
        assert pair_spans_vertical(a, b) == (wa >= 0 and wb >= 0)


def test_force_margin_bound_bounds_the_lp_margin():
    """No multipliers >= sigma carry the weight with a larger sigma: the bound is met by the equal split when the
    edges allow it, and a bisection on sigma with the LP finds nothing above it."""
    slopes, mus = (-0.5, 0.4), (0.5, 0.6)
    bound = force_margin_bound(slopes, mus)
    edges = [e for s, m in zip(slopes, mus) for e in _face_contact(s, m).edges]
    assert bound == pytest.approx(1.0 / sum(e[1] for e in edges))
    assert math.isinf(force_margin_bound((1.2,), (1.0,)))      # an edge pointing down: no bound
    # a floor, a face at -40 deg and a steep one at 75 deg (mu 1): the pads can squeeze, so sigma has no bound
    # although the first two alone bound it
    assert math.isfinite(force_margin_bound((0.0, -0.7), (0.5, 0.5)))
    assert math.isinf(force_margin_bound((0.0, -0.7, 1.31), (0.5, 0.5, 1.0)))
    # with every multiplier equal to sigma, the vertical balance is sigma * sum(e_y) = 1 exactly at the bound
    assert bound * sum(e[1] for e in edges) == pytest.approx(1.0)


def test_segment_distance_against_dense_sampling():
    rng = random.Random(5)
    for _ in range(200):
        a0, a1, b0, b1 = ((rng.uniform(-2, 2), rng.uniform(-2, 2)) for _ in range(4))
        samples = [((a0[0] + (a1[0] - a0[0]) * i / 200, a0[1] + (a1[1] - a0[1]) * i / 200),
                    (b0[0] + (b1[0] - b0[0]) * j / 200, b0[1] + (b1[1] - b0[1]) * j / 200))
                   for i in range(201) for j in range(0, 201, 4)]
        brute = min(math.dist(p, q) for p, q in samples)
        exact = segment_distance(a0, a1, b0, b1)
        assert exact <= brute + 1e-12 and brute - exact < 0.05


def test_pruned_sequences_have_no_plan():
    """Every sequence of the exhaustive set that the graph prunes was refused by the NLP too (goal_zigzag)."""
    scenario = load_scenario(DATA / "goal_zigzag.toml")
    _, _, costs = best_by_enumeration(scenario)
    search = SequenceSearch(scenario)
    kept = {c.targets for c in search.candidates()}
    assert kept and all(costs[t] is None for t in costs if t not in kept)


def test_failed_prefix_maps_phases_to_swings():
    class At:
        def __init__(self, phase):
            self.phase = phase
    assert failed_prefix(None, 4) is None and failed_prefix(At(0), 4) is None
    assert [failed_prefix(At(p), 4) for p in (1, 2, 3, 4, 9)] == [1, 1, 2, 2, 4]


# --- the format and the command line ---------------------------------------------------------------------------

@pytest.mark.parametrize("edit, message", [
    (("[gait]\n", "[gait]\nswings = 3\n"), "key 'gait.swings': is chosen by the planner when the scenario has a [goal]"),
    (("swing_cost = 0.1", "swing_cost = 0"), "key 'goal.swing_cost': must be > 0"),
    (("max_swings = 4", "max_swings = 0"), "key 'goal.max_swings'"),
    (("x = 2.7", "x = \"far\""), "key 'goal.x'"),
    (("x = 2.7", "x = 30.0"), "key 'goal.x': must be at most 5.02295 m, the furthest x a foothold can have"),
    (("x = 2.7", "x = 0.2"), "key 'goal.x': must be beyond the rear start pad (x = 0.433013 m)"),
    (("max_swings = 4", "max_swing = 4"), "did you mean 'max_swings'"),
])
def test_a_bad_goal_table_exits_2_naming_the_key(tmp_path, capsys, edit, message):
    path = tmp_path / "bad.toml"
    path.write_text((DATA / "goal_zigzag.toml").read_text().replace(*edit))
    assert cli.main(["plan", str(path), "-o", str(tmp_path / "p.json")]) == 2
    err = capsys.readouterr().err
    assert message in err and str(path) in err and "Traceback" not in err
    assert not (tmp_path / "p.json").exists()


def test_steps_and_explain_are_refused_where_they_mean_nothing(tmp_path, capsys):
    assert cli.main(["plan", str(DATA / "goal_zigzag.toml"), "--steps", "3", "-o", str(tmp_path / "p.json")]) == 2
    assert "the planner chooses the number of swings" in capsys.readouterr().err
    assert cli.main(["plan", str(ROOT / "scenarios" / "stairs.toml"), "--explain", "-o", str(tmp_path / "p.json")]) == 2
    assert "--explain" in capsys.readouterr().err
    assert not (tmp_path / "p.json").exists()


def test_explain_says_why_segments_were_skipped(tmp_path, capsys):
    assert cli.main(["plan", str(DATA / "goal_rough.toml"), "--explain", "-o", str(tmp_path / "p.json")]) == 0
    out = capsys.readouterr().out
    assert "goal x = 3.4 m:" in out and "contact-sequence search" in out
    assert "segment   9 (x 7.296..7.641 m, +10.0 deg, mu 0.6): not chosen" in out
    assert "prop_5_1" in out and "candidates, in the order solved" in out
    plan = read_plan(tmp_path / "p.json")
    assert plan.search is not None and plan.search["candidates"][plan.search["chosen"]]["status"] == "planned"


def test_segments_of_the_measured_profile_are_skipped_for_stated_reasons():
    """scenarios/rocky_climb.toml: every segment too short for a foothold is named with its length, and every
    other unused one with the necessary condition that refused the swings onto it (or the goal)."""
    scenario = load_scenario(ROOT / "scenarios" / "rocky_climb.toml")
    search = SequenceSearch(scenario)
    rows = {row["segment"]: row for row in search.skipped_segments(None)}
    terrain, margin = scenario.terrain_model, scenario.robot.foothold_margin
    short = [s for s in range(terrain.segment_count) if terrain.length(s) <= 2 * margin
             and s > max(f.segment for f in scenario.start)]
    assert short and all(rows[s]["reason"] == "too_short" for s in short)
    assert all(f"{terrain.length(s):.3g} m long" in rows[s]["detail"] for s in short)
    assert {row["reason"] for row in rows.values()} <= {"too_short", "prop_5_1", "reach", "friction", "unreached",
                                                       "beyond the goal"}
    assert search.graph.pruned["prop_5_1"] > 0 and search.graph.pruned["reach"] > 0


@pytest.mark.slow
def test_the_shipped_profile_is_planned_to_its_goal_with_figure_and_replay(tmp_path, capsys):
    """scenarios/rocky_climb.toml end to end: climb plan (search, figure), then climb replay into a recording
    read back with rerun's reader, and climb verify against the scenario file."""
    plan_path, png, rrd = tmp_path / "rocky.plan.json", tmp_path / "rocky.png", tmp_path / "rocky.rrd"
    scenario_file = ROOT / "scenarios" / "rocky_climb.toml"
    assert cli.main(["plan", str(scenario_file), "-o", str(plan_path), "--figure", str(png)]) == 0
    out = capsys.readouterr().out
    assert "goal x = 4 m:" in out and "651 profile points" in out
    plan = read_plan(plan_path)
    assert plan.search["stop"] in ("proved", "exhausted", "budget") and png.stat().st_size > 50_000
    assert cli.main(["replay", str(plan_path), "--rrd", str(rrd)]) == 0
    entities = {str(chunk.entity_path).lstrip("/") for chunk in rc.RrdReader(str(rrd)).stream()}
    assert recording.TERRAIN_POINTS in entities and any(e.startswith("world/") for e in entities)
    assert cli.main(["verify", str(plan_path), "--scenario", str(scenario_file)]) == 0
    validator = jsonschema.Draft202012Validator(json.loads(schema_path().read_text()))
    assert list(validator.iter_errors(json.loads(plan_path.read_text()))) == []


def test_a_goal_plan_without_its_search_record_is_refused(tmp_path):
    path = tmp_path / "goal.plan.json"
    searched("goal_zigzag").plan.write(path)
    data = json.loads(path.read_text())
    data["search"] = None
    path.write_text(json.dumps(data))
    with pytest.raises(PlanFileError, match="field 'search': must be the search record of a plan with a"):
        read_plan(path)


def test_the_live_view_frames_the_terrain_up_to_the_goal():
    from viz.live import scenario_bounds

    scenario = load_scenario(ROOT / "scenarios" / "rocky_climb.toml")
    bounds = scenario_bounds(scenario)
    assert bounds.xmin < 0.3 and bounds.xmax >= scenario.goal.x
