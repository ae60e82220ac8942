"""Robust frictional equilibrium (Or & Rimon eq. 1, Theorems 1-2). Enforced at every knot.

For each of the four vertices ``(p, q)`` of the disturbance box, the cone-edge
multipliers of the loaded contacts (``sigma + excess``, both ``>= 0`` as variable
bounds, see `planner.nlp.transcription`) balance the
weight-relative wrench ``(p, -1, q)`` acting at the COM: the residual of
`models.equilibrium.equilibrium_residual_function` is zero. A COM meeting this
for the four vertices is in the robust region R(W) (Theorem 2): the region of a
box is the intersection of its vertex regions. Three loaded contacts at stance
knots, the two that stay at liftoff and swing knots (the lifted pad carries
nothing). Caveat: enforced at the knots only, not between them.

The force margin ``sigma`` of a knot bounds all its multipliers from below. For a
given box vertex the largest such ``sigma`` is zero exactly when the COM is on
the boundary of that vertex's region (the LP's optimal face has a zero
multiplier), so ``sigma > 0`` means strictly inside the robust region, every
contact force strictly inside its friction cone (the robustness cost term).
"""

import casadi as ca

from models.equilibrium import equilibrium_residual_function

from planner.nlp.constraints.rows import Rows, knot_ids

FAMILY = "robust_equilibrium"


def residuals(support, com, box, vertices):
    """The eq. (1) residuals (3 x vertices) of ``support``'s multipliers for every box vertex."""
    k = support.points.shape[1]
    return equilibrium_residual_function(k).map(vertices)(
        ca.repmat(support.points, 1, vertices), ca.repmat(support.normals, 1, vertices),
        ca.repmat(support.mu, 1, vertices), ca.repmat(com, 1, vertices), support.forces, box)


def constrain(problem):
    rows = []
    for k in (3, 2):
        knots = [i for i, knot in enumerate(problem.knots) if len(knot.support) == k]
        if not knots:
            continue
        view = problem.view(knots)
        out = residuals(view, view.com, view.param("box"), problem.vertices)
        rows.append(Rows(FAMILY, f"eq. (1) residual, {k} loaded contacts, 4 box vertices", view.template, out,
                         knot_ids(view), 0.0, 0.0))
    return rows
