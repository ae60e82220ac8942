"""The plan's locked body: the base and the pads as point masses on massless legs (Rimon et al. Sec. VI-C)."""

import math

from models.contact_modes import strong_margins
from models.internal_force import required_internal_forces


def squared_radius_of_gyration(com, base, pads, base_mass, pad_mass, base_inertia):
    """rho^2 = I / M [m^2] of the locked body about its COM.

    ``I = base_inertia + base_mass |base - com|^2 + pad_mass sum |pad - com|^2``: the
    parallel-axis sum over the point masses of the lumped model whose COM the plan
    uses, plus the base's own inertia (`Robot.base_inertia`). Plain arithmetic, so
    the positions may be floats or CasADi SX (the NLP and the verifier share it).
    """
    def squared_distance(point):
        return (point[0] - com[0]) ** 2 + (point[1] - com[1]) ** 2

    total = base_mass + len(pads) * pad_mass
    return (base_inertia + base_mass * squared_distance(base) + pad_mass * sum(squared_distance(p) for p in pads)) / total


def radius_of_gyration(com, base, pads, robot):
    """rho [m] of the locked body at a configuration, for a `planner.inputs.scenario.Robot`."""
    return math.sqrt(squared_radius_of_gyration(com, base, pads, robot.base_mass, robot.pad_mass, robot.base_inertia))


def stance_strong_margin(stances, radius, vertices):
    """The smallest closed-form strong margin (`models.contact_modes.strong_margin`) over ``stances`` x box vertices.

    ``stances``: sequence of (contacts, com), e.g. a knot's loaded contacts and its touchdown instant's.
    """
    return stance_strong_margins([(stances, radius)], vertices)[0]


def stance_strong_margins(knots, vertices):
    """`stance_strong_margin` of every ``(stances, radius)`` of ``knots``, from one evaluation of
    `models.contact_modes.strong_margins` (the same numbers as one call each)."""
    flat = [(contacts, com, radius) for stances, radius in knots for contacts, com in stances]
    margins = iter(strong_margins(flat, vertices))
    return [min(m.margin for _ in stances for m in next(margins)) for stances, _ in knots]


def stance_internal_force(stances, vertices, weight):
    """[N] the largest, over ``stances`` x box vertices, internal force a static solution needs
    (`models.internal_force.required_internal_force`); None when one has no static solution."""
    return stance_internal_forces([stances], vertices, weight)[0]


def stance_internal_forces(knots, vertices, weight):
    """`stance_internal_force` of every ``stances`` of ``knots``, the QPs of all of them solved together
    (`models.internal_force.required_internal_forces`)."""
    forces = iter(required_internal_forces([stance for stances in knots for stance in stances], vertices, weight))
    out = []
    for stances in knots:
        knot = [f for _ in stances for f in next(forces)]
        out.append(None if any(f is None for f in knot) else max(knot))
    return out
