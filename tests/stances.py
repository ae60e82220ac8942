"""Seeded stance factories shared by the tests (and usable by benchmarks).

Every factory takes a ``numpy.random.Generator`` (or fixed parameters) and
returns plain `Contact` / `Wrench` objects, so two runs with the same seed build
the same stances. `stance_suite` mixes them into one reproducible list that
covers bounded, empty, one-side-unbounded and force-closure (plane) regions.
"""

import math

import numpy as np

from models import Contact, Wrench

# Sec. IV of Or & Rimon: symmetric V terrain, slope 26.7 deg, mu = 0.25.
V_ALPHA = math.radians(26.7)
V_MU = 0.25
# Contact spacing [m] that puts the beta1/beta2 switch at the paper's h = 517 mm:
# h* = l / (2 tan(alpha - gamma)), gamma = atan(mu) (derived in test_equilibrium).
V_SPACING = 2.0 * 0.517 * math.tan(V_ALPHA - math.atan(V_MU))


def _unit(angle):
    return (math.cos(angle), math.sin(angle))


def random_contacts(rng, k, *, spread=1.0, tilt=math.radians(100.0), mu=(0.0, 1.0), frictionless=0.15,
                    upward=True):
    """``k`` contacts at uniform points in [-spread, spread]^2.

    Normals make an angle up to ``tilt`` with the vertical (``upward``) or point
    anywhere; friction is uniform in ``mu``, zero with probability ``frictionless``.
    """
    contacts = []
    for _ in range(k):
        point = tuple(rng.uniform(-spread, spread, 2))
        angle = math.pi / 2 + rng.uniform(-tilt, tilt) if upward else rng.uniform(0.0, 2.0 * math.pi)
        friction = 0.0 if rng.random() < frictionless else float(rng.uniform(*mu))
        contacts.append(Contact(point, _unit(angle), friction))
    return contacts


def random_wrench(rng, p=0.5, q=0.3):
    """A weight-relative wrench with p, q uniform in [-p, p] x [-q, q] (force (p, -1), torque q)."""
    return Wrench.from_box_point(float(rng.uniform(-p, p)), float(rng.uniform(-q, q)))


def v_terrain_stance(alpha=V_ALPHA, mu=V_MU, spacing=V_SPACING):
    """Two contacts at (-l/2, 0) and (l/2, 0) on a symmetric V of slope ``alpha`` (Or & Rimon Sec. IV)."""
    half = spacing / 2.0
    return [Contact((-half, 0.0), (math.sin(alpha), math.cos(alpha)), mu),
            Contact((half, 0.0), (-math.sin(alpha), math.cos(alpha)), mu)]


def force_closure_stance(rng, k=3, radius=1.0, mu=(0.2, 0.8)):
    """``k >= 3`` frictional contacts around a disc, normals inward: force closure (R(w) = the plane)."""
    if k < 3:
        raise ValueError("force closure in the plane needs k >= 3 contacts")
    start = rng.uniform(0.0, 2.0 * math.pi)
    contacts = []
    for i in range(k):
        theta = start + 2.0 * math.pi * i / k + rng.uniform(-0.3, 0.3) * math.pi / k
        point = (radius * math.cos(theta), radius * math.sin(theta))
        contacts.append(Contact(point, _unit(theta + math.pi), float(rng.uniform(*mu))))
    return contacts


def frictionless_couple_stance(rng, offset=None):
    """Three frictionless contacts whose normals positively span the plane, normal lines not concurrent.

    Each pair's strip is a line (or empty), yet the LP region is a half-plane:
    the case Prop. II.1 as stated misses (a pure couple from three contacts).
    """
    start = rng.uniform(0.0, 2.0 * math.pi)
    shift = rng.uniform(0.2, 0.6) if offset is None else offset
    contacts = []
    for i in range(3):
        theta = start + 2.0 * math.pi * i / 3 + rng.uniform(-0.4, 0.4)
        inward = _unit(theta + math.pi)
        # Slide each contact along its tangent so the normal lines miss the centre.
        tangent = (-inward[1], inward[0])
        point = (math.cos(theta) + shift * tangent[0], math.sin(theta) + shift * tangent[1])
        contacts.append(Contact(point, inward, 0.0))
    return contacts


def pinch_stance(rng):
    """Two contacts pushing against each other (not collinear) plus one that carries the weight alone.

    The opposed pair cannot hold the weight, so its strip is empty, but its
    internal squeeze is a couple: the LP region is unbounded on one side or both.
    """
    y1, y2 = rng.uniform(-0.5, 0.5, 2)
    mu = float(rng.uniform(0.0, 0.3))
    left = Contact((-1.0, y1), _unit(rng.uniform(-0.3, 0.3)), mu)
    right = Contact((1.0, y2), _unit(math.pi + rng.uniform(-0.3, 0.3)), mu)
    support = Contact(tuple(rng.uniform(-0.5, 0.5, 2)), _unit(math.pi / 2 + rng.uniform(-0.2, 0.2)),
                      float(rng.uniform(0.3, 0.8)))
    return [left, right, support]


def stance_suite(seed=20240607, count=1200, k_range=(2, 6)):
    """``count`` (label, contacts, wrench) triples mixing every factory; k spans ``k_range``.

    Labels: "upright", "any-normal", "downward", "force-closure",
    "frictionless-couple", "pinch"; the last three get extra random contacts so
    k also varies there.
    """
    rng = np.random.default_rng(seed)
    lo, hi = k_range
    suite = []
    kinds = ["upright", "upright", "any-normal", "any-normal", "downward", "force-closure",
             "frictionless-couple", "pinch"]
    for index in range(count):
        label = kinds[index % len(kinds)]
        k = int(rng.integers(lo, hi + 1))
        if label == "upright":
            contacts = random_contacts(rng, k)
        elif label == "any-normal":
            contacts = random_contacts(rng, k, upward=False)
        elif label == "downward":
            contacts = random_contacts(rng, k, tilt=math.radians(60.0))
            contacts = [Contact(c.point, (c.normal[0], -c.normal[1]), c.mu) for c in contacts]
        elif label == "force-closure":
            contacts = force_closure_stance(rng, max(k, 3))
        elif label == "frictionless-couple":
            contacts = frictionless_couple_stance(rng) + random_contacts(rng, max(k - 3, 0), frictionless=1.0)
        else:
            contacts = pinch_stance(rng) + random_contacts(rng, max(k - 3, 0))
        suite.append((label, contacts, random_wrench(rng)))
    return suite
