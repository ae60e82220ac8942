"""Exhaustive enumeration of the contact sequences of a goal scenario, for tests/strategy/test_goal_search.py.

Independent of `planner.strategy.graph`: no necessary condition prunes anything. A sequence follows the
search's gait rule (the swinging leg `gait.leg(j)` goes onto a segment at or beyond the front-most foothold
and beyond its own) and ends at the first stance where every pad can be at x >= goal.x; every one is
planned like `climb plan` plans a fixed sequence.
"""

from planner.base.errors import InfeasibleError
from planner.strategy.attempts import plan_scenario


def _can_reach_goal(scenario, segments, fixed):
    terrain, margin = scenario.terrain_model, scenario.robot.foothold_margin
    for leg, segment in enumerate(segments):
        if leg in fixed:
            x = terrain.point(segment, scenario.start[leg].s)[0]
        else:
            x = terrain.point(segment, terrain.length(segment) - margin)[0]
        if x < scenario.goal.x:
            return False
    return True


def all_sequences(scenario):
    """Every target sequence of at most goal.max_swings swings ending at its first goal stance."""
    count, order = scenario.terrain.segment_count, scenario.gait.order
    out = []

    def extend(targets, segments, fixed):
        if _can_reach_goal(scenario, segments, fixed):
            out.append(tuple(targets))
            return
        if len(targets) == scenario.goal.max_swings:
            return
        leg = order[len(targets) % len(order)]
        for target in range(max(max(segments), segments[leg] + 1), count):
            if scenario.terrain_model.length(target) <= 2 * scenario.robot.foothold_margin:
                continue
            moved = list(segments)
            moved[leg] = target
            extend([*targets, target], moved, fixed - {leg})

    extend([], [f.segment for f in scenario.start], frozenset(range(len(scenario.start))))
    return out


def best_by_enumeration(scenario):
    """(best cost, its targets, {targets: cost or None}) over `all_sequences`, each planned with the NLP."""
    costs = {}
    for targets in all_sequences(scenario):
        try:
            outcome = plan_scenario(scenario.with_sequence(targets))
        except InfeasibleError:
            costs[targets] = None
            continue
        costs[targets] = None if outcome.plan is None else outcome.plan.cost
    planned = {t: c for t, c in costs.items() if c is not None}
    best = min(planned, key=planned.get)
    return planned[best], best, costs
