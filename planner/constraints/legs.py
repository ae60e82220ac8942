"""Legs above the terrain: no base-to-pad leg crosses the terrain, at the knots or between them.

A leg is the straight segment from the base ``b`` to its pad ``p``. With both ends above
the terrain it dips under it exactly when a peak vertex ``w`` within the leg's span lies
above the leg. With ``dx = p_x - b_x``, ``cross(p - b, w - b) = dx (w_y - y_leg(w_x))``, so

    g = -dx cross(p - b, w - b) = dx^2 (y_leg(w_x) - w_y) >= 0

says that the leg passes above ``w``, whichever side of the base the pad is on, and degrades
to ``0 >= 0`` for a vertical leg. `planner.solve.leg_vertices` selects the (leg, peak) pairs:
peaks within the leg's span at either end of an interval.

Between knots base and pad move on straight lines (`planner.motion`), so ``g(t)`` is the
product of ``-dx(t)`` (affine) and ``cross(D(t), W(t))`` (quadratic, ``D = p - b``, ``W = w - b``):
a cubic in the interval parameter. Its Bernstein coefficients are ``g(0)``,
``(2 p0 q1 + p1 q0) / 3``, ``(p0 q2 + 2 p1 q1) / 3`` and ``g(1)`` (``p0, p1`` those of
``-dx``; ``q0 = cross(D0, W0)``, ``q1 = (cross(D0, W1) + cross(D1, W0)) / 2``, ``q2 = cross(D1, W1)``);
all four >= 0 keep the whole cubic >= 0 (convex-hull property). Caveats: the pairs are chosen
at the selection configuration (guess, then solution), and a peak outside a leg's span is only
kept under the leg's extended line (a restriction, never a gap); `climb verify` checks every
leg against the whole terrain exactly.
"""

import casadi as ca

from .rows import Rows

FAMILY = "leg_terrain"


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def _end_function():
    base, pad, vertex = ca.SX.sym("base", 2), ca.SX.sym("pad", 2), ca.SX.sym("vertex", 2)
    return ca.Function("leg_above_peak", [base, pad, vertex],
                       [-(pad[0] - base[0]) * _cross(pad - base, vertex - base)],
                       ["base", "pad", "vertex"], ["g"])


def _middle_function():
    names = ("base0", "pad0", "base1", "pad1", "vertex")
    b0, p0, b1, p1, w = (ca.SX.sym(n, 2) for n in names)
    d0, d1, w0, w1 = p0 - b0, p1 - b1, w - b0, w - b1
    q0, q1, q2 = _cross(d0, w0), 0.5 * (_cross(d0, w1) + _cross(d1, w0)), _cross(d1, w1)
    e0, e1 = -d0[0], -d1[0]
    return ca.Function("leg_above_peak_bernstein", [b0, p0, b1, p1, w],
                       [ca.vertcat((2 * e0 * q1 + e1 * q0) / 3, (e0 * q2 + 2 * e1 * q1) / 3)],
                       list(names), ["g"])


def constrain(problem):
    structure, index = problem.structure, problem.indices
    rows = []
    ends, middles = structure.leg_ends, structure.leg_middles
    vertices = index.p("leg_vertex")
    if ends:
        view = problem.view([k for k, _, _ in ends])
        vertex = view.template.field("leg_vertex", vertices[:, :len(ends)])
        rows.append(Rows(FAMILY, "terrain peak below the leg at the knot", view.template,
                         _end_function()(view.base, view.pad([leg for _, leg, _ in ends]), vertex),
                         [k for k, _, _ in ends], 0.0, float("inf")))
    if middles:
        legs = [leg for _, leg, _ in middles]
        first = problem.view([k for k, _, _ in middles])
        second = problem.view([k + 1 for k, _, _ in middles], first.template, "next_")
        vertex = first.template.field("leg_vertex", vertices[:, len(ends):len(ends) + len(middles)])
        rows.append(Rows(FAMILY, "terrain peak below the leg between the knots (Bernstein coefficients)", first.template,
                         _middle_function()(first.base, first.pad(legs), second.base, second.pad(legs), vertex),
                         [k for k, _, _ in middles], 0.0, float("inf")))
    return rows
