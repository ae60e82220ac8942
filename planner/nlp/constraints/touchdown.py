"""Robust two-leg equilibrium at the touchdown instant (Or & Rimon eq. 1, Theorems 1-2). Enforced at touchdown knots.

When the swinging pad reaches its new foothold it carries nothing yet: at that
instant only the two legs that carried the swing hold the body, at the touchdown
knot's COM. For each of the four box vertices their cone-edge multipliers
(``sigma + excess``, the touchdown knot's own force margin ``sigma``, so the
robustness term counts the weaker of its two stances) balance the weight-relative
wrench ``(p, -1, q)``, as in `constraints.equilibrium`. Together with the last swing
knot (two legs, same contacts) this holds on the whole interval that ends at the
touchdown: the robust region is convex and the COM moves on a straight line there
(`planner.plan.motion`).
"""

from planner.nlp.constraints.equilibrium import residuals
from planner.nlp.constraints.rows import Rows, knot_ids

FAMILY = "touchdown_equilibrium"


def constrain(problem):
    knots = [i for i, knot in enumerate(problem.knots) if knot.touchdown]
    if not knots:
        return []
    view = problem.view(knots)
    out = residuals(view.carried, view.com, view.param("box"), problem.vertices)
    return [Rows(FAMILY, "eq. (1) residual at the touchdown instant, the two legs that carried the swing, "
                         "4 box vertices", view.template, out, knot_ids(view), 0.0, 0.0)]
