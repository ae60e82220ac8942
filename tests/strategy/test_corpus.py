"""The random-scenario corpus (tests/random_scenarios.py, issue 10): valid, deterministic, and planned or
certified or honestly unknown, never a crash. bench/bench_corpus.py measures the whole corpus."""

import copy
import json
import math
from pathlib import Path

import pytest

from planner.inputs.scenario import load_scenario
from planner.inputs.scenario import MAX_SWINGS as SCENARIO_MAX_SWINGS
import planner.nlp.solve
from planner.plan.reader import plan_from_dict
from planner.strategy import attempts as strategy
from planner.strategy.attempt_order import applicable_attempts
from planner.strategy.attempts import plan_scenario
from planner.verify.knots import verify_plan
from tests.planning import scenario_path
from tests.random_scenarios import (CERTIFIED, KINDS, MAX_SWINGS, ORACLE_MAX_ITER, ORACLE_STARTS, PLANNED, PLANNED_SEEDS,
                              UNKNOWN, corpus, kind_of, load_text, plan_case, random_scenario, scenario_name)

SEEDS = range(50)
# A fixed subset for the slow test (about 35 s CPU), each seed held at its outcome measured when main 6ee0aab
# was merged (issue 31) or a better one: planned stays planned (and verifies), certified stays certified, unknown
# may become either. Planned: 1 (irregular, weak, 1 swing), 7 (irregular, strong, 2), 11 (stairs, weak, 5), 144
# (zigzag, strong; once planned only by the low COM guess, now by the default), 9 (zigzag, strong, 3 swings; its
# box has no external part, and only the last attempt, half the inertial budget, plans it: 14 s CPU). Certified
# before solving: 2, 8. Unknown: 28 (irregular). Left out: 12 (zigzag, weak, 6 swings), likewise planned by half
# the budget only, 65 s CPU; 0, 3 and 5 (4 to 6 swings, up to 12 s each). No certificate may refuse any of
# PLANNED_SEEDS: tests/nlp/test_certificates.py checks their first and later liftoffs.
EXPECTED = {1: PLANNED, 7: PLANNED, 11: PLANNED, 144: PLANNED, 9: PLANNED, 2: CERTIFIED, 8: CERTIFIED, 28: UNKNOWN}
CERTIFIED_SUBSET = tuple(seed for seed, outcome in EXPECTED.items() if outcome == CERTIFIED)


def test_the_generator_is_deterministic_in_the_seed():
    assert [random_scenario(seed) for seed in SEEDS] == [random_scenario(seed) for seed in SEEDS]
    assert len({random_scenario(seed) for seed in SEEDS}) == len(SEEDS)
    assert corpus(6, seed=10) == [(scenario_name(s), random_scenario(s)) for s in range(10, 16)]


@pytest.mark.parametrize("seed", SEEDS)
def test_every_generated_text_loads_and_is_plausible(seed):
    scenario = load_text(random_scenario(seed))
    kind = kind_of(seed)
    assert scenario.name == f"{kind}_{seed:04d}"
    robot, terrain = scenario.robot, scenario.terrain_model
    assert 1 <= scenario.gait.swings <= MAX_SWINGS <= SCENARIO_MAX_SWINGS
    assert 1.6 <= robot.reach[1] <= 2.4 and 0.2 <= robot.reach[0] <= 0.4
    assert 0.2 <= robot.base_clearance <= 0.35 and robot.pad_clearance == 0.1
    assert robot.pad_radius == 0 or 0.3 <= robot.pad_radius <= 3.0
    assert max(map(abs, scenario.disturbance.p)) <= 0.08 and max(map(abs, scenario.disturbance.q)) <= 0.03
    assert [f.segment for f in scenario.start] == [0, 1, 2]
    assert all(0.3 <= mu <= 1.0 for mu in scenario.terrain.mu)
    angles = []
    for i in range(scenario.terrain.segment_count):
        (x0, y0), (x1, y1) = terrain.vertices[i], terrain.vertices[i + 1]
        angles.append(math.degrees(math.atan2(y1 - y0, x1 - x0)))
        assert terrain.length(i) <= robot.reach[1] / 1.6 + 1e-3
    # consecutive segments lean opposite ways: every two-leg stance has an equilibrium line (Prop. 5.1)
    assert all(a * b < 0 for a, b in zip(angles, angles[1:]))
    if kind == "stairs":
        assert all(-10.01 <= a <= -4.99 for a in angles[0::2]) and all(59.99 <= a <= 80.01 for a in angles[1::2])
    else:
        assert all(4.99 <= abs(a) <= 50.01 for a in angles)
        assert kind == "irregular" or all(14.99 <= abs(a) <= 45.01 for a in angles)


def test_the_corpus_mixes_kinds_pads_and_equilibria():
    scenarios = [load_text(text) for _, text in corpus(len(SEEDS))]
    assert {s.name.rsplit("_", 1)[0] for s in scenarios} == set(KINDS)
    assert {s.stability.equilibrium for s in scenarios} == {"strong", "weak"}
    assert any(s.robot.pad_radius == 0 for s in scenarios) and any(s.robot.pad_radius > 0 for s in scenarios)
    assert {s.gait.swings for s in scenarios} == set(range(1, MAX_SWINGS + 1))


def test_the_swing_cap_changes_nothing_else():
    for seed in range(12):
        capped = load_text(random_scenario(seed, max_swings=2))
        full = load_text(random_scenario(seed))
        assert capped.gait.swings == min(full.gait.swings, 2)
        assert capped.terrain == full.terrain and capped.robot == full.robot and capped.start == full.start


@pytest.mark.slow
def test_a_fixed_subset_ends_planned_certified_or_unknown():
    """Every seed of `EXPECTED` ends at its outcome or a better one: a planned seed is planned again (and
    verifies), a certified one is certified again with a message (a plan there would prove the certificate of
    the time false), an unknown one is planned, certified or still unknown with every attempt tried and the
    first attempt's failure; an unexpected exception fails the test."""
    cases = [plan_case(scenario_name(seed), random_scenario(seed)) for seed in sorted(EXPECTED)]
    summary = ", ".join(f"{c.name}: {c.outcome} (expected {EXPECTED[c.seed]})" for c in cases)
    for case in cases:
        expected = EXPECTED[case.seed]
        assert case.outcome == expected or expected == UNKNOWN, summary
        if case.outcome == PLANNED:
            assert case.plan is not None and verify_plan(case.plan).ok, f"{case.name}; {summary}"
            assert case.attempt == case.attempts[-1] and case.iterations > 0, f"{case.name}; {summary}"
        elif case.outcome == CERTIFIED:
            assert case.message and "no plan exists" in case.message, f"{case.name}; {summary}"
            assert (case.iterations == 0) == (not case.attempts), f"{case.name}; {summary}"   # before or after solving
            assert case.seed not in PLANNED_SEEDS, f"{case.name} was planned, its certificate is wrong; {summary}"
        else:
            tried = applicable_attempts(load_text(random_scenario(case.seed)))
            assert case.message and case.plan is None and case.attempts == tuple(a.name for a in tried), \
                f"{case.name}; {summary}"


@pytest.mark.slow
@pytest.mark.parametrize("seed", CERTIFIED_SUBSET[:1])
def test_a_certified_scenario_has_no_plan_when_the_certificate_is_skipped(seed, monkeypatch):
    """Checks that cannot lie: with the first-liftoff certificate switched off, no attempt verifies."""
    name, text = scenario_name(seed), random_scenario(seed)
    assert plan_case(name, text).outcome == CERTIFIED
    monkeypatch.setattr(planner.nlp.solve, "check_first_liftoff", lambda *args: None)
    assert plan_scenario(load_text(text, name)).plan is None


def _wild(plan):
    """``plan`` with two knots of its first swing pushed 3 m apart sideways, as a wild failed iterate would be:
    on the default plan the bounded-sliding rotations predicted at them (-2.0 and +2.0 rad) span more than pi,
    where `models.sliding.travel_extent` refuses to bound the footprints' excursion."""
    data = copy.deepcopy(plan.to_dict())
    assert data["phases"][1]["kind"] == "swing"
    for knot, dx in ((1, -3.0), (2, 3.0)):
        data["phases"][1]["knots"][knot]["com"][0] += dx
    return plan_from_dict(data, "wild.json")


@pytest.mark.slow
def test_a_wild_failed_iterate_does_not_stop_the_attempts(monkeypatch):
    """verify_plan used to raise on a failed iterate whose predicted rotation range is wider than pi
    (models.sliding.travel_extent) instead of reporting a violation, which stopped the attempts. Corpus seed 18
    showed it when the corpus was made (its first attempt's iterate; the third attempt verified), but that seed
    now plans at its first attempt, so planning it no longer reached the case: here the default scenario's
    first iterate is made wild on purpose (`_wild`) and the strategy must report it and go on."""
    real, wild = strategy.plan_from_solution, []

    def first_attempt_wild(*args, **kwargs):
        plan = real(*args, **kwargs)
        if wild:
            return plan
        wild.append(_wild(plan))
        return wild[0]

    monkeypatch.setattr(strategy, "plan_from_solution", first_attempt_wild)
    outcome = strategy.plan_scenario(load_scenario(scenario_path("zigzag_30")))
    verified = [a["verified"] for a in outcome.attempts]
    assert outcome.attempts[0]["name"] == "default" and verified[0] is False     # the wild iterate is reported
    assert verified[-1] is True and len(verified) > 1                            # and a later attempt plans
    assert outcome.plan is not None and verify_plan(outcome.plan).ok
    report = verify_plan(wild[0])                                # reported, not raised
    assert any(v.condition == "footprint_on_segment" and "cannot bound the footprints' excursion" in v.detail
               and "must be narrower than pi" in v.detail for v in report.violations), report.format()


def test_the_oracle_file_describes_this_corpus_and_these_starts():
    """tests/corpus_oracle.json (bench/bench_corpus.py, `make corpus-oracle`) must match the generator and the
    oracle's starts, or the bench would re-check other scenarios than those it names."""
    oracle = json.loads((Path(__file__).parents[1] / "corpus_oracle.json").read_text())
    assert [tuple(s) for s in oracle["starts"]] == list(ORACLE_STARTS) and oracle["max_iter"] == ORACLE_MAX_ITER
    names = {scenario_name(seed) for seed in range(oracle["corpus"]["count"])}
    listed = set(oracle["feasible"]) | set(oracle["searched"])
    assert listed <= names and not set(oracle["feasible"]) & set(oracle["searched"])
    for start in oracle["feasible"].values():
        assert (start["foothold_fraction"], start["guess_height"]) in ORACLE_STARTS
