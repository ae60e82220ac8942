"""Strong equilibrium (Pang & Trinkle; Or & Rimon Sec. V, Rimon et al. Sec. VII). At every knot and touchdown instant.

Robust weak equilibrium (`constraints.equilibrium`) says static contact forces
exist for every box vertex; a rigid body at rest may still start another motion
from the same contacts (tip about one pad, slide, fall out of a wedge). For a
knot's loaded contacts (and the two legs that carried a swing at its touchdown
instant), a box vertex and a contact mode that can move from rest
(`models.contact_modes.mode_candidates`: free fall, a pivot about one pad, one or
two pads sliding either way), the soft-min bound of the mode's scaled sign
conditions is at most ``-stability.strong_margin``: some condition of the mode's
unique solution fails by that margin, so the mode cannot happen. The scaled
conditions stay smooth where a sliding mode loses its unique solution
(Painleve-type configurations, where rigid-body dynamics is itself ambiguous):
they tend to 0 there, so the margin keeps the plan away. The body is the plan's
locked body (`planner.plan.body`); a point mass (no pad mass, no base inertia) has the
conditions of the limit of vanishing inertia (`models.contact_modes`).

Rows exist for the (knot, instant, vertex, mode) of ``Structure.strong_modes``,
the modes that are not comfortably excluded (`planner.nlp.strong_selection`); only in
plans with ``stability.equilibrium = "strong"``. Modes that need degenerate
geometry (three concurrent normal lines, a normal line through another pad) are
not rows; `climb verify` decides strong equilibrium exactly.
"""

from collections import defaultdict

import numpy as np

from models.contact_modes import mode_candidates, strong_mode_function

from planner.nlp.constraints.rows import Rows
from planner.nlp.strong_selection import LOADED

FAMILY = "strong_equilibrium"


def constrain(problem):
    groups = defaultdict(list)
    for k, instant, vertex, mode in problem.structure.strong_modes:
        contacts = len(problem.knots[k].support) if instant == LOADED else 2
        groups[(contacts, mode)].append((k, instant, vertex))
    return [_rows(problem, contacts, mode, calls) for (contacts, mode), calls in sorted(groups.items())]


def _rows(problem, contacts, mode, calls):
    view = problem.view([k for k, _, _ in calls])
    support = view.contacts([problem.loaded_footholds(k) if instant == LOADED else problem.carried_footholds(k)
                             for k, instant, _ in calls])
    box = view.template.field("box_vertex", problem.indices.p("box")[:, [vertex for _, _, vertex in calls]])
    bound = strong_mode_function(contacts, mode, problem.structure.point_mass)(
        support.points, support.normals, support.mu, view.com, view.rho2, box)
    name = ", ".join(_mode_names(contacts)[mode])
    return Rows(FAMILY, f"the contact mode ({name}) of {contacts} contacts in leg order cannot start from rest",
                view.template, bound + view.param("strong_margin"), [k for k, _, _ in calls], -np.inf, 0.0,
                labels=[f"box vertex {vertex}, " + ("the loaded contacts" if instant == LOADED else
                                                    "the legs that carried the swing, touchdown instant")
                        for _, instant, vertex in calls])


def _mode_names(k):
    return [c.mode for c in mode_candidates([(0.0, 1.0)] * k, [(0.0, 0.0)] * k, [0.0] * k, (0.0, -1.0, 0.0))]
