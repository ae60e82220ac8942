"""Warm starts of a candidate sequence from a neighbouring candidate's solution (`planner.strategy.evaluate`).

Two candidates that share their first ``j`` swings (same targets; the legs follow ``gait.order``) share the
knots of the schedule up to the liftoff of swing ``j``: the same footholds, the same phases, the same
supporting legs. A solution of one is then a start for the other on those knots; the knots after them start
from the default guess (`planner.nlp.initial_guess`) of the candidate itself, so the start has a jump there,
which Ipopt repairs. The neighbour of a candidate is the solved one sharing the longest prefix with it (the
earliest solved among equals: the same search gives the same start).
"""

from dataclasses import replace

import numpy as np

from planner.nlp.initial_guess import initial_guess
from planner.nlp.solve import solution_guess
from planner.plan.schedule import build_schedule


def shared_swings(a, b):
    """How many leading swings the target sequences ``a`` and ``b`` share."""
    count = 0
    for x, y in zip(a, b):
        if x != y:
            break
        count += 1
    return count


def neighbour(targets, solved):
    """``(index, solution, shared)`` of the entry of ``solved`` (a list of ``(targets, solution)``, in the order
    solved) sharing the most leading swings with ``targets``, at least one; None when none shares any."""
    best = None
    for index, (other, solution) in enumerate(solved):
        shared = shared_swings(targets, other)
        if shared and (best is None or shared > best[2]):
            best = (index, solution, shared)
    return best


def spliced_guess(scenario, solution, shared):
    """The `Guess` of ``scenario`` (a candidate's scenario) that takes ``solution`` (of a candidate sharing its
    first ``shared`` swings) up to the liftoff of swing ``shared``, and the default guess after it."""
    schedule = build_schedule(scenario)
    start, donor = initial_guess(scenario, schedule), solution_guess(solution)
    last = schedule.liftoff_knot(shared)                      # the last knot both schedules have alike
    footholds = shared                                        # new footholds placed by the shared swings
    air = sum(knot.air is not None for knot in schedule.knots[:last + 1])
    base, air_points, sigma = start.base.copy(), start.air.copy(), start.sigma.copy()
    base[:last + 1], air_points[:air], sigma[:last + 1] = donor.base[:last + 1], donor.air[:air], donor.sigma[:last + 1]
    foothold_s = np.concatenate([donor.foothold_s[:footholds], start.foothold_s[footholds:]])
    forces = donor.forces[:last + 1] + start.forces[last + 1:]
    touchdown = {k: (donor if k <= last else start).touchdown_forces[k] for k in start.touchdown_forces}
    com = np.vstack([donor.com[:last + 1], start.com[last + 1:]])
    return replace(start, foothold_s=foothold_s, base=base, air=air_points, com=com, forces=forces,
                   touchdown_forces=touchdown, sigma=sigma)
