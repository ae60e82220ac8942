"""The goal of a climb (``[goal]``): every pad's last foothold at x >= goal.x, as bounds on foothold_s.

A segment is walked left to right (its direction has a positive x component, `planner.inputs.scenario`), so
along it x grows linearly with the arc parameter s: ``x(s) >= goal.x`` is ``s >= s_goal`` with
``s_goal = (goal.x - x_0) / d_x``. The condition is a lower bound of the variable, exact at every value
of it, not a row enforced at knots. Legs that never swing keep their start footholds, which the scenario
checks (`Scenario._check_goal_reachable`).
"""

FAMILY = "goal"


def last_footholds(schedule):
    """``{leg: foothold}``: the last foothold of every leg that swings (footholds as in `planner.plan.schedule`)."""
    return {leg: foothold for leg, foothold in schedule.swings}


def goal_arc(terrain, segment, goal_x):
    """[m] the arc parameter on ``segment`` where x reaches ``goal_x`` (may lie outside the segment)."""
    x0 = terrain.point(segment, 0.0)[0]
    dx = terrain.direction(segment)[0]
    return (goal_x - x0) / dx


def lower_bounds(scenario, schedule, lower):
    """``lower`` (the foothold_s lower bounds of the new footholds, in foothold order) raised to the goal."""
    if scenario.goal is None:
        return lower
    raised = list(lower)
    for foothold in last_footholds(schedule).values():
        j = foothold - schedule.start_count
        segment = schedule.segments[foothold]
        raised[j] = max(raised[j], goal_arc(scenario.terrain_model, segment, scenario.goal.x))
    return raised
