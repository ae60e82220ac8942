"""Stored bounded-sliding margins made to follow an edited plan, as a forger (or an older planner) stores them."""

import dataclasses

import numpy as np

from planner.plan.reader import plan_from_dict, scenario_from_dict
from planner.verify.stored import _bounded_sliding_margin, stored_knots


def with_sliding_margins(plan, scenario, budget=None):
    """``plan`` with every stored ``bounded_sliding`` margin recomputed under ``scenario`` for the inertial
    wrenches ``budget`` (a `models.WrenchBox`; None: the scenario's inertial budget, as the planner stores it)."""
    points = [np.array(f["point"], dtype=float) for f in plan.footholds]
    phases = [list(phase.knots) for phase in plan.phases]
    for (p, _, i), state in stored_knots(plan, scenario, points):
        if state.cone:
            state.sliding_budget = scenario.inertial_budget if budget is None else budget
            knot = phases[p][i]
            phases[p][i] = dataclasses.replace(knot, margins={**knot.margins,
                                                              "bounded_sliding": _bounded_sliding_margin(state)})
    return dataclasses.replace(plan, phases=[dataclasses.replace(phase, knots=tuple(knots))
                                             for phase, knots in zip(plan.phases, phases)])


def restore_sliding_margins(data):
    """Plan-file JSON ``data`` with its stored sliding margins those of its embedded scenario."""
    plan = plan_from_dict(data)
    return with_sliding_margins(plan, scenario_from_dict(plan.scenario)).to_dict()
