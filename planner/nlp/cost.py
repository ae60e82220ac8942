"""The cost: a named, weighted sum of documented terms (weights from the scenario's ``[cost]``).

robustness   ``- mean_k sigma_k`` [-]: minus the mean force margin over the knots
             (`planner.nlp.transcription`, `constraints.equilibrium`: every cone-edge
             multiplier of knot k is >= sigma_k, weight-relative). Larger margins keep every contact force
             further inside its friction cone for every wrench of the box, i.e.
             the COM deeper inside the robust region of Or & Rimon Thm. 2.
sliding      ``sum delta_theta^2`` [rad^2] over the swing and touchdown knots: the
             predicted rotation of the two-leg stance while a leg swings (eq. 25,
             `constraints.sliding`); less rotation, less footprint sliding.
smoothness   ``sum |base_{k+1} - base_k|^2 + sum |pad_{k+1} - pad_k|^2`` [m^2] over
             consecutive knots: short, evenly spread motion of the base and of the
             swinging pad (from its old foothold through the air to the new one).

Every term is a deterministic function of the decision variables, so the
optimal cost of a scenario is reproducible (tests/golden_costs.json).
"""

from collections import defaultdict

import casadi as ca

from planner.nlp.assembly import Body, Template
from planner.nlp.constraints.sliding import sliding_cone, sliding_views

TERMS = ("robustness", "sliding", "smoothness")   # order of the ``weights`` parameter


def cost_bodies(problem):
    """``[(term name, Body)]``: each term is the sum of its bodies' outputs over their calls."""
    return [("robustness", _robustness(problem)), *[("sliding", b) for b in _sliding(problem)],
            *[("smoothness", b) for b in _smoothness(problem)]]


def _robustness(problem):
    count = len(problem.knots)
    template = Template(count, problem.indices.nx)
    sigma = template.field("sigma", problem.indices.sigma[None, :])
    return Body("cost_robustness", template, -sigma / count)


def _sliding(problem):
    views = sliding_views(problem)
    if views is None:
        return []
    delta_theta, _, _ = sliding_cone(problem, *views)
    return [Body("cost_sliding", views[0].template, delta_theta ** 2)]


def _smoothness(problem):
    """One body per number of moving pads (a pad that stays on its foothold adds nothing)."""
    pads = problem.indices.pads
    by_count = defaultdict(list)
    for k in range(len(problem.knots) - 1):
        moving = [leg for leg in range(pads.shape[1]) if (pads[k, leg] != pads[k + 1, leg]).any()]
        by_count[len(moving)].append((k, moving))
    bodies = []
    for count, calls in sorted(by_count.items()):
        first = problem.view([k for k, _ in calls])
        second = problem.view([k + 1 for k, _ in calls], first.template, "next_")
        total = ca.sumsqr(second.base - first.base)
        for j in range(count):
            legs = [moving[j] for _, moving in calls]
            total += ca.sumsqr(second.pad(legs) - first.pad(legs))
        bodies.append(Body(f"cost_smoothness_{count}", first.template, total))
    return bodies
