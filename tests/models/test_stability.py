"""models.stability against independent computations (DESIGN.md, "Checks that cannot lie").

The exact-geometry helpers below never call the code under test: they build a rigid body
with circular pads (centres fixed in the body), keep it on its contact stratum by solving
the contact constraints, and read stability off the second derivative of the COM height.
"""

import itertools
import math

import numpy as np
import pytest

from models import Contact, ModelInputError
from models.equilibrium import feasible_region
from models.stability import (
    Region, contact_arrays, equilibrium_region, frictionless_multipliers, is_stable_normal_cone,
    kappa_G_function, multipliers_function, normal_intersection, relative_curvature, rotation_curvature,
    stability_points_z, stable_region)

INF = math.inf


# ----------------------------------------------------------------------------- exact geometry

def rot(theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


DROT = np.array([[0.0, -1.0], [1.0, 0.0]])   # dR/dtheta = J R


class Pad:
    """A pad circle (signed radius r_b, 0 = point pad) resting on a terrain circle (signed radius r_a,
    inf = straight line) at the world point x with normal n, for the nominal pose (body = world)."""

    def __init__(self, x, n, r_b, r_a=INF):
        self.x, self.n = np.asarray(x, float), np.asarray(n, float) / np.linalg.norm(n)
        self.r_b, self.r_a = r_b, r_a
        self.centre = self.x + r_b * self.n                  # body-fixed pad centre (body = world at q0)
        self.origin = None if math.isinf(r_a) else self.x - r_a * self.n   # terrain centre

    def gap(self, d, theta):
        """Constraint value (0 on the stratum) and its gradient w.r.t. (d_x, d_y, theta)."""
        c = rot(theta) @ self.centre + d
        dc_dth = DROT @ rot(theta) @ self.centre
        if self.origin is None:
            return self.n @ (c - self.x) - self.r_b, np.r_[self.n, self.n @ dc_dth]
        v = c - self.origin
        u = v / np.linalg.norm(v)
        return np.linalg.norm(v) - abs(self.r_a + self.r_b), np.r_[u, u @ dc_dth]

    def contact(self):
        kb = INF if self.r_b == 0 else 1.0 / self.r_b
        ka = 0.0 if math.isinf(self.r_a) else 1.0 / self.r_a
        return Contact(tuple(self.x), tuple(self.n), 0.5, pad_curvature=kb, terrain_curvature=ka)


def stratum_pose(pads, theta=None, dx=None):
    """Solve the two contact constraints (Newton) with theta fixed (d free) or d_x fixed (d_y, theta free)."""
    q = np.zeros(3)
    if theta is not None:
        q[2], free = theta, [0, 1]
    else:
        q[0], free = dx, [1, 2]
    for _ in range(60):
        vals, jac = zip(*(pad.gap(q[:2], q[2]) for pad in pads))
        vals, jac = np.array(vals), np.array(jac)[:, free]
        step = np.linalg.solve(jac, -vals)
        q[free] += step
        if np.max(np.abs(step)) < 1e-15:
            break
    return q[:2], q[2]


def com_height(pads, com_world0, theta=None, dx=None):
    """COM height on the stratum; the COM is fixed in the body at its nominal world position."""
    d, th = stratum_pose(pads, theta=theta, dx=dx)
    return (rot(th) @ np.asarray(com_world0, float) + d)[1]


def second_derivative(f, h=1e-2):
    """f''(0) by central differences with one Richardson step (error O(h^4))."""
    def cd(step):
        return (f(step) - 2.0 * f(0.0) + f(-step)) / step ** 2
    return (4.0 * cd(h / 2) - cd(h)) / 3.0


def flat_threshold_exact(pads):
    """Exact COM height at which h''(0) changes sign, two straight supports (linear stratum).

    With the body frame = world at q0, centre c_i of pad i must keep n_i . (R c_i + d) = n_i . c_i,
    so d(theta) = N^-T b(theta), b_i = n_i . (c_i - R(theta) c_i), and
    h(theta) = e . (R(theta) g + d(theta)); h''(0) = -g_y + e . N^-T (n_i . c_i) exactly.
    """
    nt = np.array([pad.n for pad in pads])                 # rows n_i^T
    b2 = np.array([pad.n @ pad.centre for pad in pads])    # b_i''(0) = n_i . R(0) c_i
    return np.linalg.solve(nt, b2)[1]


def random_two_contact(rng, curved=False):
    a1, a2 = rng.uniform(0.15, 1.2, size=2)
    n1, n2 = (math.sin(a1), math.cos(a1)), (-math.sin(a2), math.cos(a2))
    x1 = (rng.uniform(-2.0, -0.3), rng.uniform(-0.5, 0.5))
    x2 = (rng.uniform(0.3, 2.0), rng.uniform(-0.5, 0.5))
    radii = [0.0 if rng.random() < 0.25 else rng.uniform(0.05, 0.8) for _ in range(2)]
    if not curved:
        return [Pad(x1, n1, radii[0]), Pad(x2, n2, radii[1])]
    terrain = []
    for r_b in radii:
        if rng.random() < 0.5:
            terrain.append(rng.uniform(0.5, 3.0))                    # convex bump
        else:
            terrain.append(-rng.uniform(r_b + 0.5, r_b + 4.0))       # concave bowl, wider than the pad
    return [Pad(x1, n1, radii[0], terrain[0]), Pad(x2, n2, radii[1], terrain[1])]


# ----------------------------------------------------------------------------- two contacts (eqs. 20-23)

@pytest.mark.parametrize("seed", range(25))
def test_two_contact_threshold_matches_exact_geometry(seed):
    rng = np.random.default_rng(seed)
    pads = random_two_contact(rng)
    contacts = [pad.contact() for pad in pads]
    region = stable_region(contacts)
    assert region.kind == "half_line"
    p, _ = normal_intersection(contacts)
    assert region.x_interval == (p[0], p[0])
    y_exact = flat_threshold_exact(pads)
    assert region.y_max == pytest.approx(y_exact, abs=1e-6)
    # the same threshold from finite differences of the exact h(theta), at two COM heights
    hpp = [second_derivative(lambda th: com_height(pads, (p[0], y), theta=th)) for y in (y_exact - 1, y_exact + 1)]
    assert hpp[0] > 0 > hpp[1]                      # below: minimum (stable); above: maximum
    y_fd = y_exact - 1 + 2 * hpp[0] / (hpp[0] - hpp[1])   # h'' is affine in the COM height
    assert y_fd == pytest.approx(region.y_max, abs=1e-6)
    # equilibrium: h'(0) = 0 exactly on the vertical through p, not beside it
    for off, zero in ((0.0, True), (0.1, False)):
        slope = (com_height(pads, (p[0] + off, 0.0), theta=1e-6)
                 - com_height(pads, (p[0] + off, 0.0), theta=-1e-6)) / 2e-6
        assert (abs(slope) < 1e-6) == zero


@pytest.mark.parametrize("seed", range(12))
def test_two_contact_kappa_G_general_curvature_matches_exact_geometry(seed):
    """eq. (20) with curved terrain (bumps and bowls) and point or round pads, exact circles."""
    rng = np.random.default_rng(100 + seed)
    pads = random_two_contact(rng, curved=True)
    contacts = [pad.contact() for pad in pads]
    p, _ = normal_intersection(contacts)
    region = stable_region(contacts)
    for y in (region.y_max - 0.7, region.y_max + 0.4):
        hpp = second_derivative(lambda th: com_height(pads, (p[0], y), theta=th), h=1e-3)
        # U'' = -kappa_G along the unit rotation (Prop. 4.2)
        assert hpp == pytest.approx(-relative_curvature(contacts, (p[0], y)), abs=2e-6)
        assert (hpp > 0) == region.contains((p[0], y))


def test_eq23_z_points_equal_eq22_for_flat_supports():
    rng = np.random.default_rng(7)
    for _ in range(30):
        pads = random_two_contact(rng)
        if any(pad.r_b == 0 for pad in pads):
            continue
        contacts = [pad.contact() for pad in pads]
        p, _ = normal_intersection(contacts)
        # own construction of z_i: vertical through p meets the line through the pad centre,
        # perpendicular to l_i (i.e. along the tangent t_i): p + s e = centre + u t_i
        zs = []
        for pad in pads:
            t = np.array([-pad.n[1], pad.n[0]])
            s, _ = np.linalg.solve(np.column_stack([[0.0, 1.0], -t]), pad.centre - np.asarray(p))
            zs.append(p[1] + s)
        a1, a2 = math.atan2(pads[0].n[0], pads[0].n[1]), -math.atan2(pads[1].n[0], pads[1].n[1])
        top = zs[0] + math.sin(a1) * math.cos(a2) / math.sin(a1 + a2) * (zs[1] - zs[0])
        assert stable_region(contacts).y_max == pytest.approx(top, abs=1e-9)
        z1, z2, top_api = stability_points_z(contacts)
        assert (z1[1], z2[1], top_api[1]) == pytest.approx((zs[0], zs[1], top), abs=1e-9)
    # equal angles: the top is the midpoint of z_1 and z_2
    c = [Contact((-1, 0), (math.sin(0.4), math.cos(0.4)), 0, 1 / 0.3),
         Contact((1.5, 0.2), (-math.sin(0.4), math.cos(0.4)), 0, 1 / 0.1)]
    z1, z2, top = stability_points_z(c)
    assert top[1] == pytest.approx(0.5 * (z1[1] + z2[1]))


def test_eq21_multipliers_and_equilibrium_line():
    a1, a2 = 0.3, 0.8
    c = [Contact((-1, 0), (math.sin(a1), math.cos(a1)), 0), Contact((1, 0.3), (-math.sin(a2), math.cos(a2)), 0)]
    lam = frictionless_multipliers(c, (0, 0))
    assert lam == pytest.approx([math.sin(a2) / math.sin(a1 + a2), math.sin(a1) / math.sin(a1 + a2)])
    p, rho = normal_intersection(c)
    for ci, r in zip(c, rho):
        assert np.add(ci.point, np.multiply(r, ci.normal)) == pytest.approx(p)
    # torque row: sum lambda_i x_i x n_i = p_x
    torque = sum(l * (ci.point[0] * ci.normal[1] - ci.point[1] * ci.normal[0]) for l, ci in zip(lam, c))
    assert torque == pytest.approx(p[0])
    region = equilibrium_region(c)
    assert region.kind == "line" and region.contains((p[0], 5.0)) and not region.contains((p[0] + 1e-3, 0))
    assert is_stable_normal_cone(c, (p[0], -3.0)) and not is_stable_normal_cone(c, (p[0] + 0.01, -3.0))


def test_two_contact_not_spanning_is_empty_and_boundary_uses_active_contact():
    c = [Contact((-1, 0), (math.sin(0.3), math.cos(0.3)), 0), Contact((1, 0), (math.sin(0.8), math.cos(0.8)), 0)]
    assert equilibrium_region(c).is_empty and stable_region(c).is_empty
    # e along n_1: contact 2 inactive, the active one is a round pad on a flat floor (Table I, last row)
    c = [Contact((0, 0), (0, 1), 0, 1 / 0.5), Contact((1, 0.5), (-math.sin(0.8), math.cos(0.8)), 0)]
    region = stable_region(c)
    assert region.kind == "half_line" and region.y_max == pytest.approx(0.5) and region.neutral_translation


def test_lower_curvature_raises_the_half_line():
    """Sec. V-C: rounder (larger) pads raise the stability half-line."""
    def top(r):
        return stable_region([Contact((-1, 0), (math.sin(0.5), math.cos(0.5)), 0, 1 / r),
                              Contact((1, 0), (-math.sin(0.5), math.cos(0.5)), 0, 1 / r)]).y_max
    tops = [top(r) for r in (0.05, 0.5, 1.0, 2.5)]
    assert tops == sorted(tops)


# ----------------------------------------------------------------------------- Table I (eq. 19)

def single_contact_hessian(r_b, r_a, s):
    """Exact 2x2 Hessian of the COM height on the single-contact stratum (contact at the origin, n = e).

    r_b, r_a: signed radii of the pad and the terrain (inf = flat). The COM sits at height s above
    the contact. Coordinates: (theta, u) with u the tangential slide (flat pad / flat terrain) or
    the angle phi of the pad centre around the terrain centre.
    """
    def height(theta, u):
        rt = rot(theta)
        if math.isinf(r_b):          # flat pad: the body line y_b = 0 stays tangent to the terrain circle
            n_th = rt @ np.array([0.0, 1.0])
            contact = np.array([0.0, -r_a]) + r_a * n_th     # point of the terrain circle with normal n(theta)
            d = contact - rt @ np.array([u, 0.0])
        elif math.isinf(r_a):        # circular pad on a line y = 0: centre slides at height r_b
            d = np.array([u, r_b]) - rt @ np.array([0.0, r_b])
        else:                        # pad circle tangent to terrain circle: centre on radius |r_a + r_b|
            centre = np.array([0.0, -r_a]) + (r_a + r_b) * np.array([math.sin(u), math.cos(u)])
            d = centre - rt @ np.array([0.0, r_b])
        return (rt @ np.array([0.0, s]) + d)[1]

    h = 1e-3
    f = height
    hxx = (f(h, 0) - 2 * f(0, 0) + f(-h, 0)) / h ** 2
    hyy = (f(0, h) - 2 * f(0, 0) + f(0, -h)) / h ** 2
    hxy = (f(h, h) - f(h, -h) - f(-h, h) + f(-h, -h)) / (4 * h * h)
    return np.array([[hxx, hxy], [hxy, hyy]])


TABLE_I = [
    # (row, r_b pad, r_a terrain, expected threshold s < 1/kB or None = always unstable)
    ("convex support, convex pad", 0.4, 1.5, None),
    ("concave support, convex pad", 0.4, -1.5, 0.4),
    ("concave support, point pad", 0.0, -1.5, 0.0),
    ("convex support, concave pad", -2.0, 0.7, -2.0),
    ("convex support, flat pad", INF, 1.5, None),
    ("flat support, convex pad", 0.4, INF, 0.4),
]


@pytest.mark.parametrize("row, r_b, r_a, threshold", TABLE_I, ids=[r[0] for r in TABLE_I])
def test_table_I_rows_against_exact_rolling(row, r_b, r_a, threshold):
    kb = INF if r_b == 0 else (0.0 if math.isinf(r_b) else 1.0 / r_b)
    ka = 0.0 if math.isinf(r_a) else 1.0 / r_a
    region = stable_region([Contact((0.0, 0.0), (0.0, 1.0), 0, kb, ka)])
    if threshold is None:
        assert region.is_empty
    else:
        assert region.kind == "half_line" and region.y_max == pytest.approx(threshold)
        assert region.neutral_translation == math.isinf(r_a)
    for s in (-3.0, -1.0, -0.3, 0.1, 0.35, 0.45, 0.8, 2.0):
        if threshold is not None and abs(s - threshold) < 0.02:
            continue
        hess = single_contact_hessian(r_b, r_a, s)
        eig = np.linalg.eigvalsh(hess)
        if math.isinf(r_a):   # flat support: the slide u is neutral, the rotation decides
            assert abs(hess[1, 1]) < 1e-6 and abs(hess[0, 1]) < 1e-6
            exact_stable = hess[0, 0] > 0
        else:
            exact_stable = eig.min() > 1e-9
        assert region.contains((0.0, s)) == exact_stable, (row, s, eig)


def test_single_contact_needs_vertical_normal():
    assert stable_region([Contact((0, 0), (0.1, 1), 0, 1.0, -0.2)]).is_empty
    assert stable_region([Contact((0, 0), (0, -1), 0, 1.0, -0.2)]).is_empty
    e = equilibrium_region([Contact((0.3, 0), (0, 1), 0)])
    assert e.kind == "line" and e.x_interval == (0.3, 0.3) and e.contains((0.3, 9.0))


# ----------------------------------------------------------------------------- parallel normals (eq. 24)

def parallel_pads(r_b, r_a, normals=((0, 1), (0, 1)), xs=(-1.0, 1.0), heights=(0.0, 0.0)):
    return [Pad((x, h), n, rb, ra) for x, h, n, rb, ra in zip(xs, heights, normals, r_b, r_a)]


@pytest.mark.parametrize("r_b, r_a, normals", [
    ((0.3, 0.3), (-2.0, -1.0), ((0, 1), (0, 1))),      # both concave supports: all of E
    ((0.3, 0.3), (1.0, 2.0), ((0, 1), (0, 1))),        # both convex: empty
    ((0.3, 0.2), (-1.5, 0.8), ((0, 1), (0, 1))),       # mixed: sub-strip
    ((0.0, 0.5), (1.0, -3.0), ((0, 1), (0, 1))),       # mixed, point pad
    ((0.3, 0.3), (-1.0, 2.0), ((0, 1), (0, -1))),      # floor + ceiling: half-plane side
    ((0.3, 0.3), (1.0, -0.9), ((0, 1), (0, -1))),
])
def test_parallel_normals_against_exact_translation(r_b, r_a, normals):
    pads = parallel_pads(r_b, r_a, normals)
    contacts = [pad.contact() for pad in pads]
    eq, st = equilibrium_region(contacts), stable_region(contacts)
    lo, hi = eq.x_interval
    xs = np.linspace(max(lo, -6.0) + 1e-3, min(hi, 6.0) - 1e-3, 41)
    for cx in xs:
        hpp = second_derivative(lambda u: com_height(pads, (cx, 0.7), dx=u), h=1e-2)
        if abs(hpp) < 1e-5:
            continue                                    # at the sub-strip boundary
        assert st.contains((cx, 0.7)) == (hpp > 0), (cx, hpp)
    assert all(not st.contains((x, 0.0)) for x in (lo - 0.5, hi + 0.5) if math.isfinite(x))


def test_parallel_mixed_sub_strip_formula():
    """kappa_G(c_x) = lambda_1 a_1 + lambda_2 a_2 vanishes at c_x* = (x1 a2 - x2 a1) / (a2 - a1)."""
    a = [1 / (0.3 - 1.5), 1 / (0.2 + 0.8)]             # kA kB / (kA + kB) = 1 / (rA + rB)
    contacts = [pad.contact() for pad in parallel_pads((0.3, 0.2), (-1.5, 0.8))]
    region = stable_region(contacts)
    x1, x2 = -1.0, 1.0
    assert region.kind == "strip"
    assert region.x_interval == pytest.approx((x1, (x1 * a[1] - x2 * a[0]) / (a[1] - a[0])))


def test_parallel_flat_is_neutral_and_regions():
    floor = [Contact((-1, 0), (0, 1), 0, 1 / 0.2), Contact((1, 0), (0, 1), 0, 1 / 0.2)]
    e, s = equilibrium_region(floor), stable_region(floor)
    assert e.kind == "strip" and e.x_interval == (-1, 1) and e.contains((1.0, 3.0))
    assert s.kind == "strip" and s.neutral_translation and not s.contains((1.0, 0.0))
    ceiling = [Contact((-1, 0), (0, 1), 0, 1 / 0.2), Contact((1, 2), (0, -1), 0, 1 / 0.2)]
    e = equilibrium_region(ceiling)
    assert e.kind == "half_plane" and e.x_interval == (-INF, -1)    # bounded by l_1, away from l_2
    lam = frictionless_multipliers(ceiling, (-3.0, 0))
    assert lam == pytest.approx([2.0, 1.0])     # lambda_1 - lambda_2 = 1, -lambda_1 - lambda_2 = -3
    tilted = [Contact((-1, 0), (0.2, 1), 0), Contact((1, 0), (0.2, 1), 0)]
    assert equilibrium_region(tilted).is_empty and stable_region(tilted).is_empty


# ----------------------------------------------------------------------------- three and more contacts

def three_contacts(angles, points):
    return [Contact(x, (math.sin(a), math.cos(a)), 0) for a, x in zip(angles, points)]


def random_three(rng):
    while True:
        angles = rng.uniform(-2.6, 2.6, size=3)
        points = rng.uniform(-2, 2, size=(3, 2))
        contacts = three_contacts(angles, points)
        cols = np.array([(c.normal[0], c.normal[1], c.point[0] * c.normal[1] - c.point[1] * c.normal[0])
                         for c in contacts]).T
        if abs(np.linalg.det(cols)) > 1e-3:
            return contacts


def test_three_contact_strip_boundaries_are_where_one_lambda_vanishes():
    rng = np.random.default_rng(3)
    seen = set()
    for _ in range(200):
        contacts = random_three(rng)
        e, s = equilibrium_region(contacts), stable_region(contacts)
        seen.add(e.kind)
        if e.is_empty:
            for cx in np.linspace(-5, 5, 11):
                assert frictionless_multipliers(contacts, (cx, 0)).min() < 0
            continue
        lo, hi = e.x_interval
        assert s.x_interval == (lo, hi) and s.kind == e.kind
        # the paper's construction: each finite boundary is l'_ij (e inside cone(n_i, n_j)) or l_i (n_i = e)
        candidates = []
        for i, j in itertools.combinations(range(3), 2):
            lam = frictionless_multipliers([contacts[i], contacts[j]], (0, 0))
            if lam.min() > 0:
                candidates.append(normal_intersection([contacts[i], contacts[j]])[0][0])
        for bound in (lo, hi):
            if math.isfinite(bound):
                lam = frictionless_multipliers(contacts, (bound, 0))
                assert np.sort(np.abs(lam))[0] < 1e-9 and lam.min() > -1e-9
                assert min(abs(bound - x) for x in candidates) < 1e-9
                inward = bound + (1e-4 if bound == lo else -1e-4)
                assert frictionless_multipliers(contacts, (inward, 0)).min() > 0
                assert is_stable_normal_cone(contacts, (inward, 0))
                outward = bound - (1e-4 if bound == lo else -1e-4)
                assert frictionless_multipliers(contacts, (outward, 0)).min() < 0
                assert not is_stable_normal_cone(contacts, (outward, 0))
    assert {"strip", "half_plane", "empty"} <= seen


def test_fig8_portion_of_plane_and_entire_plane():
    # (a) normals spanning a portion of the plane: a strip bounded by l'_12 and l'_13
    a = three_contacts((0.5, -0.6, -0.2), ((-1.0, 0.0), (1.0, 0.2), (0.3, -0.1)))
    e = equilibrium_region(a)
    assert e.kind == "strip"
    p12 = normal_intersection([a[0], a[1]])[0][0]
    p13 = normal_intersection([a[0], a[2]])[0][0]
    assert sorted(e.x_interval) == pytest.approx(sorted((p12, p13)))
    # (b) normals spanning the entire plane (a ceiling contact): a half-plane bounded by l'_12
    b = three_contacts((0.5, -0.6, math.pi - 0.3), ((-1.0, 0.0), (1.0, 0.2), (0.5, 1.5)))
    e = equilibrium_region(b)
    assert e.kind == "half_plane"
    p12 = normal_intersection([b[0], b[1]])[0][0]
    bound = e.x_interval[0] if math.isfinite(e.x_interval[0]) else e.x_interval[1]
    assert bound == pytest.approx(p12)
    for other in ((0, 2), (1, 2)):       # the side that does not hold p_13, p_23
        pij = normal_intersection([b[other[0]], b[other[1]]])[0]
        assert not e.contains((pij[0], 0.0))


def test_concurrent_lines_are_not_generic():
    # three normal lines through (0, 1)
    cs = [Contact((x, 0.0), (-x, 1.0), 0) for x in (-1.0, 0.0, 1.0)]
    region = stable_region(cs)
    assert region.is_empty and "concurrent" in region.note
    assert equilibrium_region(cs).kind == "line" and equilibrium_region(cs).x_interval == (0.0, 0.0)
    with pytest.raises(ModelInputError, match="concurrent"):
        frictionless_multipliers(cs, (0, 0))


def test_four_contacts_union_of_three_subsets():
    cs = three_contacts((0.5, -0.6, -0.2), ((-1.0, 0.0), (1.0, 0.2), (0.3, -0.1)))
    cs.append(Contact((2.0, 0.5), (-math.sin(1.0), math.cos(1.0)), 0))
    e, s = equilibrium_region(cs), stable_region(cs)
    subsets = [equilibrium_region(list(t)) for t in itertools.combinations(cs, 3)]
    lo = min(r.x_interval[0] for r in subsets if not r.is_empty)
    hi = max(r.x_interval[1] for r in subsets if not r.is_empty)
    assert e.x_interval == pytest.approx((lo, hi)) and s.x_interval == pytest.approx((lo, hi))
    lam = frictionless_multipliers(cs, (0.5 * (lo + hi), 0))
    assert lam.min() >= 0 and np.count_nonzero(lam) == 3
    # the returned lambda solves eq. (3)
    wrench = sum(l * np.array([c.normal[0], c.normal[1], c.point[0] * c.normal[1] - c.point[1] * c.normal[0]])
                 for l, c in zip(lam, cs))
    assert wrench == pytest.approx([0, 1, 0.5 * (lo + hi)])
    # two opposing walls at different heights + a floor pair: the walls make a pure torque -> half-plane
    walls = [Contact((-1, 0), (0, 1), 0), Contact((1, 0), (0, 1), 0),
             Contact((-3, 1), (1, 0), 0), Contact((3, 2), (-1, 0), 0)]
    e = equilibrium_region(walls)
    assert e.kind == "half_plane" and e.x_interval == pytest.approx((-1, INF))
    assert stable_region(walls).x_interval == pytest.approx((-1, INF))
    # four feet on a flat floor: all normals parallel, not generic
    floor = [Contact((x, 0), (0, 1), 0) for x in (-1, 0, 1, 2)]
    assert equilibrium_region(floor).x_interval == (-1, 2)
    assert stable_region(floor).is_empty


def test_equilibrium_region_equals_the_frictionless_lp_region():
    """E (Prop. 5.1, Sec. V) is Or & Rimon's R(w) with mu = 0 under gravity: an independent route (an LP)."""
    rng = np.random.default_rng(5)
    kinds = {}
    for _ in range(800):
        contacts = []
        for _ in range(int(rng.integers(1, 6))):
            r = rng.random()     # exact vertical / horizontal normals make the line and parallel cases
            angle = (math.pi / 2 if r < 0.15 else -math.pi / 2 if r < 0.2 else
                     rng.choice([0.0, math.pi]) if r < 0.25 else math.pi / 2 + rng.uniform(-2.8, 2.8))
            contacts.append(Contact(tuple(np.round(rng.uniform(-2, 2, 2), 1)), (math.cos(angle), math.sin(angle)), 0.0))
        e, lp = equilibrium_region(contacts), feasible_region(contacts)
        kinds[e.kind] = kinds.get(e.kind, 0) + 1
        assert e.is_empty == lp.is_empty, (contacts, e, lp)
        if not e.is_empty:
            assert e.x_interval == pytest.approx(lp.x_interval, abs=1e-7), (contacts, e, lp)
            stable = stable_region(contacts)       # E^S is inside E
            assert stable.is_empty or (stable.x_interval[0] >= e.x_interval[0] - 1e-9
                                       and stable.x_interval[1] <= e.x_interval[1] + 1e-9)
    assert all(kinds.get(kind, 0) >= 50 for kind in ("empty", "line", "strip", "half_plane", "plane")), kinds


def test_region_contains_and_kinds():
    r = Region("half_line", (1.0, 1.0), 2.0)
    assert r.contains((1.0, 1.9)) and not r.contains((1.0, 2.0)) and not r.contains((1.1, 0.0))
    assert Region("plane", (-INF, INF)).contains((1e9, -1e9))
    assert not Region("empty").contains((0, 0)) and Region("empty").is_empty
    with pytest.raises(ModelInputError, match="kind"):
        Region("disc")


# ----------------------------------------------------------------------------- bad inputs

@pytest.mark.parametrize("call, match", [
    (lambda: stable_region([]), "contacts"),
    (lambda: stable_region([(0, 0)]), r"contacts\[0\]"),
    (lambda: stable_region(5), "contacts"),
    (lambda: frictionless_multipliers([Contact((0, 0), (0, 1), 0)], (0, math.nan)), "com"),
    (lambda: frictionless_multipliers([Contact((0, 0), (1, 1), 0)], (0, 0)), "contacts"),
    (lambda: relative_curvature([Contact((0, 0), (0, 1), 0)], (0, 0)), "contacts"),
    (lambda: normal_intersection([Contact((0, 0), (0, 1), 0), Contact((1, 0), (0, 1), 0)]), "parallel"),
    (lambda: stability_points_z([Contact((0, 0), (0.3, 1), 0, 1, 0.5), Contact((1, 0), (-0.3, 1), 0, 1)]),
     "terrain_curvature"),
    (lambda: multipliers_function(4), "k"),
    (lambda: Region("strip", 5), "Region.x_interval"),
    (lambda: rotation_curvature(0.3, 0.0, 0.0), "pad_curvature \\+ terrain_curvature"),
    (lambda: is_stable_normal_cone([Contact((0, 0), (0, 1), 0)], "ab"), "com"),
])
def test_bad_inputs_name_the_argument(call, match):
    with pytest.raises(ModelInputError, match=match):
        call()


# ----------------------------------------------------------------------------- symbolic twins

def test_multiplier_twins_match_numeric():
    rng = np.random.default_rng(11)
    f2, f3 = multipliers_function(2), multipliers_function(3)
    assert f2.name_in() == ["points", "normals", "com"] and f2.name_out() == ["lambda", "line_x"]
    assert f3.name_out() == ["lambda"]
    for _ in range(50):
        pads = random_two_contact(rng)
        c2 = [pad.contact() for pad in pads]
        com = rng.uniform(-2, 2, size=2)
        pts, nrm, _, _ = contact_arrays(c2)
        out = f2(points=pts, normals=nrm * rng.uniform(0.5, 2.0), com=com)   # normals are normalised inside
        assert out["lambda"].full().ravel() == pytest.approx(frictionless_multipliers(c2, com), abs=1e-12)
        assert float(out["line_x"]) == pytest.approx(normal_intersection(c2)[0][0], abs=1e-12)
        c3 = random_three(rng)
        pts, nrm, _, _ = contact_arrays(c3)
        lam = f3(points=pts, normals=nrm, com=com)["lambda"].full().ravel()
        assert lam == pytest.approx(frictionless_multipliers(c3, com), rel=1e-9, abs=1e-9)


def test_kappa_G_twin_matches_numeric_general_curvatures():
    rng = np.random.default_rng(12)
    f = kappa_G_function()
    assert f.name_in() == ["points", "normals", "pad_curvature", "terrain_curvature", "com"]
    assert f.name_out() == ["kappa_G", "p", "lambda", "y_max"]
    for _ in range(60):
        pads = random_two_contact(rng, curved=rng.random() < 0.7)
        contacts = [pad.contact() for pad in pads]
        com = rng.uniform(-2, 2, size=2)
        pts, nrm, kb, ka = contact_arrays(contacts)
        out = f(points=pts, normals=nrm, pad_curvature=kb, terrain_curvature=ka, com=com)
        assert float(out["kappa_G"]) == pytest.approx(relative_curvature(contacts, com), abs=1e-10)
        assert out["p"].full().ravel() == pytest.approx(normal_intersection(contacts)[0], abs=1e-12)
        region = stable_region(contacts)
        if region.kind == "half_line":
            assert float(out["y_max"]) == pytest.approx(region.y_max, abs=1e-10)


def test_kappa_G_twin_point_pad_is_finite_with_gradient():
    import casadi as ca
    contacts = [Contact((-1, 0), (math.sin(0.5), math.cos(0.5)), 0),
                Contact((1, 0), (-math.sin(0.4), math.cos(0.4)), 0)]
    pts, nrm, kb, ka = contact_arrays(contacts)
    assert np.isinf(kb).all()
    f = kappa_G_function()
    pts_sym = ca.SX.sym("x", 2, 2)
    out = f(points=pts_sym, normals=nrm, pad_curvature=kb, terrain_curvature=ka, com=[0, -1])["kappa_G"]
    grad = ca.Function("g", [pts_sym], [ca.jacobian(out, pts_sym)])(pts)
    assert np.all(np.isfinite(np.array(grad)))
    assert float(f(pts, nrm, kb, ka, [0, -1])[0]) == pytest.approx(relative_curvature(contacts, (0, -1)))
