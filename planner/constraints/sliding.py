"""Bounded sliding while a leg swings (Rimon et al. Lemmas 6.1-6.2). Enforced at the swing knots
after liftoff and at the touchdown knot that ends each swing.

Lifting a leg moves the COM by ``shift = com - com0`` from its liftoff value
``com0``; the frictionless two-leg stance then turns by ``delta_theta`` (eq. 25)
and, released at rest, swings up to ``2 delta_theta``. The shift must stay in
the cone ``|dx| <= theta_max / 2 (y_max - com_y)`` of Lemma 6.2 (both smooth
sides of `models.sliding.sliding_margin_function` >= 0). ``theta_max`` comes
from the scenario's sliding tolerance as in `models.sliding.theta_max_from_tolerance`:
a rotation ``theta`` about ``p`` moves contact ``i`` by ``arm_i theta`` with
``arm_i = |rho_i - r_B|`` on a straight segment (`sliding_lever_arms`), so the
cone is imposed once per loaded contact with ``theta_max_i = tolerance / arm_i``;
together they are the cone of the worst contact, without a non-smooth max.
Caveat: the terrain is straight at every contact (kappa_A = 0).
"""

import casadi as ca

from models.stability import kappa_G_function
from models.sliding import sliding_margin_function

from ..schedule import STANCE, SWING
from .rows import Rows, knot_ids, mapped, stack

FAMILY = "bounded_sliding"


def sliding_knots(problem):
    """Swing knots after liftoff and touchdown knots: where the two-leg stance may swing (Lemma 6.2)."""
    return [s for s in problem.knot_symbols if s.knot.kind == SWING or (s.knot.kind == STANCE and s.knot.touchdown)]


def constrain(problem):
    knots = sliding_knots(problem)
    # the cone of each knot is the one of its swing's liftoff: that stance's contacts and COM
    if not knots:
        return []
    liftoffs = [problem.knot_symbols[problem.schedule.liftoff_knot(s.knot.swing)] for s in knots]
    count = len(knots)
    points, normals = stack(liftoffs, "points"), stack(liftoffs, "normals")
    curvature = ca.repmat(problem.params["pad_curvature"], 1, 2 * count)
    _, p, _, _ = mapped(kappa_G_function(), count, points, normals, curvature, ca.DM.zeros(1, 2 * count),
                        stack(liftoffs, "com"))
    twice = [j // 2 for j in range(2 * count)]          # each knot once per loaded contact
    rho = ca.sum1((p[:, twice] - points) * normals)     # p = x_i + rho_i n_i
    arms = ca.fabs(rho - 1.0 / problem.params["pad_curvature"])
    theta_max = problem.params["sliding_tolerance"] / arms
    _, delta_theta, sides, _ = mapped(
        sliding_margin_function(), 2 * count, stack(liftoffs, "points", 2), stack(liftoffs, "normals", 2),
        ca.repmat(curvature, 1, 2), ca.DM.zeros(1, 4 * count), stack(liftoffs, "com", 2), stack(knots, "com", 2),
        theta_max)
    problem.report["delta_theta"].append((knot_ids(knots), delta_theta[:, ::2]))
    problem.report["footprint"].append((knot_ids(knots), ca.reshape(ca.fabs(delta_theta) * arms, 2, count)))
    sides = ca.reshape(sides, 4, count)
    problem.report["sliding_side"].append((knot_ids(knots), sides))
    return [Rows(FAMILY, "COM shift inside the Lemma 6.2 cone of each loaded contact",
                 sides, knot_ids(knots), 0.0, float("inf"))]
