"""Footprints stay on their segments through the bounded-sliding excursion (Rimon et al. Lemmas 6.1-6.2).
Enforced at the swing knots after liftoff and at the touchdown knot that ends each swing.

Lemmas 6.1-6.2 assume that both loaded pads keep rolling on their straight segments
while the stance swings. Released at rest with the COM shifted from its liftoff
value, the stance rolls to ``2 theta_eq`` and back (`models.sliding.exact_excursion`,
exact for round pads on straight segments), which moves each footprint along its
segment by ``travel_i`` (`models.sliding.footprint_excursion_function`). The
footprint at the far end, ``s_i + travel_i``, must stay in ``[0, length_i]``. The
contacts and ``p`` are the liftoff stance's, as in `constraints.sliding`.

Caveat: the far end of the excursion is constrained; the travel in between is a
sinusoid in the rotation that is monotone over such small angles unless the lever
arm nearly vanishes (then it hardly moves): `climb verify` checks the exact extreme
over the whole excursion and over the interval between knots.
"""

import casadi as ca

from models.sliding import footprint_excursion_function

from planner.nlp.assembly import Body
from planner.nlp.constraints.rows import Rows, knot_ids
from planner.nlp.constraints.sliding import sliding_views

FAMILY = "footprint_on_segment"


def constrain(problem):
    views = sliding_views(problem)
    if views is None:
        return []
    view, liftoff = views
    curvature = ca.repmat(liftoff.param("pad_curvature"), 1, 2)
    travel, _ = footprint_excursion_function()(liftoff.points, liftoff.normals, curvature, view.com)
    far = ca.vertcat(*liftoff.support_s) + travel
    room = ca.vertcat(far, ca.vertcat(*liftoff.support_length) - far)
    ids = knot_ids(view)
    problem.report["excursion"].append((ids, Body("footprint_excursion", view.template, travel)))
    problem.report["footprint_room"].append((ids, Body("footprint_room", view.template, room)))
    return [Rows(FAMILY, "footprint at the far end of the excursion in [0, segment length]", view.template, room, ids,
                 0.0, float("inf"))]
