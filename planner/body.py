"""The plan's locked body: the base and the pads as point masses on massless legs (Rimon et al. Sec. VI-C)."""

import math

from models.contact_modes import strong_margin
from models.internal_force import required_internal_force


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
    """rho [m] of the locked body at a configuration, for a `planner.scenario.Robot`."""
    return math.sqrt(squared_radius_of_gyration(com, base, pads, robot.base_mass, robot.pad_mass, robot.base_inertia))


def stance_strong_margin(stances, radius, vertices):
    """The smallest closed-form strong margin (`models.contact_modes.strong_margin`) over ``stances`` x box vertices.

    ``stances``: sequence of (contacts, com), e.g. a knot's loaded contacts and its touchdown instant's.
    """
    return min(strong_margin(contacts, com, wrench, radius).margin for contacts, com in stances for wrench in vertices)


def stance_internal_force(stances, vertices, weight):
    """[N] the largest, over ``stances`` x box vertices, internal force a static solution needs
    (`models.internal_force.required_internal_force`); None when one has no static solution."""
    forces = [required_internal_force(contacts, com, wrench, weight) for contacts, com in stances for wrench in vertices]
    return None if any(f is None for f in forces) else max(forces)
