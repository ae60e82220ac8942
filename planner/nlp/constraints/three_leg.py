"""Three-leg stability (Rimon et al. Theorem 1, Sec. V-D). Enforced at every stance knot.

The frictionless multipliers ``lambda`` of `models.stability.multipliers_function(3)`
(``sum lambda_i n_i = e``, ``sum lambda_i cross(x_i, n_i) = c_x``) are all at least
``lambda_margin``: the gravity wrench is inside the normal cone, so the stance is
stable with curvature playing no role. Not at liftoff knots: there the COM is on
the two-leg equilibrium line, the boundary of the three-leg strip, where the
lifted leg's lambda is zero (`liftoff`). Touchdown knots are stance knots.
"""

from models.stability import multipliers_function

from planner.nlp.assembly import Body
from planner.nlp.constraints.rows import Rows, knot_ids
from planner.plan.schedule import STANCE

FAMILY = "three_leg_lambda"


def constrain(problem):
    view = problem.view([i for i, knot in enumerate(problem.knots) if knot.kind == STANCE])
    lam = multipliers_function(3)(view.points, view.normals, view.com)
    problem.report["lambda"].append((knot_ids(view), Body("three_leg_lambda", view.template, lam)))
    return [Rows(FAMILY, "lambda_i >= lambda_margin", view.template, lam - view.param("lambda_margin"),
                 knot_ids(view), 0.0, float("inf"))]
