"""Climbing to a goal (issues 15, 28): the contact-sequence search against the exhaustive enumeration of its
stated space (tests/goal_enumeration.py), its claims, its lower bound against planned costs and plans, its
necessary conditions against independent computations, warm starts, the [goal] format, the goal condition of
verify, --explain."""

import dataclasses
import functools
import itertools
import json
import math
import random
from pathlib import Path

import jsonschema
import pytest
import rerun.chunk as rc

from tests.goal_enumeration import CASES, all_sequences, plan_sequence, stored_oracle
from models import Contact, WrenchBox
from models.contact import Wrench
from models.equilibrium import feasible_region
from models.foothold_conditions import force_margin_bound, pair_force_closure, pair_spans_vertical, segment_distance
from models.stability import normal_intersection
from planner import cli
from planner.base.errors import InfeasibleError, PlanFileError
from planner.inputs.scenario import load_scenario
from planner.nlp.solve import guess_vector, solution_guess, solve
from planner.plan.document import plan_from_solution, schema_path
from planner.plan.reader import read_plan
from planner.plan.schedule import build_schedule
from planner.strategy.attempt_order import ATTEMPTS
from planner.strategy.attempts import plan_scenario
from planner.strategy.explain import explain, search_line
from planner.strategy.goal_search import SequenceSearch
from planner.strategy.warm import neighbour, shared_swings, spliced_guess
from planner.verify.knots import verify_plan
from viz import recording

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
BOUND_SHARE = 0.55   # [-] on goal_zigzag25 every plan's lower bound is at least this share of its cost
# goal.evaluations of the searches the suite runs, where not the file's: goal_rocky_cut's whole search (12
# candidates, 7 of them failing with every attempt) takes 200 s of Ipopt; its first 5 candidates hold its best and
# its second-best plan, and the stop "budget" they end with must still claim no more than the enumeration allows.
# `python -m bench --only goal` runs the whole search.
SUITE_EVALUATIONS = {"goal_rocky_cut": 5}


def scenario_of(name, **goal):
    """The small goal scenario ``name`` (tests/data/NAME.toml), its [goal] changed by ``goal``."""
    scenario = load_scenario(DATA / f"{name}.toml")
    return dataclasses.replace(scenario, goal=dataclasses.replace(scenario.goal, **goal)) if goal else scenario


def searched(name, **goal):
    """The `Outcome` of planning the goal scenario ``name`` (`scenario_of`, goal.evaluations as
    `SUITE_EVALUATIONS` unless ``goal`` says it), or the `InfeasibleError` it raised."""
    if name in SUITE_EVALUATIONS:
        goal = {"evaluations": SUITE_EVALUATIONS[name], **goal}
    return _searched(name, **goal)


@functools.cache
def _searched(name, **goal):
    try:
        return plan_scenario(scenario_of(name, **goal))
    except InfeasibleError as error:
        return error


@functools.cache
def oracle(name):
    """``{targets: cost or None}`` of every sequence of the stated space of case ``name``, from the exhaustive
    enumeration (tests/goal_enumeration.py, stored in tests/goal_oracle.json)."""
    return {tuple(t): c for t, c in stored_oracle()[name]["sequences"]}


def oracle_best(name):
    planned = {t: c for t, c in oracle(name).items() if c is not None}
    return (None, None) if not planned else min(((c, t) for t, c in planned.items()))


# --- the search against the exhaustive enumeration of its stated space ------------------------------------

def test_the_stored_enumeration_covers_the_stated_space_of_each_case():
    """tests/goal_oracle.json holds every sequence `all_sequences` states for each case, no other: the stored
    oracle is of the space the README states, for these scenario files."""
    assert set(stored_oracle()) == set(CASES)
    for name in CASES:
        scenario = scenario_of(name)
        assert scenario.goal.max_swings <= 4 and scenario.terrain.segment_count <= 13
        assert set(oracle(name)) == set(all_sequences(scenario))


def claim_errors(search, cost, best_cost):
    """What a search record (``search``, its chosen plan costing ``cost``) claims beyond the truth of the enumeration
    (``best_cost``, the least cost of the stated space): a gap too small for the true excess, "the best of the
    stated search space" (stop proved or exhausted, gap 0, in the printed line) where a cheaper plan exists or an
    open candidate remains. Empty when every claim holds."""
    errors = []
    claimed = search["stop"] in ("proved", "exhausted")
    if cost - search["gap"] > best_cost + 1e-6:
        errors.append(f"gap {search['gap']:.6g} below the excess {cost - best_cost:.6g} over the enumeration")
    if claimed and cost > best_cost + 1e-6:
        errors.append(f"stop {search['stop']} but the enumeration has a plan {cost - best_cost:.6g} cheaper")
    if claimed and search["open"]:
        errors.append(f"stop {search['stop']} with open candidates {search['open']}")
    if (search["gap"] == 0.0) != claimed:
        errors.append(f"gap {search['gap']} with stop {search['stop']}")
    if claimed != ("the best of the stated search space" in search_line(search)):
        errors.append("the printed line says otherwise than stop")
    cost_of = {i: c["lower_bound"] for i, c in enumerate(search["candidates"])}
    errors += [f"open candidate {i} has a lower bound {cost_of[i]} not below the cost" for i in search["open"]
               if not cost_of[i] < cost]
    return errors


@pytest.mark.slow
@pytest.mark.parametrize("name", CASES)
def test_the_search_finds_the_best_of_the_stated_space_and_claims_no_more(name):
    """The search's plan costs the least of every sequence of the stated space planned without pruning (to 1e-6),
    on the same sequence; no claim says more than the enumeration allows (`claim_errors`). Where nothing plans, the
    search says it is certified."""
    best_cost, best_targets = oracle_best(name)
    outcome = searched(name)
    if best_cost is None:
        assert isinstance(outcome, InfeasibleError) and "certified infeasible" in str(outcome)
        assert outcome.search["chosen"] is None and outcome.search["certified"] > 0    # what it did, for callers
        return
    search = outcome.plan.search
    chosen = search["candidates"][search["chosen"]]
    assert outcome.plan.cost == pytest.approx(best_cost, abs=1e-6, rel=0)
    assert tuple(chosen["targets"]) == best_targets
    assert search["stop"] in ("proved", "exhausted", "open", "budget" if name in SUITE_EVALUATIONS else None)
    assert claim_errors(search, outcome.plan.cost, best_cost) == []
    assert len(search["candidates"]) < len(oracle(name))


def test_a_claim_stronger_than_the_enumeration_allows_is_caught():
    """`claim_errors` against forged records of the goal_zigzag25 search: the plan of its second-best sequence
    claimed as the best of the stated space (gap 0, nothing open), or with a gap below its excess over the
    enumeration's minimum, is caught; so is "proved" with an open candidate."""
    best_cost, _ = oracle_best("goal_zigzag25")
    search = searched("goal_zigzag25").plan.search
    second = next(i for i, c in enumerate(search["candidates"]) if c["cost"] is not None and c["cost"] > best_cost)
    cost = search["candidates"][second]["cost"]
    proved = {**search, "chosen": second, "stop": "proved", "gap": 0.0, "open": []}
    assert any("cheaper" in e for e in claim_errors(proved, cost, best_cost))
    short = {**search, "chosen": second, "stop": "budget", "gap": 0.5 * (cost - best_cost), "open": []}
    assert any("below the excess" in e for e in claim_errors(short, cost, best_cost))
    if search["open"]:
        assert any("open candidates" in e for e in claim_errors({**search, "stop": "proved", "gap": 0.0},
                                                                search["candidates"][search["chosen"]]["cost"],
                                                                best_cost))
    assert claim_errors(search, searched("goal_zigzag25").plan.cost, best_cost) == []


@pytest.mark.slow
def test_a_search_stopped_by_its_budget_claims_no_more_than_the_enumeration_allows():
    """goal_zigzag25 with one evaluation: the search may not claim the best of the space (stop "budget", not
    "proved"), and its gap covers every sequence it did not solve: the chosen cost less the gap is at most the
    enumeration's minimum."""
    best_cost, _ = oracle_best("goal_zigzag25")
    plan = searched("goal_zigzag25", evaluations=1).plan
    search = plan.search
    assert search["stop"] == "budget" and len(search["candidates"]) == 1 and search["gap"] > 0.0
    assert claim_errors(search, plan.cost, best_cost) == [] and "not proved" in search_line(search)


@pytest.mark.parametrize("name", CASES)
def test_every_planned_cost_is_at_least_its_lower_bound(name):
    """The search's lower bound of a sequence (swing price, pad travel over the terrain, base shift between
    liftoffs, robustness from the force margins) is below the cost of every plan the enumeration found on it;
    a sequence the graph refuses has no plan (each refusal is a proof)."""
    search = SequenceSearch(scenario_of(name))
    for targets, cost in oracle(name).items():
        bound = search.lower_bound(targets)
        if bound is None:
            assert cost is None, targets
        elif cost is not None:
            assert bound <= cost + 1e-9, (targets, bound, cost)


def test_the_lower_bound_is_tight_where_the_swings_are_short():
    """Where it is tight: on goal_zigzag25 every planned cost is at most its bound over BOUND_SHARE (the pad's
    path over the ridges, the base's shift and the sequence's own robustness bound close a third of the gap
    the straight pad travel and the graph-wide robustness bound left)."""
    search = SequenceSearch(scenario_of("goal_zigzag25"))
    planned = {t: c for t, c in oracle("goal_zigzag25").items() if c is not None}
    assert planned and all(search.lower_bound(t) >= BOUND_SHARE * c for t, c in planned.items())


@pytest.mark.slow
def test_the_stored_enumeration_is_reproduced():
    """Determinism: the best and a failed sequence of each case planned again give the stored costs."""
    for name in CASES:
        sequences = oracle(name)
        failed = sorted(t for t, c in sequences.items() if c is None)
        best = oracle_best(name)[1]
        for targets in [t for t in (best, failed[-1] if failed else None) if t is not None]:
            cost = plan_sequence(scenario_of(name), targets)
            assert (cost is None) == (sequences[targets] is None)
            if cost is not None:
                assert cost == pytest.approx(sequences[targets], abs=1e-9, rel=0)


def test_the_robustness_bound_holds_on_the_plan():
    """The plan's robustness term is at least the bound of its own sequence, itself at least the graph-wide one."""
    outcome = searched("goal_rocky_cut")
    search = SequenceSearch(scenario_of("goal_rocky_cut"))
    chosen = outcome.plan.search["candidates"][outcome.plan.search["chosen"]]
    states = [search.graph.start]
    for target in chosen["targets"]:
        states.append(next(s.state for s in search.graph.swings(states[-1]) if s.target == target))
    own = search.graph.robustness_bound(states)
    assert outcome.plan.cost_terms["robustness"]["weighted"] >= own - 1e-9 >= search.robustness - 2e-9
    assert own > search.robustness


def _swing_paths(plan):
    """Per swing: the swinging pad's path length and the base's x at its liftoff knot."""
    knots = [k for phase in plan.phases for k in phase.knots]
    liftoffs = [i for i, k in enumerate(knots) if k.liftoff]
    paths = []
    for phase in plan.phases:
        if phase.kind != "swing":
            continue
        first, last = phase.knots[0], phase.knots[-1]
        ids = [i for i, k in enumerate(knots) if k is first or k is last]
        span = range(ids[0], ids[-1] + 2)         # liftoff, air knots, touchdown
        pads = [knots[i].pads[phase.swing_leg] for i in span]
        paths.append(sum(math.dist(a, b) for a, b in zip(pads, pads[1:])))
    return paths, [knots[i].base[0] for i in liftoffs]


@pytest.mark.slow
def test_the_pad_travel_and_the_base_shift_bound_the_chosen_plans():
    """On the plans of the search, each swing's pad path is at least `Graph.pad_travel` of its segments and the
    base's x moves at least `Graph.base_shift` between consecutive liftoffs: the parts of the bound against
    the plan's motion, not against their own formulas."""
    for name in ("goal_zigzag25", "goal_rough7", "goal_rocky_cut"):
        plan = searched(name).plan
        search = SequenceSearch(scenario_of(name))
        graph = search.graph
        targets = plan.search["candidates"][plan.search["chosen"]]["targets"]
        paths, bases = _swing_paths(plan)
        states = [graph.start]
        for j, target in enumerate(targets):
            state = states[-1]
            leg = graph.order[state.turn % len(graph.order)]
            swing = next(s for s in graph.swings(state) if s.target == target)
            assert paths[j] >= graph.pad_travel(graph._region(state, leg), graph.extent(target)) - 1e-6
            if j + 1 < len(targets):
                assert abs(bases[j + 1] - bases[j]) >= graph.base_shift(state, swing.state) - 1e-6
            states.append(swing.state)


def test_pad_travel_over_a_ridge_is_the_path_over_its_top():
    """Two footholds either side of a ridge: the bound is the two legs of the path over the ridge's top vertex
    (exact here: the shortest path above the terrain), and at least the straight distance everywhere."""
    scenario = scenario_of("goal_zigzag25")
    graph = SequenceSearch(scenario).graph
    terrain = scenario.terrain_model
    top = terrain.vertices[1]
    left, right = terrain.point(0, 0.5), terrain.point(1, 0.5)
    assert graph.pad_travel((left, left), (right, right)) == pytest.approx(math.dist(left, top) + math.dist(top, right))
    rng = random.Random(11)
    for _ in range(50):
        a, b = sorted(rng.sample(range(terrain.segment_count), 2))
        old, new = graph.extent(a), graph.extent(b)
        assert graph.pad_travel(old, new) >= segment_distance(*old, *new) - 1e-12


def test_base_shift_against_the_liftoff_line_of_the_models():
    """`Graph.base_shift` against the base x of each liftoff from `models.stability.normal_intersection` on a grid
    of foothold placements: no placement shifts the base less, and the least is met on the grid (corners)."""
    scenario = scenario_of("goal_rocky_cut")
    graph = SequenceSearch(scenario).graph
    checked = tight = 0
    for state in sorted(SequenceSearch(scenario).states, key=lambda s: (s.segments, sorted(s.fixed), s.turn)):
        for swing in graph.swings(state):
            if graph.reached(swing.state) or not graph.swings(swing.state):
                continue
            bound = graph.base_shift(state, swing.state)
            shifts = [abs(_base_x(graph, swing.state, later) - _base_x(graph, state, before))
                      for before, later in _placements(graph, state, swing)]
            assert min(shifts) >= bound - 1e-9
            if bound > 0.0:           # the range holds no 0: its end is a corner of the grid
                assert min(shifts) == pytest.approx(bound, abs=1e-9)
                tight += 1
            checked += 1
    assert checked > 10 and tight > 0


def _placements(graph, state, swing, steps=3):
    """Pads of ``state`` and of ``swing.state`` on a grid of arc parameters (ends included; shared footholds)."""
    def along(region):
        return [tuple(region[0][i] + t * (region[1][i] - region[0][i]) for i in (0, 1))
                for t in [k / (steps - 1) for k in range(steps)]]
    legs = range(len(state.segments))
    options = [along(graph._region(state, leg)) for leg in legs] + [along(graph.extent(swing.target))]
    for choice in itertools.product(*options):
        before = list(choice[:-1])
        yield before, [choice[-1] if leg == swing.leg else before[leg] for leg in legs]


def _base_x(graph, state, pads):
    robot, terrain = graph.scenario.robot, graph.terrain
    lifted = graph.order[state.turn % len(graph.order)]
    staying = [Contact(point=pads[leg], normal=terrain.normal(state.segments[leg]), mu=terrain.mu(state.segments[leg]))
               for leg in range(len(pads)) if leg != lifted]
    p, _ = normal_intersection(staying)
    return (robot.total_mass * p[0] - robot.pad_mass * sum(q[0] for q in pads)) / robot.base_mass


# --- warm starts --------------------------------------------------------------------------------------------

def test_neighbours_share_the_longest_prefix():
    assert shared_swings((3, 2, 3), (3, 2, 5)) == 2 and shared_swings((1, 2), (3, 2)) == 0
    solved = [((1, 2, 3), "a"), ((3, 4, 3), "b"), ((3, 2, 4), "c"), ((3, 2, 5), "d")]
    assert neighbour((3, 2, 3), solved) == (2, "c", 2)     # the earliest of the longest
    assert neighbour((5, 2, 3), solved) is None


@pytest.mark.slow
def test_a_warm_start_takes_the_neighbours_solution_on_the_shared_knots():
    """`solution_guess` inverts `guess_vector`; the spliced start of a candidate equals its neighbour's solution up
    to the liftoff of the first swing they do not share, and its solve from there verifies. The neighbour is the
    verified plan of [3, 2, 4] (its early-footholds attempt); from the default guess [3, 2, 3] does not plan."""
    scenario = scenario_of("goal_zigzag25")
    early = next(a for a in ATTEMPTS if a.name == "early footholds")
    donor = solve(scenario.with_sequence((3, 2, 4)), guess_height=early.guess_height,
                  foothold_fraction=early.foothold_fraction)
    assert verify_plan(plan_from_solution(donor, status="optimal" if donor.success else "feasible")).ok
    assert guess_vector(donor.transcription, solution_guess(donor)) == pytest.approx(donor.x, abs=1e-12)
    target = scenario.with_sequence((3, 2, 3))
    start = spliced_guess(target, donor, 2)
    last = build_schedule(target).liftoff_knot(2)
    assert start.base[:last + 1] == pytest.approx(solution_guess(donor).base[:last + 1], abs=1e-12)
    assert start.foothold_s[:2] == pytest.approx(solution_guess(donor).foothold_s[:2], abs=1e-12)
    solution = solve(target, start=start)
    assert verify_plan(plan_from_solution(solution, status="optimal" if solution.success else "feasible")).ok
    cold = solve(target)
    assert not verify_plan(plan_from_solution(cold, status="optimal" if cold.success else "feasible")).ok


def test_a_goal_plan_prices_its_swings_and_reaches_the_goal():
    plan = searched("goal_zigzag25").plan
    scenario = scenario_of("goal_zigzag25")
    swings = len(plan.search["candidates"][plan.search["chosen"]]["targets"])
    assert plan.cost_terms["swings"] == {"weight": 0.1, "value": float(swings), "weighted": pytest.approx(0.1 * swings)}
    assert plan.cost == pytest.approx(sum(t["weighted"] for t in plan.cost_terms.values()), abs=1e-9)
    last = {leg: plan.footholds[leg] for leg in range(3)}
    for swing, leg in enumerate(plan.search["candidates"][plan.search["chosen"]]["legs"]):
        last[leg] = plan.footholds[3 + swing]
    assert all(f["point"][0] >= scenario.goal.x - 1e-6 for f in last.values())      # Ipopt's bound tolerance


# --- verify checks the goal ----------------------------------------------------------------------------------

def test_verify_recomputes_the_swings_term_of_the_cost():
    """The swings term is the plan's number of swings at goal.swing_cost each (planner.verify.cost)."""
    plan = searched("goal_zigzag25").plan
    assert verify_plan(plan).ok
    swings = plan.cost_terms["swings"]
    forged = {**plan.cost_terms, "swings": {**swings, "value": swings["value"] - 1,
                                            "weighted": swings["weighted"] - swings["weight"]}}
    violations = verify_plan(dataclasses.replace(plan, cost_terms=forged, cost=plan.cost - swings["weight"])).violations
    assert [v.detail.split(" but ")[0] for v in violations] == [f"stored cost_terms.swings.value = {swings['value'] - 1:g}"]


def test_verify_rechecks_the_goal_against_the_scenario_file(tmp_path):
    plan = searched("goal_zigzag25").plan
    path = tmp_path / "goal.plan.json"
    plan.write(path)
    scenario = scenario_of("goal_zigzag25")
    assert verify_plan(read_plan(path), scenario=scenario).ok
    data = json.loads(path.read_text())
    data["scenario"]["goal"]["swing_cost"] = 0.2    # the embedded copy is not trusted when the file is given
    path.write_text(json.dumps(data))
    assert verify_plan(read_plan(path), scenario=scenario).differences
    further = dataclasses.replace(scenario, goal=dataclasses.replace(scenario.goal, x=2.53))
    failing = [v for v in verify_plan(plan, scenario=further).violations if v.condition == "goal"]
    assert failing and "before the goal x = 2.53 m" in failing[0].detail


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


def test_explain_says_why_segments_were_skipped_and_lists_every_candidate(tmp_path, capsys):
    plan = searched("goal_zigzag25").plan
    text = explain(plan.search, scenario_of("goal_zigzag25").terrain_model)
    assert "contact-sequence search" in text and "prop_5_1" in text and "candidates, in the order solved" in text
    assert all(f"segments {c['targets']}" in text for c in plan.search["candidates"])
    assert "segment   5 (x 4.532..5.438 m, -25.0 deg, mu 0.5): not chosen" in text
    path = tmp_path / "one.toml"            # the command line, on a search of one candidate
    path.write_text((DATA / "goal_zigzag25.toml").read_text().replace("evaluations = 40", "evaluations = 1"))
    assert cli.main(["plan", str(path), "--explain", "-o", str(tmp_path / "p.json")]) == 0
    out = capsys.readouterr().out
    assert "goal x = 2.5 m:" in out and "stop: not proved: stopped after goal.evaluations candidates" in out
    assert read_plan(tmp_path / "p.json").search["stop"] == "budget"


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
    searched("goal_zigzag25").plan.write(path)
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
