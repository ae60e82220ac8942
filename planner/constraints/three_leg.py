"""Three-leg stability (Rimon et al. Theorem 1, Sec. V-D). Enforced at every stance knot.

The frictionless multipliers ``lambda`` of `models.stability.multipliers_function(3)`
(``sum lambda_i n_i = e``, ``sum lambda_i cross(x_i, n_i) = c_x``) are all at least
``lambda_margin``: the gravity wrench is inside the normal cone, so the stance is
stable with curvature playing no role. Not at liftoff knots: there the COM is on
the two-leg equilibrium line, the boundary of the three-leg strip, where the
lifted leg's lambda is zero (`liftoff`). Touchdown knots are stance knots.
"""

from models.stability import multipliers_function

from ..schedule import STANCE
from .rows import Rows, knot_ids, mapped, stack

FAMILY = "three_leg_lambda"


def constrain(problem):
    knots = [s for s in problem.knot_symbols if s.knot.kind == STANCE]
    lam = mapped(multipliers_function(3), len(knots), stack(knots, "points"), stack(knots, "normals"),
                 stack(knots, "com"))
    problem.report["lambda"].append((knot_ids(knots), lam))
    return [Rows(FAMILY, "lambda_i >= lambda_margin", lam - problem.params["lambda_margin"],
                 knot_ids(knots), 0.0, float("inf"))]
