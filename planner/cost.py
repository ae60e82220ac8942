"""The cost: a named, weighted sum of documented terms (weights from the scenario's ``[cost]``).

robustness   ``- mean_k sigma_k`` [-]: minus the mean force margin over the knots
             (`planner.transcription`, `constraints.equilibrium`: every cone-edge
             multiplier of knot k is >= sigma_k, weight-relative). Larger margins keep every contact force
             further inside its friction cone for every wrench of the box, i.e.
             the COM deeper inside the robust region of Or & Rimon Thm. 2.
sliding      ``sum delta_theta^2`` [rad^2] over the swing and touchdown knots: the
             predicted rotation of the two-leg stance while a leg swings (eq. 25,
             `constraints.sliding`); less rotation, less footprint sliding.
smoothness   ``sum |base_{k+1} - base_k|^2 + sum |pad_{k+1} - pad_k|^2`` [m^2] over
             consecutive knots: short, evenly spread motion of the base and of the
             swinging pad (from its old foothold through the air to the new one).

Every term is a deterministic function of the decision variables, so the
optimal cost of a scenario is reproducible (tests/golden_costs.json).
"""

import casadi as ca

TERMS = ("robustness", "sliding", "smoothness")   # order of the ``weights`` parameter


def cost_terms(problem):
    """``[(name, weight, value)]`` of every term, as SX expressions."""
    weights = problem.params["weights"]
    values = {"robustness": _robustness(problem), "sliding": _sliding(problem), "smoothness": _smoothness(problem)}
    return [(name, weights[i], values[name]) for i, name in enumerate(TERMS)]


def _robustness(problem):
    sigma = problem.vars["sigma"]
    return -ca.sum2(sigma) / sigma.shape[1]


def _sliding(problem):
    return sum(ca.sumsqr(delta) for _, delta in problem.report["delta_theta"])


def _smoothness(problem):
    knots = problem.knot_symbols
    total = 0
    for before, after in zip(knots, knots[1:]):
        total += ca.sumsqr(after.base - before.base)
        total += ca.sumsqr(after.pads - before.pads)   # only the swinging pad moves
    return total
