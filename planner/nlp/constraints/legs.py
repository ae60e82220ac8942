"""Legs above the terrain: no base-to-pad leg crosses the terrain, at the knots or between them.

A leg is the straight segment from the base ``b`` to its pad ``p``. With both ends above
the terrain it dips under it exactly when a peak vertex ``w`` within the leg's span lies
above the leg. With ``dx = p_x - b_x``, ``cross(p - b, w - b) = dx (w_y - y_leg(w_x))``, so
the leg passes above ``w`` when ``g = -dx cross(p - b, w - b) = dx^2 (y_leg(w_x) - w_y) >= 0``.

Written so, the row's gradient vanishes as the leg turns vertical (``dx -> 0``): Ipopt's multipliers
of it grew to 1e5 on long climbs, and where the pad passes under the base between knots (``dx``
changes sign) the cubic ``g(t)`` can only stay >= 0 through a double root. So the selection
(`planner.nlp.solve.leg_vertices`) fixes a sign ``s`` per interval, and the rows are two factors with
gradients bounded away from zero:

    s (p_x - r_x) >= 0   and   -s cross(p - b, w - b) >= 0

where ``r`` is a reference the pad stays on one side of: the base (``s = sign(dx)``, when the pad
does not pass under the base on the interval), or else the peak itself (``s = sign(p_x - w_x)``,
when the pad does not pass over the peak's x). While the peak is within the leg's span it lies
between pad and base, so ``sign(dx) = sign(p_x - w_x) = s`` and the second row says
``|dx| (y_leg(w_x) - w_y) >= 0``: the peak is under the leg. Outside the span it asks something of the
leg's extended line (a restriction, never a gap): under it beyond the base, and, with the peak as
the reference and the pad between base and peak, above it beyond the pad.

Between knots base and pad move on straight lines (`planner.plan.motion`): ``p_x - r_x`` is affine, so
its two ends decide it, and ``cross(D(t), W(t))`` (``D = p - b``, ``W = w - b``) is quadratic, with
Bernstein coefficients ``q0 = cross(D0, W0)``, ``q1 = (cross(D0, W1) + cross(D1, W0)) / 2`` and
``q2 = cross(D1, W1)``: the knots' rows are ``q0`` and ``q2``, and one middle row ``-s q1 >= 0`` keeps
the whole quadratic of sign ``-s`` (convex-hull property).

An interval on which the pad passes both under the base and over the peak at the selection
(``s = 0`` in the structure) keeps the product form: ``g(t) = -dx(t) cross(D(t), W(t))`` is a cubic with
Bernstein coefficients ``g(0)``, ``(2 e0 q1 + e1 q0) / 3``, ``(e0 q2 + 2 e1 q1) / 3`` and ``g(1)`` (``e0, e1``
those of ``-dx``); all four >= 0 keep it >= 0. Caveats: the pairs and signs are chosen at the
selection configuration (guess, then solution); `climb verify` checks every leg against the whole
terrain exactly.
"""

import casadi as ca

from planner.nlp.constraints.rows import Rows

FAMILY = "leg_terrain"


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


BASE = -1   # the reference of a side row that is the base (others are terrain vertex indices)
ABOVE = 2   # the sign of a middle entry that keeps both ends of the leg above the peak's height instead


def _side_function():
    """``s (p_x - r_x) >= 0``; ``reference`` is (vertex x, 1 if the reference is the base else 0, s)."""
    base, pad, reference = ca.SX.sym("base", 2), ca.SX.sym("pad", 2), ca.SX.sym("reference", 3)
    r_x = reference[0] + reference[1] * base[0]
    return ca.Function("leg_pad_side", [base, pad, reference], [reference[2] * (pad[0] - r_x)],
                       ["base", "pad", "reference"], ["g"])


def _sided_end_function():
    base, pad, vertex = ca.SX.sym("base", 2), ca.SX.sym("pad", 2), ca.SX.sym("vertex", 3)
    return ca.Function("leg_above_peak_sided", [base, pad, vertex],
                       [-vertex[2] * _cross(pad - base, vertex[:2] - base)], ["base", "pad", "vertex"], ["g"])


def _product_end_function():
    base, pad, vertex = ca.SX.sym("base", 2), ca.SX.sym("pad", 2), ca.SX.sym("vertex", 3)
    return ca.Function("leg_above_peak", [base, pad, vertex],
                       [-(pad[0] - base[0]) * _cross(pad - base, vertex[:2] - base)],
                       ["base", "pad", "vertex"], ["g"])


def _bernstein(b0, p0, b1, p1, w):
    """(q0, q1, q2, e0, e1) of the module docstring."""
    d0, d1, w0, w1 = p0 - b0, p1 - b1, w - b0, w - b1
    return _cross(d0, w0), 0.5 * (_cross(d0, w1) + _cross(d1, w0)), _cross(d1, w1), -d0[0], -d1[0]


def _middle_symbols():
    names = ("base0", "pad0", "base1", "pad1", "vertex")
    return names, [ca.SX.sym(n, 2) for n in names[:4]] + [ca.SX.sym("vertex", 3)]


def _sided_middle_function():
    names, (b0, p0, b1, p1, vertex) = _middle_symbols()
    _, q1, _, _, _ = _bernstein(b0, p0, b1, p1, vertex[:2])
    return ca.Function("leg_above_peak_sided_bernstein", [b0, p0, b1, p1, vertex], [-vertex[2] * q1],
                       list(names), ["g"])


def _product_middle_function():
    names, (b0, p0, b1, p1, vertex) = _middle_symbols()
    q0, q1, q2, e0, e1 = _bernstein(b0, p0, b1, p1, vertex[:2])
    return ca.Function("leg_above_peak_bernstein", [b0, p0, b1, p1, vertex],
                       [ca.vertcat((2 * e0 * q1 + e1 * q0) / 3, (e0 * q2 + 2 * e1 * q1) / 3)],
                       list(names), ["g"])


def _above_function():
    names, (b0, p0, b1, p1, vertex) = _middle_symbols()
    return ca.Function("leg_above_peak_height", [b0, p0, b1, p1, vertex],
                       [ca.vertcat(*(point[1] - vertex[1] for point in (p0, p1, b0, b1)))], list(names), ["g"])


def leg_rows(structure):
    """The peak entries of ``structure`` in the order of the ``leg_vertex`` parameter's columns
    (`planner.nlp.solve.parameters`): ends, then middles, each ``(knot, leg, vertex, side)``."""
    return list(structure.leg_ends) + list(structure.leg_middles)


def _rows(problem, detail, entries, columns, function, between):
    """One block of rows of ``entries`` (knot, leg, ...) whose parameter columns are ``columns`` of ``leg_vertex``
    (or of ``leg_reference`` for the side rows, ``function`` of the pad only)."""
    knots, legs = [e[0] for e in entries], [e[1] for e in entries]
    first = problem.view(knots)
    if function is None:
        reference = first.template.field("leg_reference", problem.indices.p("leg_reference")[:, columns])
        out = _side_function()(first.base, first.pad(legs), reference)
    else:
        vertex = first.template.field("leg_vertex", problem.indices.p("leg_vertex")[:, columns])
        if between:
            second = problem.view([k + 1 for k in knots], first.template, "next_")
            out = function(first.base, first.pad(legs), second.base, second.pad(legs), vertex)
        else:
            out = function(first.base, first.pad(legs), vertex)
    return Rows(FAMILY, detail, first.template, out, knots, 0.0, float("inf"))


def constrain(problem):
    structure = problem.structure
    rows = []
    if structure.leg_sides:
        rows.append(_rows(problem, "the pad on its side of the base or the peak, at the knot",
                          structure.leg_sides, list(range(len(structure.leg_sides))), None, False))
    ends = len(structure.leg_ends)
    for offset, entries, between, sided, product in (
            (0, structure.leg_ends, False, (_sided_end_function(), "terrain peak below the leg at the knot"),
             (_product_end_function(), "terrain peak below the leg at the knot (product form)")),
            (ends, structure.leg_middles, True,
             (_sided_middle_function(), "terrain peak below the leg between the knots (Bernstein coefficient)"),
             (_product_middle_function(), "terrain peak below the leg between the knots (product form, Bernstein "
                                          "coefficients)"))):
        forms = [(lambda side: side in (-1, 1), sided), (lambda side: side == 0, product),
                 (lambda side: side == ABOVE, (_above_function(), "the leg above the terrain peak's height at both "
                                                                  "knots"))]
        for form, (function, detail) in forms:
            calls = [(offset + c, e) for c, e in enumerate(entries) if form(e[3])]
            if calls:
                rows.append(_rows(problem, detail, [e for _, e in calls], [c for c, _ in calls], function, between))
    return rows
