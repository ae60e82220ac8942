"""Strong equilibrium re-checked at a knot or a touchdown instant (condition ``strong_equilibrium`` of `climb verify`).

For every box vertex, `models.contact_modes.strongly_balanced` decides whether
the plan's locked body (`planner.plan.body`), at rest on the loaded contacts with the
vertex wrench, can start any motion other than staying still (Pang & Trinkle):
exactly, by the closed-form contact modes where they are conclusive and by the
4^k-LP enumeration of `models.strong_equilibrium` otherwise. The recorded slack is
the closed-form strong margin (`models.contact_modes.strong_margin`). Plans with
``stability.equilibrium = "weak"`` are not checked (the plan stores the internal
force they rely on instead).

The margins and decisions of every knot are evaluated in one batch
(`StrongDecisions`, `models.contact_modes.strong_decisions`) before the knots are
checked; a stance the batch does not hold is decided on its own.
"""

from models.contact_modes import strong_decisions
from models.errors import ModelInputError

from planner.plan.body import radius_of_gyration

CONDITION = "strong_equilibrium"


class StrongDecisions:
    """``(StrongMargin, strong)`` per box vertex of stances at rest, looked up by (contacts, com, radius).

    ``stances``: (contacts, com, radius) of every stance the checks will ask for, decided at once by
    `models.contact_modes.strong_decisions`; any other is decided when asked (the same numbers).
    """

    def __init__(self, scenario, stances, tol):
        self.vertices, self.tol = scenario.disturbance.vertices(), tol
        stances = list({_key(*stance): stance for stance in stances}.values())
        try:
            decided = strong_decisions(stances, self.vertices, tol)
        except ModelInputError:     # a stance that cannot be evaluated: each is decided when asked (and fails then)
            stances, decided = [], []
        self._known = {_key(*stance): results for stance, results in zip(stances, decided)}

    def __call__(self, contacts, com, radius):
        key = _key(contacts, com, radius)
        if key not in self._known:
            self._known[key] = strong_decisions([(contacts, com, radius)], self.vertices, self.tol)[0]
        return self._known[key]


def _key(contacts, com, radius):
    return tuple(contacts), tuple(float(x) for x in com), float(radius)


def knot_radius(knot, scenario):
    """[m] the radius of gyration of the plan's locked body at ``knot`` (a `PlanKnot`)."""
    return radius_of_gyration(knot.com, knot.base, knot.pads, scenario.robot)


def check_strong(contacts, knot, scenario, check, who, decisions=None):
    """Record ``strong_equilibrium`` for ``contacts`` at the COM of ``knot`` (a `PlanKnot`) on ``check``;
    ``decisions``: the `StrongDecisions` of the plan (None: decided here)."""
    if scenario.stability.equilibrium != "strong":
        return
    if decisions is None:
        decisions = StrongDecisions(scenario, (), check.tol)
    results = decisions(contacts, knot.com, knot_radius(knot, scenario))
    for vertex, (closed_form, strong) in zip(decisions.vertices, results):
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
