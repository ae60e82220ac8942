"""The motion between knots: how every body of a plan moves from one knot to the next (the plan's motion model).

Between consecutive knots ``k`` and ``k + 1`` of a plan (in plan order, across phase
boundaries) the base and every pad move on straight lines at one common parameter
``t`` in [0, 1]::

    base(t) = (1 - t) base_k + t base_{k+1}        pad_i(t) = (1 - t) pad_i,k + t pad_i,k+1

A pad resting on a foothold at both knots does not move; only the swinging pad does:
from its old foothold (liftoff knot) through the air knots to its new foothold
(touchdown knot). The COM, a fixed-mass-weighted mean of base and pads, is then affine
in ``t`` too, which is what lets the convex conditions be checked at the knots only
(docs/planning.md, "Between knots").

Loaded legs of an interval: the pads that rest on a foothold at both of its knots. So
the interval that ends at a liftoff is three-legged (the lifted pad carries its load
until the liftoff instant), and the interval that ends at a touchdown is two-legged (the
pad arrives carrying nothing): the *touchdown instant* is a two-leg stance at the
touchdown knot's COM.

The swinging pad must clear the terrain by ``robot.pad_clearance`` between air knots.
On the first interval of a swing (leaving its foothold) and the last one (arriving at the
new foothold) the required clearance grows linearly from 0 at the foothold to
``pad_clearance`` at the air knot (`required_pad_clearance`).
"""

from dataclasses import dataclass

import numpy as np

MODEL = "straight-lines"   # the plan file's "motion" field: the model above
"""Every body on a straight line between consecutive knots, all at one common parameter t in [0, 1]."""


@dataclass(frozen=True)
class Interval:
    """The motion from one knot to the next, in plain numbers.

    start, end : (phase, knot) of its two knots (plan indexing)
    base : (2, 2)            # [m] base at t = 0 and t = 1
    pads : (2, legs, 2)      # [m] every pad at t = 0 and t = 1
    loaded : tuple           # legs whose pads rest on a foothold during the whole interval
    swinging : int | None    # the leg whose pad moves (None when no pad moves)
    lifts, lands : bool      # the swinging pad leaves its foothold at t = 0 / reaches its new one at t = 1
    rests : (bool, bool)     # its start / end knot is a liftoff or a touchdown knot, where a timed robot stops
    """

    start: tuple
    end: tuple
    base: np.ndarray
    pads: np.ndarray
    loaded: tuple
    swinging: int | None
    lifts: bool
    lands: bool
    rests: tuple = (False, False)


def knot_list(plan):
    """``[(phase, index, PlanKnot, grounded legs)]`` in plan order; grounded: pads resting on a foothold."""
    out = []
    for p, phase in enumerate(plan.phases):
        for i, knot in enumerate(phase.knots):
            in_air = phase.kind == "swing" and i > 0
            legs = range(len(knot.pads))
            out.append((p, i, knot, tuple(leg for leg in legs if not (in_air and leg == phase.swing_leg))))
    return out


def intervals(plan):
    """Every `Interval` of ``plan`` (a `planner.plan.document.Plan`), in plan order."""
    knots = knot_list(plan)
    out = []
    for (p0, i0, k0, ground0), (p1, i1, k1, ground1) in zip(knots, knots[1:]):
        pads = np.array([k0.pads, k1.pads], dtype=float)
        swing_leg = plan.phases[p1].swing_leg if plan.phases[p1].kind == "swing" else plan.phases[p0].swing_leg
        in_air = swing_leg is not None and (swing_leg not in ground0 or swing_leg not in ground1)
        swinging = swing_leg if in_air else None
        loaded = tuple(leg for leg in ground0 if leg in ground1 and leg != swinging)
        out.append(Interval(start=(p0, i0), end=(p1, i1), base=np.array([k0.base, k1.base], dtype=float),
                            pads=pads, loaded=loaded, swinging=swinging,
                            lifts=swinging is not None and k0.liftoff,
                            lands=swinging is not None and k1.touchdown,
                            rests=(k0.liftoff or k0.touchdown, k1.liftoff or k1.touchdown)))
    return out


def required_pad_clearance(interval, pad_clearance):
    """(at t = 0, at t = 1) [m] the swinging pad's required clearance, linear in between (module doc)."""
    return (0.0 if interval.lifts else pad_clearance, 0.0 if interval.lands else pad_clearance)
