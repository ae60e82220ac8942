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
locked body (`planner.body`).

Rows exist for the (knot, instant, vertex, mode) of ``Structure.strong_modes``,
the modes that are not comfortably excluded (`planner.strong_selection`); only in
plans with ``stability.equilibrium = "strong"``. Modes that need degenerate
geometry (three concurrent normal lines, a normal line through another pad) are
not rows; `climb verify` decides strong equilibrium exactly.
"""

from collections import defaultdict

import casadi as ca
import numpy as np

from models.contact_modes import mode_candidates, strong_mode_function

from ..strong_selection import LOADED
from .rows import Rows, mapped

FAMILY = "strong_equilibrium"


def constrain(problem):
    groups = defaultdict(list)
    for k, instant, vertex, mode in problem.structure.strong_modes:
        symbols = problem.knot_symbols[k]
        support = symbols if instant == LOADED else symbols.carried
        groups[(support.points.shape[1], mode)].append((symbols, support, vertex, instant))
    rows = []
    for (k, mode), group in sorted(groups.items()):
        bound = mapped(strong_mode_function(k, mode), len(group),
                       ca.horzcat(*[support.points for _, support, _, _ in group]),
                       ca.horzcat(*[support.normals for _, support, _, _ in group]),
                       ca.horzcat(*[support.mu for _, support, _, _ in group]),
                       ca.horzcat(*[symbols.com for symbols, _, _, _ in group]),
                       ca.horzcat(*[symbols.rho2 for symbols, _, _, _ in group]),
                       ca.horzcat(*[problem.params["box"][:, vertex] for _, _, vertex, _ in group]))
        name = ", ".join(_mode_names(k)[mode])
        rows.append(Rows(FAMILY, f"the contact mode ({name}) of {k} contacts in leg order cannot start from rest",
                         bound + problem.params["strong_margin"], [symbols.id for symbols, _, _, _ in group],
                         -np.inf, 0.0,
                         labels=[f"box vertex {vertex}, " + ("the loaded contacts" if instant == LOADED else
                                                             "the legs that carried the swing, touchdown instant")
                                 for _, _, vertex, instant in group]))
    return rows


def _mode_names(k):
    return [c.mode for c in mode_candidates([(0.0, 1.0)] * k, [(0.0, 0.0)] * k, [0.0] * k, (0.0, -1.0, 0.0))]
