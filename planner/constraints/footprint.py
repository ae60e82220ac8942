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

from .rows import Rows, knot_ids, mapped, stack
from .sliding import sliding_knots

FAMILY = "footprint_on_segment"


def constrain(problem):
    knots = sliding_knots(problem)
    if not knots:
        return []
    liftoffs = [problem.knot_symbols[problem.schedule.liftoff_knot(s.knot.swing)] for s in knots]
    curvature = ca.repmat(problem.params["pad_curvature"], 1, 2 * len(knots))
    travel, _ = mapped(footprint_excursion_function(), len(knots), stack(liftoffs, "points"),
                       stack(liftoffs, "normals"), curvature, stack(knots, "com"))
    s = ca.horzcat(*[ca.vertcat(*liftoff.support_s) for liftoff in liftoffs])
    length = ca.horzcat(*[ca.vertcat(*liftoff.support_length) for liftoff in liftoffs])
    far = s + travel
    problem.report["excursion"].append((knot_ids(knots), travel))
    problem.report["footprint_room"].append((knot_ids(knots), ca.vertcat(far, length - far)))
    return [Rows(FAMILY, "footprint at the far end of the excursion in [0, segment length]",
                 ca.vertcat(far, length - far), knot_ids(knots), 0.0, float("inf"))]
