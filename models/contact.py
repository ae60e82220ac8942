"""Contacts, wrenches and wrench boxes: the inputs of every region computation.

Conventions (DESIGN.md): a contact normal points from the terrain into the body;
curvatures are 1/radius, convex positive (Rimon et al. Sec. IV-D); the
disturbance box is in weight-relative units ``p = f_x / (M g)``,
``q = tau / (M g)`` (Or & Rimon Sec. III-A use ``f_y < 0`` as the divisor, so
their ``p`` and ``q`` have the opposite sign of ours).
"""

import math
from dataclasses import dataclass

from .errors import ModelInputError
from .geometry import finite_scalar, finite_vector, perp, unit_vector


@dataclass(frozen=True)
class Contact:
    """A frictional point contact between a pad of the body and the terrain.

    Attributes
    ----------
    point : (float, float)             # [m] contact location, world frame
    normal : (float, float)            # unit, from the terrain into the body (normalised on construction)
    mu : float                         # Coulomb friction coefficient, >= 0
    pad_curvature : float              # [1/m] kappa_B; math.inf is a point pad (radius 0)
    terrain_curvature : float          # [1/m] kappa_A; 0 for a straight segment
    """

    point: tuple
    normal: tuple
    mu: float
    pad_curvature: float = math.inf
    terrain_curvature: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "point", finite_vector(self.point, "Contact.point"))
        object.__setattr__(self, "normal", unit_vector(self.normal, "Contact.normal"))
        object.__setattr__(self, "mu", finite_scalar(self.mu, "Contact.mu", minimum=0.0))
        pad = finite_scalar(self.pad_curvature, "Contact.pad_curvature", allow_inf=True)
        if pad == -math.inf:
            raise ModelInputError("Contact.pad_curvature must be finite or +inf (a point pad), got -inf")
        terrain = finite_scalar(self.terrain_curvature, "Contact.terrain_curvature")
        if not pad + terrain > 0.0:
            raise ModelInputError(
                f"Contact.pad_curvature + terrain_curvature must be > 0 (the bodies would "
                f"interpenetrate or conform), got {pad} + {terrain}")
        object.__setattr__(self, "pad_curvature", pad)
        object.__setattr__(self, "terrain_curvature", terrain)

    @property
    def tangent(self):
        """Unit tangent, the normal rotated +90 degrees."""
        return perp(self.normal)

    @property
    def edges(self):
        """The two unit edges of the friction cone: (counter-clockwise edge, clockwise edge).

        Or & Rimon Sec. II-A: ``C_i = {f_u C_u + f_w C_w : f_u, f_w >= 0}``, here
        ``C = (n +- mu t) / sqrt(1 + mu^2)`` with ``t`` the tangent.
        """
        (nx, ny), (tx, ty) = self.normal, self.tangent
        scale = 1.0 / math.sqrt(1.0 + self.mu * self.mu)
        return (((nx + self.mu * tx) * scale, (ny + self.mu * ty) * scale),
                ((nx - self.mu * tx) * scale, (ny - self.mu * ty) * scale))

    @property
    def pad_radius(self):
        """[m] 1 / kappa_B: 0 for a point pad, math.inf for a flat pad, negative for a concave pad."""
        if math.isinf(self.pad_curvature):
            return 0.0
        return math.inf if self.pad_curvature == 0.0 else 1.0 / self.pad_curvature


@dataclass(frozen=True)
class Wrench:
    """An external wrench acting at the center of mass: force [N] and torque [N m], CCW positive."""

    force: tuple = (0.0, -1.0)
    torque: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "force", finite_vector(self.force, "Wrench.force"))
        object.__setattr__(self, "torque", finite_scalar(self.torque, "Wrench.torque"))
        if math.hypot(*self.force) < 1e-12:
            raise ModelInputError(
                f"Wrench.force must be non-zero (regions are strips parallel to it), got {self.force}")

    @classmethod
    def from_box_point(cls, p, q):
        """The wrench of weight-relative coordinates (p, q): force (p, -1), torque q (M g = 1)."""
        return cls(force=(p, -1.0), torque=q)


@dataclass(frozen=True)
class WrenchBox:
    """Rectangle of disturbance wrenches, weight-relative (Or & Rimon Sec. III-A, our signs).

    p : (lo, hi)   # [-] horizontal force / (M g), positive to the right
    q : (lo, hi)   # [m] torque / (M g), counter-clockwise positive
    """

    p: tuple = (0.0, 0.0)
    q: tuple = (0.0, 0.0)

    def __post_init__(self):
        for name in ("p", "q"):
            lo, hi = finite_vector(getattr(self, name), f"WrenchBox.{name}")
            if lo > hi:
                raise ModelInputError(f"WrenchBox.{name} must be (lo, hi) with lo <= hi, got ({lo}, {hi})")
            object.__setattr__(self, name, (lo, hi))

    def vertices(self):
        """The four corner wrenches, in the order (p_lo,q_lo), (p_lo,q_hi), (p_hi,q_lo), (p_hi,q_hi)."""
        return [Wrench.from_box_point(p, q) for p in self.p for q in self.q]


class Contacts(tuple):
    """A non-empty tuple of `Contact` that `check_contacts` has validated: validated once where it enters, it is
    passed down trusted (`check_contacts` returns it as it is)."""

    __slots__ = ()


def check_contacts(contacts, name="contacts", count=None):
    """Return ``contacts`` as `Contacts`, a non-empty tuple of `Contact` (of exactly ``count`` if given), or raise
    naming ``name``. `Contacts` it made before pass at once (only their count is checked)."""
    if type(contacts) is Contacts:
        if count is not None and len(contacts) != count:
            raise ModelInputError(f"{name} must hold exactly {count} contacts here, got {len(contacts)}")
        return contacts
    if isinstance(contacts, Contact):
        raise ModelInputError(f"{name} must be a sequence of Contact, got a single Contact (wrap it in a list)")
    try:
        items = tuple(contacts)
    except TypeError:
        raise ModelInputError(f"{name} must be a sequence of Contact, got {type(contacts).__name__}: {contacts!r}") from None
    if not items:
        raise ModelInputError(f"{name} must hold at least one Contact, got none")
    for i, contact in enumerate(items):
        if not isinstance(contact, Contact):
            raise ModelInputError(f"{name}[{i}] must be a Contact, got {type(contact).__name__}: {contact!r}")
    if count is not None and len(items) != count:
        raise ModelInputError(f"{name} must hold exactly {count} contacts here, got {len(items)}")
    return Contacts(items)
