"""Which contact modes get strong-equilibrium rows (`constraints.strong`): the ones not comfortably excluded.

Every knot, touchdown instant, box vertex and mode of `models.contact_modes` has a
closed-form exclusion margin. Most modes are excluded by a wide margin everywhere
a plan can go (free fall on a slope, a pivot that pushes the other pad into its
face), and their rows would only cost evaluation time: on the default scenario all
22 x 4 rows per three-legged knot made each Ipopt iteration ten times slower. So a
mode gets a row where its margin at the configuration is below `SELECT`; `planner.solve`
selects at the initial guess and again at each solution (adding rows, never removing
them) until every mode left without a row keeps a margin of at least `SELECT` / 2
at the solution. Modes without rows are then excluded there with that margin, so
the plan is strongly balanced wherever the closed form is conclusive (`climb verify`
decides the rest exactly).
"""

from models import Contact
from models.contact_modes import mode_candidates

from .body import squared_radius_of_gyration

SELECT = 0.05   # [-] modes excluded by less than this at the configuration get a row
LOADED, TOUCHDOWN = 0, 1   # the knot's loaded contacts; the legs that carried the swing at its touchdown instant


def stance_legs(schedule, k, instant):
    """The legs whose contacts make stance ``instant`` of knot ``k``."""
    knot = schedule.knots[k]
    if instant == LOADED:
        return knot.support
    swung = schedule.swings[knot.swing][0]
    return tuple(leg for leg in knot.support if leg != swung)


def mode_margins(scenario, schedule, base, pads, points):
    """``{(knot, instant, vertex, mode index): closed-form exclusion margin}`` at a configuration.

    ``base`` (knots, 2), ``pads`` per knot the pad positions, ``points`` (footholds, 2).
    """
    terrain, robot = scenario.terrain_model, scenario.robot
    vertices = scenario.disturbance.vertices()
    masses = (robot.base_mass, robot.pad_mass)
    margins = {}
    for k, knot in enumerate(schedule.knots):
        com = [(masses[0] * base[k][j] + masses[1] * sum(p[j] for p in pads[k])) / robot.total_mass for j in (0, 1)]
        rho2 = squared_radius_of_gyration(com, base[k], pads[k], *masses, robot.base_inertia)
        rho = rho2 ** 0.5
        for instant in (LOADED, TOUCHDOWN) if knot.touchdown else (LOADED,):
            contacts = [Contact(tuple(points[knot.footholds[leg]]), terrain.normal(schedule.segments[knot.footholds[leg]]),
                                terrain.mu(schedule.segments[knot.footholds[leg]]))
                        for leg in stance_legs(schedule, k, instant)]
            arms = [((c.point[0] - com[0]) / rho, (c.point[1] - com[1]) / rho) for c in contacts]
            for v, w in enumerate(vertices):
                candidates = mode_candidates([c.normal for c in contacts], arms, [c.mu for c in contacts],
                                             (w.force[0], w.force[1], w.torque / rho))
                for m, candidate in enumerate(candidates):
                    margins[(k, instant, v, m)] = -min(candidate.conditions)
    return margins


def select_modes(margins, threshold=SELECT):
    """The keys of ``margins`` below ``threshold``, sorted."""
    return tuple(sorted(key for key, value in margins.items() if value < threshold))
