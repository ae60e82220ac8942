"""Leg reach: every pad within the annulus ``reach = [lo, hi]`` around the base. Every knot, every leg.

The legs' kinematic structure is ignored (Rimon et al. Sec. VI-C): only the
base-to-pad distance is bounded, written as ``lo^2 <= |pad - base|^2 <= hi^2``
(smooth, no square root).
"""

import casadi as ca

from .rows import Rows, knot_ids, mapped, stack

FAMILY = "reach"


def _annulus_function(legs):
    base, pads, reach = ca.SX.sym("base", 2), ca.SX.sym("pads", 2, legs), ca.SX.sym("reach", 2)
    gap = pads - ca.repmat(base, 1, legs)
    squared = ca.sum1(gap * gap)
    slack = ca.vertcat(squared - reach[0] ** 2, reach[1] ** 2 - squared)
    return ca.Function("reach_annulus", [base, pads, reach], [ca.reshape(slack, 2 * legs, 1)],
                       ["base", "pads", "reach"], ["slack"])


def constrain(problem):
    knots = problem.knot_symbols
    legs = knots[0].pads.shape[1]
    slack = mapped(_annulus_function(legs), len(knots), stack(knots, "base"), stack(knots, "pads"),
                   problem.params["reach"])
    return [Rows(FAMILY, "reach[0] <= |pad - base| <= reach[1]", slack, knot_ids(knots), 0.0, float("inf"))]
