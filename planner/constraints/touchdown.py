"""Robust two-leg equilibrium at the touchdown instant (Or & Rimon eq. 1, Theorems 1-2). Enforced at touchdown knots.

When the swinging pad reaches its new foothold it carries nothing yet: at that
instant only the two legs that carried the swing hold the body, at the touchdown
knot's COM. For each of the four box vertices their cone-edge multipliers
(``sigma + excess``, the touchdown knot's own force margin ``sigma``, so the
robustness term counts the weaker of its two stances) balance the weight-relative
wrench ``(p, -1, q)``, as in `constraints.equilibrium`. Together with the last swing
knot (two legs, same contacts) this holds on the whole interval that ends at the
touchdown: the robust region is convex and the COM moves on a straight line there
(`planner.motion`).
"""

import casadi as ca

from models.equilibrium import equilibrium_residual_function

from .rows import Rows, knot_ids, mapped

FAMILY = "touchdown_equilibrium"


def constrain(problem):
    knots = [s for s in problem.knot_symbols if s.knot.touchdown]
    if not knots:
        return []
    vertices = problem.vertices

    def repeated(attribute):
        return ca.horzcat(*[getattr(s.carried, attribute) for s in knots for _ in range(vertices)])

    out = mapped(equilibrium_residual_function(2), len(knots) * vertices, repeated("points"), repeated("normals"),
                 repeated("mu"), ca.horzcat(*[s.com for s in knots for _ in range(vertices)]),
                 ca.horzcat(*[s.carried.forces for s in knots]), ca.repmat(problem.params["box"], 1, len(knots)))
    return [Rows(FAMILY, "eq. (1) residual at the touchdown instant, the two legs that carried the swing, "
                         "4 box vertices", ca.reshape(out, 3 * vertices, len(knots)), knot_ids(knots), 0.0, 0.0)]
