"""Which contact modes get strong-equilibrium rows (`constraints.strong`): the ones not comfortably excluded.

Every knot, touchdown instant, box vertex and mode of `models.contact_modes` has a
closed-form exclusion margin. Most modes are excluded by a wide margin everywhere
a plan can go (free fall on a slope, a pivot that pushes the other pad into its
face), and their rows would only cost evaluation time: on the default scenario all
22 x 4 rows per three-legged knot made each Ipopt iteration ten times slower. So a
mode gets a row where its margin at the initial guess is below `SELECT`. At each solution
`planner.nlp.solve` adds rows (never removing any) for the modes excluded there by less than
``stability.strong_margin``, the margin the rows ask for, and solves again. A mode without a row
that is excluded by at least that margin at the solution is an inactive constraint there: the
solution is optimal with or without its row, and no re-solve is needed (a row would also be
stricter than the condition: it bounds a soft-min above the mode's minimum). So every mode is
excluded by the strong margin at the solution, and the plan is strongly balanced wherever the
closed form is conclusive (`climb verify` decides the rest exactly).
"""

from models.contact_modes import mode_exclusions_of

from planner.nlp.initial_guess import carried_footholds, contacts_of
from planner.plan.body import radius_of_gyration

SELECT = 0.05   # [-] modes excluded by less than this at the configuration get a row
LOADED, TOUCHDOWN = 0, 1   # the knot's loaded contacts; the legs that carried the swing at its touchdown instant


def stance_footholds(schedule, k, instant):
    """The footholds whose contacts make stance ``instant`` of knot ``k``."""
    knot = schedule.knots[k]
    if instant == LOADED:
        return [knot.footholds[leg] for leg in knot.support]
    return carried_footholds(schedule, knot)


def mode_margins(scenario, schedule, base, pads, points):
    """``{(knot, instant, vertex, mode index): closed-form exclusion margin}`` at a configuration.

    ``base`` (knots, 2), ``pads`` per knot the pad positions, ``points`` (footholds, 2).
    """
    robot = scenario.robot
    vertices = scenario.disturbance.vertices()
    keys, stances = [], []
    for k, knot in enumerate(schedule.knots):
        com = [(robot.base_mass * base[k][j] + robot.pad_mass * sum(p[j] for p in pads[k])) / robot.total_mass
               for j in (0, 1)]
        rho = radius_of_gyration(com, base[k], pads[k], robot)
        for instant in (LOADED, TOUCHDOWN) if knot.touchdown else (LOADED,):
            keys.append((k, instant))
            stances.append((contacts_of(scenario, schedule, points, stance_footholds(schedule, k, instant)), com, rho))
    # every knot, instant and vertex in one evaluation of the closed form (`models.contact_modes`)
    margins = {}
    for (k, instant), rows in zip(keys, mode_exclusions_of(stances, vertices)):
        for v, values in enumerate(rows):
            for m, value in enumerate(values):
                margins[(k, instant, v, m)] = value
    return margins


def select_modes(margins, threshold=SELECT):
    """The keys of ``margins`` below ``threshold``, sorted."""
    return tuple(sorted(key for key, value in margins.items() if value < threshold))
