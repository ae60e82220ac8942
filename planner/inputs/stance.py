"""Stance files: the contacts, external wrench and disturbance box of one posture (`climb region`).

    [[contacts]]
    point = [0.0, 0.0]        # [m]
    normal = [0.0, 1.0]       # from the terrain into the body; normalised on reading
    mu = 0.5                  # friction coefficient, >= 0
    pad_radius = 0.0          # [m] optional, 0 = point pad (default); or pad_curvature [1/m]
    terrain_curvature = 0.0   # [1/m] optional, convex positive; 0 = straight segment

    [wrench]                  # optional: the nominal wrench at the COM (default: weight, M g = 1)
    force = [0.0, -1.0]
    torque = 0.0

    [box]                     # optional: disturbance box, weight-relative (DESIGN.md)
    p = [-0.1, 0.1]           # horizontal force / (M g)
    q = [0.0, 0.05]           # [m] torque / (M g)

    [com]                     # optional: a center of mass to test for strong equilibrium
    point = [0.0, 0.5]        # [m]
    radius_of_gyration = 0.4  # [m] optional, I = M rho^2; default: RMS distance of the contacts
"""

import math
from dataclasses import dataclass

from models import Contact, Wrench, WrenchBox
from models.errors import ModelInputError

from planner.base.tomlio import load_document


@dataclass(frozen=True)
class Stance:
    """A validated stance file."""

    contacts: tuple
    wrench: Wrench
    box: WrenchBox
    com: tuple | None = None                  # [m] a COM to test for strong equilibrium
    radius_of_gyration: float | None = None   # [m] of the body about that COM (None: the default)


def _contact(table):
    table.allow("point", "normal", "mu", "pad_radius", "pad_curvature", "terrain_curvature")
    point = table.vector("point")
    normal = table.vector("normal")
    mu = table.number("mu", minimum=0.0)
    if table.has("pad_radius") and table.has("pad_curvature"):
        raise table.error("pad_curvature", "give either pad_radius or pad_curvature, not both")
    radius = table.number("pad_radius", minimum=0.0, default=0.0)
    curvature = table.number("pad_curvature", default=math.inf if radius == 0.0 else 1.0 / radius)
    terrain_curvature = table.number("terrain_curvature", default=0.0)
    table.finish()
    try:
        return Contact(point, normal, mu, pad_curvature=curvature, terrain_curvature=terrain_curvature)
    except ModelInputError as error:
        field = str(error).split(" ", 1)[0].removeprefix("Contact.")
        key = {"point": "point", "normal": "normal", "mu": "mu"}.get(field, "pad_curvature")
        raise table.error(key, str(error)) from None


def load_stance(path):
    """Read and validate a stance file; every problem is a ScenarioError naming file and key."""
    root = load_document(path)
    root.allow("contacts", "wrench", "box", "com")
    contacts = tuple(_contact(table) for table in root.tables("contacts"))
    wrench = Wrench()
    if root.has("wrench"):
        table = root.table("wrench")
        table.allow("force", "torque")
        force = table.vector("force", default=(0.0, -1.0))
        if math.hypot(*force) == 0.0:
            raise table.error("force", "must be a non-zero force, got [0, 0]")
        wrench = Wrench(force=force, torque=table.number("torque", default=0.0))
        table.finish()
    box = WrenchBox()
    if root.has("box"):
        table = root.table("box")
        table.allow("p", "q")
        box = WrenchBox(p=table.interval("p", default=(0.0, 0.0)), q=table.interval("q", default=(0.0, 0.0)))
        table.finish()
    com = rho = None
    if root.has("com"):
        table = root.table("com")
        table.allow("point", "radius_of_gyration")
        com = table.vector("point")
        if table.has("radius_of_gyration"):
            rho = table.number("radius_of_gyration", minimum=0.0)
            if rho == 0.0:
                raise table.error("radius_of_gyration", "must be > 0 [m], got 0")
        table.finish()
    root.finish()
    return Stance(contacts, wrench, box, com, rho)
