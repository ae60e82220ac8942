"""Two-leg stance at liftoff (Rimon et al. Sec. V-C, eqs. 20-22). Enforced at liftoff knots only.

When a leg lifts, the two legs that stay carry the body alone. Frictionless
equilibrium puts the COM on the vertical through ``p``, the intersection of
their normal lines (``line_x`` of `models.stability.multipliers_function(2)`);
stability needs ``kappa_G < 0`` (eq. 20, `models.stability.kappa_G_function`),
here ``kappa_G <= -kappa_margin``. Whether the two normals positively span the
vertical (Prop. 5.1) depends only on the segments, so `planner.nlp.solve` checks it
before building the NLP. The two-leg multipliers are also reported at swing
knots, where the same two legs are loaded.
"""

import casadi as ca

from models.stability import kappa_G_function, multipliers_function

from planner.nlp.assembly import Body
from planner.nlp.constraints.rows import Rows, knot_ids
from planner.plan.schedule import LIFTOFF, SWING

FAMILY = "liftoff"


def two_leg_p(view):
    """``(kappa_G, p, y_max)`` of ``view``'s two loaded contacts (eq. 20, the lifted pad's curvature)."""
    curvature = ca.repmat(view.param("pad_curvature"), 1, 2)
    kappa_g, p, _, y_max = kappa_G_function()(view.points, view.normals, curvature, ca.DM.zeros(1, 2), view.com)
    return kappa_g, p, y_max


def constrain(problem):
    two_leg = problem.view([i for i, knot in enumerate(problem.knots) if knot.kind in (LIFTOFF, SWING)])
    lam, _ = multipliers_function(2)(two_leg.points, two_leg.normals, two_leg.com)
    problem.report["lambda"].append((knot_ids(two_leg), Body("two_leg_lambda", two_leg.template, lam)))

    view = problem.view([i for i, knot in enumerate(problem.knots) if knot.kind == LIFTOFF])
    _, line_x = multipliers_function(2)(view.points, view.normals, view.com)
    kappa_g, p, y_max = two_leg_p(view)
    for name, value in (("kappa_G", kappa_g), ("p", p), ("y_max", y_max)):
        problem.report[name].append((knot_ids(view), Body(f"liftoff_{name}", view.template, value)))
    return [
        Rows(FAMILY, "COM on the two-leg equilibrium line (com_x = p_x)", view.template, view.com[0] - line_x,
             knot_ids(view), 0.0, 0.0),
        Rows(FAMILY, "kappa_G <= -kappa_margin (eq. 20)", view.template, kappa_g + view.param("kappa_margin"),
             knot_ids(view), -float("inf"), 0.0),
    ]
