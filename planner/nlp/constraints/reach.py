"""Leg reach: every pad within the annulus ``reach = [lo, hi]`` around the base, at the knots and between them.

The legs' kinematic structure is ignored (Rimon et al. Sec. VI-C): only the
base-to-pad vector ``D = pad - base`` is bounded. Between knots ``D`` moves on a
straight line (`planner.plan.motion`).

Outer bound, every knot: ``|D|^2 <= hi^2``. The disc is convex, so both ends of an
interval inside it keep the whole interval inside.

Inner bound, every interval and leg: ``u . D0 >= lo`` and ``u . D1 >= lo`` with
``u = (D0 + D1) / |D0 + D1|``, the direction at the interval's middle. ``u . D(t)`` is
affine in t, so it stays >= lo on the whole interval, and ``|D(t)| >= u . D(t)``: the
leg never gets shorter than ``lo`` between the knots (a sufficient condition, tight
when ``D`` keeps its direction; the knot bound ``|D| >= lo`` follows from it). Written
without the division, ``(D0 + D1) . Dj >= lo |D0 + D1|`` also holds at ``D0 + D1 = 0``,
where ``u`` is undefined (a pad passing through the base); the third row,
``|D0 + D1|^2 >= 4 lo^2`` (the middle of the interval outside the disc), excludes that.
"""

import casadi as ca

from planner.nlp.constraints.rows import Rows, knot_ids

FAMILY = "reach"


def _outer_function(legs):
    base, pads, reach = ca.SX.sym("base", 2), ca.SX.sym("pads", 2, legs), ca.SX.sym("reach", 2)
    gap = pads - ca.repmat(base, 1, legs)
    return ca.Function("reach_outer", [base, pads, reach], [(reach[1] ** 2 - ca.sum1(gap * gap)).T],
                       ["base", "pads", "reach"], ["slack"])


def _inner_function(legs):
    base0, pads0 = ca.SX.sym("base0", 2), ca.SX.sym("pads0", 2, legs)
    base1, pads1 = ca.SX.sym("base1", 2), ca.SX.sym("pads1", 2, legs)
    reach = ca.SX.sym("reach", 2)
    d0, d1 = pads0 - ca.repmat(base0, 1, legs), pads1 - ca.repmat(base1, 1, legs)
    middle = d0 + d1
    norm = ca.sqrt(ca.sum1(middle * middle))
    slack = ca.vertcat(ca.sum1(middle * d0) - reach[0] * norm, ca.sum1(middle * d1) - reach[0] * norm,
                       ca.sum1(middle * middle) - 4 * reach[0] ** 2)
    return ca.Function("reach_inner", [base0, pads0, base1, pads1, reach], [ca.reshape(slack, 3 * legs, 1)],
                       ["base0", "pads0", "base1", "pads1", "reach"], ["slack"])


def constrain(problem):
    count = len(problem.knots)
    view = problem.view(range(count))
    legs = view.pads.shape[1]
    rows = [Rows(FAMILY, "|pad - base| <= reach[1] at the knots", view.template,
                 _outer_function(legs)(view.base, view.pads, view.param("reach")), knot_ids(view), 0.0, float("inf"))]
    if count > 1:
        first = problem.view(range(count - 1))
        second = problem.view(range(1, count), first.template, "next_")
        inner = _inner_function(legs)(first.base, first.pads, second.base, second.pads, first.param("reach"))
        rows.append(Rows(FAMILY, "|pad - base| >= reach[0] between the knots (supporting line at the middle)",
                         first.template, inner, knot_ids(first), 0.0, float("inf")))
    return rows
