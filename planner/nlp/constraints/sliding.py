"""Bounded sliding while a leg swings (Rimon et al. Lemmas 6.1-6.2), under every inertial wrench of the budget.
Enforced at the swing knots after liftoff and at the touchdown knot that ends each swing.

Lifting a leg moves the COM by ``shift = com - com0`` from its liftoff value
``com0``; the frictionless two-leg stance then turns by ``delta_theta`` (eq. 25)
and, released at rest, swings up to ``2 delta_theta``. The shift must stay in
the cone ``|dx| <= theta_max / 2 (y_max - com_y)`` of Lemma 6.2. While the robot
moves, the inertial wrench of its masses tilts gravity and adds a moment: in the
box's units (p, q) the stance's potential is that of `models.sliding.tilted_excursion`,
and to first order the cone reads ``|dx + p (c_y - P_y) - q| <= theta_max / 2 ((y_max -
c_y) + p (c_x - Q_x))``. It is affine in (p, q), so it holds for every wrench of the
inertial budget (`Scenario.inertial_budget`: the box minus its external part, which
a timed plan's motion never leaves, `planner.plan.timing`) when it holds at the budget's
four corners: both smooth sides of `models.sliding.tilted_margin_function` >= 0 at
each corner (the quasi-static cone is the corner-free case p = q = 0). ``theta_max`` comes
from the scenario's sliding tolerance as in `models.sliding.theta_max_from_tolerance`:
a rotation ``theta`` about ``p`` moves contact ``i`` by ``arm_i theta`` with
``arm_i = |rho_i - r_B|`` on a straight segment (`sliding_lever_arms`), so the
cone is imposed once per loaded contact with ``theta_max_i = tolerance / arm_i``;
together they are the cone of the worst contact, without a non-smooth max.
Caveat: the terrain is straight at every contact (kappa_A = 0).
"""

import casadi as ca

from models.sliding import sliding_margin_function, tilted_margin_function

from planner.nlp.assembly import Body
from planner.nlp.constraints.liftoff import two_leg_p
from planner.nlp.constraints.rows import Rows, knot_ids
from planner.plan.schedule import STANCE, SWING

FAMILY = "bounded_sliding"


def sliding_views(problem):
    """``(knots, liftoffs)``: `KnotView` of the swing knots after liftoff and the touchdown knots, where the
    two-leg stance may swing (Lemma 6.2), and of their swings' liftoff knots, on one template; None if none."""
    knots = [i for i, k in enumerate(problem.knots) if k.kind == SWING or (k.kind == STANCE and k.touchdown)]
    if not knots:
        return None
    view = problem.view(knots)
    liftoff = problem.view([problem.schedule.liftoff_knot(problem.knots[i].swing) for i in knots], view.template, "liftoff_")
    return view, liftoff


def sliding_cone(problem, view, liftoff):
    """``(delta_theta, sides (4 x 1), arms (1 x 2))`` of one call: eq. (25) and the quasi-static Lemma 6.2 cone per
    contact."""
    curvature = ca.repmat(liftoff.param("pad_curvature"), 1, 2)
    arms = _arms(liftoff)
    theta_max = liftoff.param("sliding_tolerance") / arms
    cone = [sliding_margin_function()(liftoff.points, liftoff.normals, curvature, ca.DM.zeros(1, 2), liftoff.com,
                                      view.com, theta_max[j]) for j in range(2)]
    return cone[0][1], ca.vertcat(cone[0][2], cone[1][2]), arms


def _arms(liftoff):
    """(1 x 2) the lever arm |rho_i - r_B| of each contact of the liftoff stance (`models.sliding.sliding_lever_arms`)."""
    _, p, _ = two_leg_p(liftoff)
    rho = ca.sum1((ca.repmat(p, 1, 2) - liftoff.points) * liftoff.normals)   # p = x_i + rho_i n_i
    return ca.fabs(rho - 1.0 / liftoff.param("pad_curvature"))


def tilted_sides(view, liftoff):
    """(16 x 1) the tilted cone's two sides per contact and corner of the inertial budget (module docstring)."""
    curvature = ca.repmat(liftoff.param("pad_curvature"), 1, 2)
    theta_max = liftoff.param("sliding_tolerance") / _arms(liftoff)
    wrenches = view.param("sliding_wrenches")                               # (2 x 4): the budget's corners
    return ca.vertcat(*[tilted_margin_function()(liftoff.points, liftoff.normals, curvature, liftoff.com, view.com,
                                                  theta_max[j], wrenches[:, c])
                        for c in range(wrenches.shape[1]) for j in range(2)])


def constrain(problem):
    views = sliding_views(problem)
    # the cone of each knot is the one of its swing's liftoff: that stance's contacts and COM
    if views is None:
        return []
    view, liftoff = views
    delta_theta, _, arms = sliding_cone(problem, view, liftoff)
    sides = tilted_sides(view, liftoff)
    ids = knot_ids(view)
    problem.report["delta_theta"].append((ids, Body("sliding_delta_theta", view.template, delta_theta)))
    problem.report["footprint"].append((ids, Body("sliding_footprint", view.template, (ca.fabs(delta_theta) * arms).T)))
    problem.report["sliding_side"].append((ids, Body("sliding_side", view.template, sides)))
    return [Rows(FAMILY, "COM shift inside the Lemma 6.2 cone of each loaded contact, tilted by every corner of the "
                         "inertial budget", view.template, sides, ids, 0.0, float("inf"))]
