"""Two-leg stance at liftoff (Rimon et al. Sec. V-C, eqs. 20-22). Enforced at liftoff knots only.

When a leg lifts, the two legs that stay carry the body alone. Frictionless
equilibrium puts the COM on the vertical through ``p``, the intersection of
their normal lines (``line_x`` of `models.stability.multipliers_function(2)`);
stability needs ``kappa_G < 0`` (eq. 20, `models.stability.kappa_G_function`),
here ``kappa_G <= -kappa_margin``. Whether the two normals positively span the
vertical (Prop. 5.1) depends only on the segments, so `planner.solve` checks it
before building the NLP. The two-leg multipliers are also reported at swing
knots, where the same two legs are loaded.
"""

import casadi as ca

from models.stability import kappa_G_function, multipliers_function

from ..schedule import LIFTOFF, SWING
from .rows import Rows, knot_ids, mapped, stack

FAMILY = "liftoff"


def constrain(problem):
    two_leg = [s for s in problem.knot_symbols if s.knot.kind in (LIFTOFF, SWING)]
    lam, line_x = mapped(multipliers_function(2), len(two_leg), stack(two_leg, "points"),
                         stack(two_leg, "normals"), stack(two_leg, "com"))
    problem.report["lambda"].append((knot_ids(two_leg), lam))

    knots = [s for s in problem.knot_symbols if s.knot.kind == LIFTOFF]
    at_liftoff = [i for i, s in enumerate(two_leg) if s.knot.kind == LIFTOFF]
    com = stack(knots, "com")
    curvature = ca.repmat(problem.params["pad_curvature"], 1, 2 * len(knots))
    kappa_g, p, _, y_max = mapped(kappa_G_function(), len(knots), stack(knots, "points"), stack(knots, "normals"),
                                  curvature, ca.DM.zeros(1, 2 * len(knots)), com)
    problem.report["kappa_G"].append((knot_ids(knots), kappa_g))
    problem.report["p"].append((knot_ids(knots), p))
    problem.report["y_max"].append((knot_ids(knots), y_max))
    return [
        Rows(FAMILY, "COM on the two-leg equilibrium line (com_x = p_x)",
             com[0, :] - line_x[:, at_liftoff], knot_ids(knots), 0.0, 0.0),
        Rows(FAMILY, "kappa_G <= -kappa_margin (eq. 20)",
             kappa_g + problem.params["kappa_margin"], knot_ids(knots), -float("inf"), 0.0),
    ]
