"""Strong equilibrium re-checked at a knot or a touchdown instant (condition ``strong_equilibrium`` of `climb verify`).

For every box vertex, `models.contact_modes.strongly_balanced` decides whether
the plan's locked body (`planner.body`), at rest on the loaded contacts with the
vertex wrench, can start any motion other than staying still (Pang & Trinkle):
exactly, by the closed-form contact modes where they are conclusive and by the
4^k-LP enumeration of `models.strong_equilibrium` otherwise. The recorded slack is
the closed-form strong margin (`models.contact_modes.strong_margin`). Plans with
``stability.equilibrium = "weak"`` are not checked (the plan stores the internal
force they rely on instead).
"""

from models.contact_modes import strong_margin, strongly_balanced

from .body import radius_of_gyration

CONDITION = "strong_equilibrium"


def check_strong(contacts, knot, scenario, check, who):
    """Record ``strong_equilibrium`` for ``contacts`` at the COM of ``knot`` (a `PlanKnot`) on ``check``."""
    if scenario.stability.equilibrium != "strong":
        return
    radius = radius_of_gyration(knot.com, knot.base, knot.pads, scenario.robot)
    for vertex in scenario.disturbance.vertices():
        closed_form = strong_margin(contacts, knot.com, vertex, radius)
        strong = strongly_balanced(contacts, knot.com, vertex, radius, tol=check.tol)
        p, q = vertex.force[0], vertex.torque
        # the margin where the exact decision agrees with its sign (degenerate geometry: the LPs decided)
        slack = max(closed_form.margin, 0.0) if strong else min(closed_form.margin, -2 * check.tol)
        check.slack(CONDITION, slack, lambda: (
            f"box vertex p = {p:g}, q = {q:g}: {who} are not in strong equilibrium: the contact mode "
            f"{_describe(closed_form.mode)} can start a motion from rest (acceleration "
            f"{', '.join(f'{a:.3g}' for a in closed_form.acceleration)}); the LP would hold the body, a "
            f"position-controlled robot may not (Pang & Trinkle)"))


def _describe(mode):
    return "(" + ", ".join(f"pad {i}: {m}" for i, m in enumerate(mode)) + ")"
