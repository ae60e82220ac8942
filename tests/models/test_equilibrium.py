"""Frictional equilibrium regions (Or & Rimon Sec. II-III) against independent routes.

- the LP (Theorem 1) against the closed-form pairwise hull (Prop. II.1 plus the
  three-contact rays) on >= 1000 seeded stances, counting every kind of region;
- two-contact strips against the graphical construction of Lemma II.2, built
  here from cone polygons with a clipper of this file;
- the paper's Examples 1-3 and the Sec. IV critical forces, from geometry;
- the robust region (Theorem 2) against its four strips, point by point;
- the CasADi twin against numpy; every bad input.
"""

import collections
import itertools
import math

import numpy as np
import pytest

from models import Contact, ModelInputError, Wrench, WrenchBox
from models.equilibrium import (RobustRegion, Strip, UnboundedRegionError, _tau_extreme, equilibrium_multipliers,
                                equilibrium_residual_function, feasible_region, pairwise_region, robust_region)
from tests import stances

GRAVITY = Wrench()


def kind(strip):
    if strip.is_empty:
        return "empty"
    low, high = math.isinf(strip.tau_min), math.isinf(strip.tau_max)
    return "plane" if low and high else ("one-side" if low or high else "bounded")


def same(a, b, tol=1e-9):
    """Equal tau bounds: inf == inf, finite ones within tol (relative above 1)."""
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def same_strip(s1, s2, tol=1e-9):
    return s1.is_empty == s2.is_empty and (s1.is_empty or (same(s1.tau_min, s2.tau_min, tol)
                                                           and same(s1.tau_max, s2.tau_max, tol)))


def literal_prop_ii1(contacts, wrench):
    """Prop. II.1 as printed: the hull of the single and two-contact regions only."""
    low, high = math.inf, -math.inf
    for subset in itertools.chain(([c] for c in contacts), itertools.combinations(contacts, 2)):
        strip = pairwise_region(list(subset), wrench)
        if not strip.is_empty:
            low, high = min(low, strip.tau_min), max(high, strip.tau_max)
    return Strip(wrench, low, high)


# ------------------------------------------------------------ LP == closed form

def test_lp_equals_closed_form_on_a_thousand_stances():
    counts = collections.Counter()
    per_k = collections.Counter()
    gap = 0
    worst = 0.0
    suite = stances.stance_suite()
    assert len(suite) >= 1000
    for label, contacts, wrench in suite:
        lp, closed = feasible_region(contacts, wrench), pairwise_region(contacts, wrench)
        assert same_strip(lp, closed), (label, contacts, wrench, lp, closed)
        counts[kind(lp)] += 1
        per_k[len(contacts)] += 1
        if label == "force-closure":
            assert kind(lp) == "plane"
        if not lp.is_empty:
            for a, b in ((lp.tau_min, closed.tau_min), (lp.tau_max, closed.tau_max)):
                if math.isfinite(a):
                    worst = max(worst, abs(a - b))
        if not same_strip(literal_prop_ii1(contacts, wrench), lp):
            gap += 1
    # The suite must exercise every case, not just the easy one.
    assert counts["bounded"] >= 150 and counts["empty"] >= 150, counts
    assert counts["one-side"] >= 150 and counts["plane"] >= 150, counts
    assert all(per_k[k] >= 100 for k in range(2, 7)), per_k
    assert gap >= 50, gap          # stances where Prop. II.1 as printed is wrong
    assert worst < 1e-9


DEGENERATE = {
    "one frictionless contact under gravity (a line)": [Contact((0.3, 0.0), (0.0, 1.0), 0.0)],
    "one contact that cannot hold (empty)": [Contact((0.3, 0.0), (1.0, 0.0), 0.2)],
    "two frictionless floor contacts": [Contact((-1.0, 0.0), (0.0, 1.0), 0.0), Contact((2.0, 0.5), (0.0, 1.0), 0.0)],
    "two contacts at one point": [Contact((0.0, 0.0), (0.3, 1.0), 0.2), Contact((0.0, 0.0), (-0.3, 1.0), 0.2)],
    "frictionless collinear pinch plus floor": [Contact((-1.0, 0.0), (1.0, 0.0), 0.0),
                                                Contact((1.0, 0.0), (-1.0, 0.0), 0.0),
                                                Contact((0.0, -1.0), (0.0, 1.0), 0.0)],
    "frictionless offset pinch plus floor": [Contact((-1.0, 0.2), (1.0, 0.0), 0.0),
                                             Contact((1.0, -0.1), (-1.0, 0.0), 0.0),
                                             Contact((0.0, -1.0), (0.0, 1.0), 0.0)],
    "three concurrent frictionless normals": [Contact((0.0, -1.0), (0.0, 1.0), 0.0),
                                              Contact(_p := (math.cos(math.radians(30)), math.sin(math.radians(30))),
                                                      (-_p[0], -_p[1]), 0.0),
                                              Contact((-_p[0], _p[1]), (_p[0], -_p[1]), 0.0)],
    "parallel cone edges": [Contact((0.0, 0.0), (0.0, 1.0), 0.5), Contact((1.0, 0.0), (0.0, 1.0), 0.5)],
}


@pytest.mark.parametrize("name", sorted(DEGENERATE))
@pytest.mark.parametrize("wrench", [GRAVITY, Wrench((0.2, -1.0), 0.1)])
def test_lp_equals_closed_form_on_degenerate_stances(name, wrench):
    contacts = DEGENERATE[name]
    assert same_strip(feasible_region(contacts, wrench), pairwise_region(contacts, wrench))


def test_single_contact_holding_the_wrench_is_the_line_through_it():
    # -f_ext inside the cone: f_1 = -f_ext, so the wrench's line of action must pass through x_1:
    # R(w) is the line x_1 + o + s f_ext, o the offset with cross(o, f_ext) = -tau_ext.
    # The LP's min and max then differ by rounding only; the line must not read as empty.
    rng = np.random.default_rng(21)
    for _ in range(200):
        wrench = stances.random_wrench(rng)
        g = math.atan2(-wrench.force[1], -wrench.force[0])
        mu = float(rng.uniform(0.05, 1.0))
        normal = stances._unit(g + rng.uniform(-0.9, 0.9) * math.atan(mu))
        point = tuple(rng.uniform(-50.0, 50.0, 2))
        contacts = [Contact(point, normal, mu)]
        (fx, fy), tau = wrench.force, wrench.torque
        offset = -tau / (fx * fx + fy * fy) * np.array([fy, -fx])
        on_line = np.array(point) + offset + np.outer(rng.uniform(-5, 5, 3), wrench.force)
        for strip in (feasible_region(contacts, wrench), pairwise_region(contacts, wrench)):
            assert not strip.is_empty and strip.width == pytest.approx(0.0, abs=1e-12)
            assert strip.contains(on_line, tol=1e-9).all()
            assert not strip.contains(on_line[0] + 1e-3 * np.array([fy, -fx]))


def test_degenerate_stances_have_the_expected_regions():
    line = feasible_region(DEGENERATE["one frictionless contact under gravity (a line)"])
    assert line.x_interval == pytest.approx((0.3, 0.3))
    assert feasible_region(DEGENERATE["one contact that cannot hold (empty)"]).is_empty
    assert feasible_region(DEGENERATE["two frictionless floor contacts"]).x_interval == pytest.approx((-1.0, 2.0))
    # Concurrent normals: the three-contact ray has zero torque, so the region stays a point-line.
    assert feasible_region(DEGENERATE["three concurrent frictionless normals"]).x_interval == pytest.approx((0.0, 0.0))
    assert kind(feasible_region(DEGENERATE["frictionless offset pinch plus floor"])) == "one-side"


def test_three_frictionless_contacts_make_a_half_plane_that_prop_ii1_misses():
    rng = np.random.default_rng(3)
    for _ in range(20):
        contacts = stances.frictionless_couple_stance(rng)
        lp = feasible_region(contacts)
        assert kind(lp) == "one-side"
        assert kind(literal_prop_ii1(contacts, GRAVITY)) in ("bounded", "empty")
        for pair in itertools.combinations(contacts, 2):   # every pair: a line or nothing
            strip = feasible_region(list(pair))
            assert strip.is_empty or strip.tau_min == pytest.approx(strip.tau_max, abs=1e-12)
        assert same_strip(pairwise_region(contacts), lp)


# ---------------------------------------------------- Lemma II.2, independently

def clip(polygon, a, c):
    """Keep the part of ``polygon`` with a.y + c <= 0 (Sutherland-Hodgman, written again on purpose)."""
    out = []
    for p, q in zip(polygon, polygon[1:] + polygon[:1]):
        fp, fq = a[0] * p[0] + a[1] * p[1] + c, a[0] * q[0] + a[1] * q[1] + c
        if fp <= 0:
            out.append(p)
        if fp * fq < 0:
            t = fp / (fp - fq)
            out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
    return out


def cone_intersection_x_extent(cones, size):
    """x-extent of the intersection of cone regions ``x_i + s_i C_i`` inside a box of half-size ``size``."""
    polygon = [(-size, -size), (size, -size), (size, size), (-size, size)]
    for contact, sign in cones:
        (ux, uy), (wx, wy) = contact.edges
        u, w = (sign * ux, sign * uy), (sign * wx, sign * wy)
        x = contact.point
        # cross(w, y - x) >= 0 and cross(y - x, u) >= 0, as a.y + c <= 0.
        for a in ((w[1], -w[0]), (-u[1], u[0])):
            polygon = clip(polygon, a, -(a[0] * x[0] + a[1] * x[1]))
            if not polygon:
                return None
    xs = [p[0] for p in polygon]
    return min(xs), max(xs)


def vertical_strip(cones):
    """The vertical strip spanned by a cone-intersection polygon, infinite sides detected by growing the box."""
    small, large = cone_intersection_x_extent(cones, 1e3), cone_intersection_x_extent(cones, 1e4)
    if small is None:
        return None
    lo = -math.inf if large[0] < small[0] - 1.0 else small[0]
    hi = math.inf if large[1] > small[1] + 1.0 else small[1]
    return lo, hi


def lemma_ii2_membership(contacts, xs):
    """Lemma II.2: R = ((S++ u S--) n S2) u ((S+- u S-+) n not S2), evaluated at abscissae xs."""
    c1, c2 = contacts

    def member(strip):
        return np.zeros(len(xs), bool) if strip is None else (xs >= strip[0]) & (xs <= strip[1])

    s = {(a, b): member(vertical_strip([(c1, a), (c2, b)])) for a in (1, -1) for b in (1, -1)}
    s2 = (xs >= min(c1.point[0], c2.point[0])) & (xs <= max(c1.point[0], c2.point[0]))
    return ((s[1, 1] | s[-1, -1]) & s2) | ((s[1, -1] | s[-1, 1]) & ~s2)


def upright(contacts):
    """Both friction cones in the open upper half-plane: the setting Lemma II.2 assumes."""
    return all(edge[1] > 0.02 for c in contacts for edge in c.edges)


def test_two_contact_strip_matches_lemma_ii2_graphical_construction():
    rng = np.random.default_rng(11)
    xs_all = np.linspace(-4.0, 4.0, 801)
    kinds = collections.Counter()
    tested = 0
    while tested < 150:
        contacts = stances.random_contacts(rng, 2, mu=(0.05, 1.0), frictionless=0.0)
        if not upright(contacts):
            continue
        tested += 1
        strip = feasible_region(contacts)
        kinds[kind(strip)] += 1
        ends = [] if strip.is_empty else list(strip.x_interval)
        ends += [c.point[0] for c in contacts]
        for c1s in (1, -1):
            for c2s in (1, -1):
                extent = vertical_strip([(contacts[0], c1s), (contacts[1], c2s)])
                ends += list(extent or ())
        finite_ends = np.array([e for e in ends if math.isfinite(e)])
        xs = xs_all[np.min(np.abs(xs_all[:, None] - finite_ends[None, :]), axis=1) > 1e-6]
        lemma = lemma_ii2_membership(contacts, xs)
        lp = strip.contains(np.column_stack([xs, np.zeros_like(xs)]))
        assert np.array_equal(lemma, lp), (contacts, strip)
    assert kinds["bounded"] >= 30 and kinds["empty"] >= 10, kinds


def test_lemma_ii2_fails_for_cones_that_are_not_upright():
    # Both cones point down and intersect below the contacts: S++ is a non-empty
    # strip, but no forces in C1 + C2 (all downward) can hold the weight.
    contacts = [Contact((-1.0, 0.0), (0.3, -1.0), 0.3), Contact((1.0, 0.0), (-0.3, -1.0), 0.3)]
    assert vertical_strip([(contacts[0], 1), (contacts[1], 1)]) is not None
    assert lemma_ii2_membership(contacts, np.array([0.0])).all()
    assert feasible_region(contacts).is_empty


# ------------------------------------------------------------ paper examples

def test_example_1_two_contacts_give_the_strip_spanned_by_the_cone_intersection():
    # Fig. 1(a): two contacts on a V, gravity: R(w) = vertical strip spanned by C1 n C2.
    contacts = [Contact((-1.0, 0.0), (math.sin(0.5), math.cos(0.5)), 0.5),
                Contact((1.0, 0.3), (-math.sin(0.4), math.cos(0.4)), 0.4)]
    expected = cone_intersection_x_extent([(contacts[0], 1), (contacts[1], 1)], 1e3)
    assert feasible_region(contacts).x_interval == pytest.approx(expected, abs=1e-9)
    assert pairwise_region(contacts).x_interval == pytest.approx(expected, abs=1e-9)


def test_example_2_six_contacts_are_the_hull_of_the_pairwise_lp_strips():
    # Fig. 1(b): six contacts on uneven ground; edges come from a pair each.
    slopes = [0.5, 0.2, -0.1, 0.15, -0.3, -0.6]
    xs = [-2.5, -1.6, -0.5, 0.4, 1.5, 2.4]
    contacts = [Contact((x, 0.1 * i), (-math.sin(a), math.cos(a)), 0.3) for i, (x, a) in enumerate(zip(xs, slopes))]
    region = feasible_region(contacts)
    assert kind(region) == "bounded"
    pairs = {(i, j): feasible_region([contacts[i], contacts[j]]) for i, j in itertools.combinations(range(6), 2)}
    feasible = {ij: s for ij, s in pairs.items() if not s.is_empty}
    left = min(s.x_interval[0] for s in feasible.values())
    right = max(s.x_interval[1] for s in feasible.values())
    assert region.x_interval == pytest.approx((left, right), abs=1e-9)
    assert all(region.x_interval[0] - 1e-9 <= s.x_interval[0] for s in feasible.values())


def example_3():
    """Two contacts with mu = 0.4 (Fig. 3); W = [-kappa, kappa] x [0, nu] in the paper's (p, q)."""
    contacts = [Contact((-1.0, 0.0), (math.sin(0.6), math.cos(0.6)), 0.4),
                Contact((1.0, 0.0), (-math.sin(0.6), math.cos(0.6)), 0.4)]
    kappa = 0.3
    nu = math.dist(contacts[0].point, contacts[1].point) / 8.0
    # Our p = -p_paper and q = -q_paper: p in [-kappa, kappa] (symmetric), q in [-nu, 0].
    return contacts, WrenchBox(p=(-kappa, kappa), q=(-nu, 0.0))


def test_example_3_robust_region_is_a_parallelogram_on_its_four_strips():
    contacts, box = example_3()
    region = robust_region(contacts, box)
    assert region.is_bounded and not region.is_empty
    vertices = region.vertices
    assert vertices.shape == (4, 2)
    area = 0.5 * np.sum(vertices[:, 0] * np.roll(vertices[:, 1], -1) - np.roll(vertices[:, 0], -1) * vertices[:, 1])
    assert area > 1e-3                    # counter-clockwise, non-degenerate
    # Each vertex is on two strip sides of different force directions.
    for vertex in vertices:
        on = [s for s in region.strips if min(abs(s.torque(vertex) - s.tau_min), abs(s.torque(vertex) - s.tau_max)) < 1e-9]
        assert len({s.wrench.force for s in on}) == 2
        assert all(s.contains(vertex) for s in region.strips)
    # Theorem 2, our signs: tau_min(p) - q_lo <= cross(x, (p, -1)) <= tau_max(p) - q_hi.
    rng = np.random.default_rng(5)
    points = rng.uniform(-1.5, 1.5, (4000, 2))
    expected = np.ones(len(points), bool)
    for p in box.p:
        strip = feasible_region(contacts, Wrench((p, -1.0)))
        c = points[:, 0] * -1.0 - points[:, 1] * p
        expected &= (c >= strip.tau_min - box.q[0]) & (c <= strip.tau_max - box.q[1])
    assert np.array_equal(region.contains(points), expected)
    assert expected.sum() > 100
    # Theorem 2's content, by another LP (eq. 1 at a given COM): inside R(W) every wrench of the
    # box, vertices and interior alike, is held; outside, some vertex is not.
    wrenches = [w for w in box.vertices()] + [Wrench.from_box_point(rng.uniform(*box.p), rng.uniform(*box.q))
                                             for _ in range(4)]
    sample = points[np.abs(region.margin(points)) > 1e-6][:150]
    for com, inside in zip(sample, region.contains(sample)):
        held = [equilibrium_multipliers(contacts, com, w) is not None for w in wrenches]
        assert all(held) if inside else not all(held[:4]), (com, inside, held)
    assert 20 <= region.contains(sample).sum() <= len(sample) - 20


def test_robust_region_is_the_intersection_of_the_vertex_strips_on_random_stances():
    rng = np.random.default_rng(8)
    counts = collections.Counter()
    for _ in range(60):
        contacts = stances.random_contacts(rng, int(rng.integers(2, 5)), tilt=math.radians(50.0), mu=(0.2, 0.9))
        box = WrenchBox(p=tuple(sorted(rng.uniform(-0.3, 0.3, 2))), q=tuple(sorted(rng.uniform(-0.2, 0.2, 2))))
        region = robust_region(contacts, box)
        counts["empty" if region.is_empty else "bounded" if region.is_bounded else "unbounded"] += 1
        strips = [feasible_region(contacts, w) for w in box.vertices()]
        for mine, direct in zip(region.strips, strips):
            assert same_strip(mine, direct, 1e-8)
        points = rng.uniform(-1.5, 1.5, (2000, 2))
        expected = np.logical_and.reduce([s.contains(points, tol=0.0) for s in strips])
        got = region.contains(points, tol=0.0)
        margin = np.min([np.abs(s.margin(points)) for s in strips if not s.is_empty] or [np.full(len(points), 1.0)], axis=0)
        clear = margin > 1e-9               # boundary points can go either way in rounding
        assert np.array_equal(got[clear], expected[clear])
        if region.is_bounded and not region.is_empty:
            for vertex in region.vertices:
                assert all(s.contains(vertex, tol=1e-7) for s in strips)
    assert counts["bounded"] >= 10 and counts["empty"] >= 5, counts


def test_zero_width_p_box_gives_a_strip():
    contacts, _ = example_3()
    region = robust_region(contacts, WrenchBox(p=(0.1, 0.1), q=(-0.1, 0.05)))
    assert not region.is_bounded and not region.is_empty
    with pytest.raises(UnboundedRegionError, match="clip"):
        region.vertices
    strip = feasible_region(contacts, Wrench((0.1, -1.0)))
    lo, hi = strip.interval()
    norm = math.hypot(0.1, 1.0)
    points = np.random.default_rng(2).uniform(-2, 2, (3000, 2))
    s = points @ np.array(strip.normal)
    # The two q strips are one strip shifted by their torques: a.x in [lo - q_lo/|f|, hi - q_hi/|f|].
    expected = (s >= lo + 0.1 / norm) & (s <= hi - 0.05 / norm)
    clear = np.minimum(np.abs(s - lo - 0.1 / norm), np.abs(s - hi + 0.05 / norm)) > 1e-9
    assert np.array_equal(region.contains(points, tol=0.0)[clear], expected[clear])
    assert expected.sum() > 100
    polygon = region.clip(-2, 2, -2, 2)
    assert len(polygon) >= 3 and region.contains(polygon, tol=1e-9).all()
    assert np.array_equal(region.contains(points, tol=0.0),
                          region.strips[0].contains(points, tol=0.0) & region.strips[1].contains(points, tol=0.0))


def test_degenerate_robust_regions_do_not_crash():
    contacts = DEGENERATE["two frictionless floor contacts"]
    # A line (p fixed, q range equal to the strip's torque width) and a point.
    width = feasible_region(contacts).tau_max - feasible_region(contacts).tau_min
    line = robust_region(contacts, WrenchBox(p=(0.0, 0.0), q=(0.0, width)))   # the line x = 2
    assert not line.is_empty and not line.is_bounded
    assert line.contains((2.0, 7.0)) and not line.contains((1.9, 0.0))
    assert line.margin((2.0, 0.0)) == pytest.approx(0.0, abs=1e-12) and line.margin((1.0, 0.0)) == pytest.approx(-1.0)
    assert line.clip(-5, 5, -5, 5)[:, 0] == pytest.approx(2.0)
    single = [Contact((0.0, 0.0), (0.0, 1.0), 0.5)]
    point = robust_region(single, WrenchBox(p=(-0.1, 0.1), q=(0.0, 0.0)))
    assert point.is_bounded and point.vertices == pytest.approx(np.array([[0.0, 0.0]]))
    assert point.margin((0.0, 0.0)) == pytest.approx(0.0, abs=1e-12)
    assert point.margin((3.0, 4.0)) == pytest.approx(-5.0)
    empty = robust_region(single, WrenchBox(p=(-0.1, 0.1), q=(0.0, 0.1)))
    assert empty.is_empty and empty.vertices.shape == (0, 2) and not empty.contains((0.0, 0.0))
    assert empty.margin((0.0, 0.0)) == -math.inf and empty.clip(-1, 1, -1, 1).shape == (0, 2)


def test_robust_margin_is_the_signed_distance():
    contacts, box = example_3()
    region = robust_region(contacts, box)
    v = region.vertices
    # Dense boundary samples give the distance from outside points.
    t = np.linspace(0.0, 1.0, 4001)[:, None]
    boundary = np.vstack([v[i] + t * (v[(i + 1) % 4] - v[i]) for i in range(4)])
    points = np.random.default_rng(4).uniform(-1.5, 1.5, (300, 2))
    margin = region.margin(points)
    distance = np.min(np.hypot(*(points[:, None, :] - boundary[None]).transpose(2, 0, 1)), axis=1)
    inside = region.contains(points)
    assert np.all(margin[inside] >= 0) and np.all(margin[~inside] < 0)
    # Sampling spacing bounds the error of the brute-force distance.
    assert np.allclose(np.abs(margin), distance, atol=np.max(np.ptp(v, axis=0)) / 4000)
    assert region.margin(points[0]) == pytest.approx(margin[0])


# --------------------------------------------------------- Sec. IV experiment

def critical_p(contacts, h, upper=0.86):
    """Largest p >= 0 with the COM (0, h) in R((p, -1)), by bisection on the LP region."""
    lo, hi = 0.0, upper
    assert feasible_region(contacts, Wrench((0.0, -1.0))).contains((0.0, h))
    assert not feasible_region(contacts, Wrench((hi, -1.0))).contains((0.0, h))
    for _ in range(45):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if feasible_region(contacts, Wrench((mid, -1.0))).contains((0.0, h), tol=0.0) else (lo, mid)
    return lo


def beta1(h, spacing):
    """Tipping about x2: the force line through x2 (Or & Rimon Sec. IV, as printed)."""
    return math.atan(spacing / (2.0 * h))


def beta2(h, spacing, alpha, mu):
    """Sliding at both contacts: the force line through the cw-edge intersection (derived; see report).

    tan(beta2) = sin 2g / (2 h sin 2a / l - cos 2a - cos 2g), g = atan(mu). The paper
    prints sin 2g where sin 2a belongs; with sin 2g the cot-lines are parallel to
    cot(beta1) and never cross, contradicting its own h = 517 mm switch.
    """
    g = math.atan(mu)
    den = 2.0 * h * math.sin(2 * alpha) / spacing - math.cos(2 * alpha) - math.cos(2 * g)
    return math.pi / 2 if den <= 0 else math.atan(math.sin(2 * g) / den)


def test_sec_iv_critical_force_is_the_smaller_of_beta1_and_beta2():
    contacts = stances.v_terrain_stance()
    spacing, alpha, mu = stances.V_SPACING, stances.V_ALPHA, stances.V_MU
    switch = spacing / (2.0 * math.tan(alpha - math.atan(mu)))
    assert switch == pytest.approx(0.517)
    regimes = collections.Counter()
    for h in np.linspace(0.2, 1.6, 15):
        b1, b2 = beta1(h, spacing), beta2(h, spacing, alpha, mu)
        regimes["tip" if b1 < b2 else "slide"] += 1
        assert (b1 < b2) == (h < switch)
        assert critical_p(contacts, h) == pytest.approx(math.tan(min(b1, b2)), abs=1e-9)
    assert regimes["tip"] >= 3 and regimes["slide"] >= 3


def test_sec_iv_beta2_as_printed_contradicts_the_lp():
    # As printed (sin 2g where sin 2a belongs), cot(beta2) = 2h/l - (cos 2a + cos 2g) / sin 2g runs
    # parallel to cot(beta1) = 2h/l and below it, so min(beta1, beta2) would always be beta1 (tipping,
    # no switch at h = 517 mm). Above the switch the LP's critical force is well below tipping.
    spacing, alpha, mu = stances.V_SPACING, stances.V_ALPHA, stances.V_MU
    g = math.atan(mu)
    contacts = stances.v_terrain_stance()
    for h in (0.7, 1.0, 1.4):
        printed = math.atan(math.sin(2 * g) / (2 * h * math.sin(2 * g) / spacing
                                               - math.cos(2 * alpha) - math.cos(2 * g)))
        assert min(beta1(h, spacing), printed) == beta1(h, spacing)
        assert critical_p(contacts, h) < math.tan(beta1(h, spacing)) - 1e-3


# ------------------------------------------------------------------ Strip API

def test_strip_contains_is_vectorized_and_matches_scalar_calls():
    contacts, _ = example_3()
    strip = feasible_region(contacts, Wrench((0.2, -1.0), 0.05))
    points = np.random.default_rng(1).uniform(-2, 2, (500, 2))
    inside = strip.contains(points)
    assert inside.dtype == bool and inside.shape == (500,)
    assert [strip.contains(p) for p in points] == inside.tolist()
    assert isinstance(strip.contains(points[0]), bool)
    lo, hi = strip.interval()
    s = points @ np.array(strip.normal)
    assert np.array_equal(inside, (s >= lo - 1e-9) & (s <= hi + 1e-9))
    assert np.allclose(strip.margin(points), np.minimum(s - lo, hi - s))
    assert strip.direction == pytest.approx(np.array([0.2, -1.0]) / math.hypot(0.2, 1.0))


def test_empty_strip_convention_contains_nothing():
    strip = Strip(GRAVITY, 1.0, -1.0)
    assert strip.is_empty and (strip.tau_min, strip.tau_max) == (math.inf, -math.inf)
    assert not strip.contains((0.0, 0.0)) and not strip.contains(np.zeros((4, 2))).any()
    assert strip.clip(-1, 1, -1, 1).shape == (0, 2) and strip.x_interval == (math.inf, -math.inf)
    assert feasible_region(DEGENERATE["one contact that cannot hold (empty)"]) == Strip.empty(GRAVITY)


def test_strip_clip_is_a_ccw_polygon_inside_the_strip():
    contacts, _ = example_3()
    strip = feasible_region(contacts, Wrench((0.3, -1.0), 0.1))
    polygon = strip.clip(-3, 3, -1, 4)
    assert len(polygon) >= 4 and strip.contains(polygon).all()
    area = 0.5 * np.sum(polygon[:, 0] * np.roll(polygon[:, 1], -1) - np.roll(polygon[:, 0], -1) * polygon[:, 1])
    assert area > 0                                   # counter-clockwise
    assert np.all((polygon >= [-3 - 1e-12, -1 - 1e-12]) & (polygon <= [3 + 1e-12, 4 + 1e-12]))
    # Monte Carlo area of strip n box agrees with the polygon's.
    samples = np.random.default_rng(6).uniform([-3, -1], [3, 4], (200000, 2))
    assert area == pytest.approx(30.0 * strip.contains(samples, tol=0.0).mean(), rel=0.02)
    half = feasible_region(DEGENERATE["frictionless offset pinch plus floor"])
    assert half.clip(-3, 3, -3, 3).shape[0] >= 3


def test_x_interval_refuses_a_tilted_force_naming_the_wrench():
    strip = feasible_region(example_3()[0], Wrench((0.2, -1.0)))
    with pytest.raises(ModelInputError, match=r"wrench Wrench\(force=\(0\.2, -1\.0\)"):
        strip.x_interval


# ----------------------------------------------------------- symbolic twin

def residual_numpy(points, normals, mu, com, forces, wrench):
    total = np.array(wrench[:2], float)
    torque = float(wrench[2])
    for i in range(points.shape[1]):
        contact = Contact(tuple(points[:, i]), tuple(normals[:, i]), float(mu[i]))
        f = forces[2 * i] * np.array(contact.edges[0]) + forces[2 * i + 1] * np.array(contact.edges[1])
        total += f
        r = points[:, i] - com
        torque += r[0] * f[1] - r[1] * f[0]
    return np.array([*total, torque])


def test_residual_function_signature():
    fn = equilibrium_residual_function(3)
    assert fn.name() == "friction_equilibrium"
    assert fn.name_in() == ["points", "normals", "mu", "com", "forces", "wrench"]
    assert fn.name_out() == ["residual"]
    assert [fn.size_in(i) for i in range(6)] == [(2, 3), (2, 3), (1, 3), (2, 1), (6, 1), (3, 1)]
    assert fn.size_out(0) == (3, 1)


def test_residual_function_matches_numpy_on_random_inputs():
    rng = np.random.default_rng(9)
    for k in (1, 2, 4):
        fn = equilibrium_residual_function(k)
        for _ in range(10):
            angles = rng.uniform(0, 2 * np.pi, k)
            args = (rng.normal(size=(2, k)), np.vstack([np.cos(angles), np.sin(angles)]), rng.uniform(0, 1, k),
                    rng.normal(size=2), rng.uniform(0, 2, 2 * k), rng.normal(size=3))
            got = np.array(fn(*args)).ravel()
            assert np.allclose(got, residual_numpy(*args), atol=1e-12)


def test_residual_vanishes_at_the_lp_optimal_multipliers():
    rng = np.random.default_rng(10)
    checked = 0
    for label, contacts, wrench in stances.stance_suite(seed=99, count=80):
        for sense in (1, -1):
            status, tau, f = _tau_extreme(contacts, wrench, sense)
            if status != "optimal":
                continue
            strip = feasible_region(contacts, wrench)
            # A COM on that side of the strip: tau(com) = tau.
            a = np.array(strip.normal)
            com = a * (tau - wrench.torque) / math.hypot(*wrench.force) + rng.normal() * np.array(strip.direction)
            k = len(contacts)
            args = (np.array([c.point for c in contacts]).T, np.array([c.normal for c in contacts]).T,
                    np.array([c.mu for c in contacts]), com, f, [*wrench.force, wrench.torque])
            residual = np.array(equilibrium_residual_function(k)(*args)).ravel()
            assert np.max(np.abs(residual)) < 1e-8 * max(1.0, np.max(np.abs(f)))
            assert np.all(f >= -1e-9)
            checked += 1
    assert checked >= 50


def test_equilibrium_multipliers_hold_the_wrench_inside_and_none_outside():
    contacts, _ = example_3()
    wrench = Wrench((0.1, -1.0), 0.02)
    strip = feasible_region(contacts, wrench)
    lo, hi = strip.interval()
    a, d = np.array(strip.normal), np.array(strip.direction)
    fn = equilibrium_residual_function(2)
    for s in np.linspace(lo, hi, 7):
        com = a * s + 0.7 * d
        f = equilibrium_multipliers(contacts, com, wrench)
        assert f is not None and np.all(f >= -1e-9)
        residual = fn(np.array([c.point for c in contacts]).T, np.array([c.normal for c in contacts]).T,
                      [c.mu for c in contacts], com, f, [*wrench.force, wrench.torque])
        assert np.max(np.abs(np.array(residual))) < 1e-8
    assert equilibrium_multipliers(contacts, a * (hi + 0.01), wrench) is None


# --------------------------------------------------------------- bad input

GOOD = [Contact((0.0, 0.0), (0.0, 1.0), 0.5)]


@pytest.mark.parametrize("call, argument", [
    (lambda: feasible_region([]), "contacts"),
    (lambda: feasible_region(GOOD[0]), "contacts"),
    (lambda: feasible_region(None), "contacts"),
    (lambda: feasible_region([GOOD[0], (0, 0)]), r"contacts\[1\]"),
    (lambda: pairwise_region([]), "contacts"),
    (lambda: pairwise_region(["contact"]), r"contacts\[0\]"),
    (lambda: feasible_region(GOOD, (0.0, -1.0)), "wrench"),
    (lambda: pairwise_region(GOOD, "gravity"), "wrench"),
    (lambda: robust_region(GOOD, (0.0, 0.1)), "box"),
    (lambda: robust_region([], WrenchBox()), "contacts"),
    (lambda: feasible_region([Contact((0, 0), (0, 0), 0.5)]), "Contact.normal"),
    (lambda: feasible_region([Contact((0, 0), (math.nan, 1), 0.5)]), "Contact.normal"),
    (lambda: feasible_region([Contact((0, 0), (0, 1), -0.1)]), "Contact.mu"),
    (lambda: feasible_region([Contact((0, math.inf), (0, 1), 0.1)]), "Contact.point"),
    (lambda: feasible_region(GOOD, Wrench((math.nan, -1.0))), "Wrench.force"),
    (lambda: Strip(GOOD, 0.0, 1.0), "Strip.wrench"),
    (lambda: Strip(GRAVITY, math.nan, 1.0), "Strip.tau_min"),
    (lambda: feasible_region(GOOD).contains([[1, 2, 3]]), "points"),
    (lambda: feasible_region(GOOD).contains("here"), "points"),
    (lambda: feasible_region(GOOD).clip(1, 0, 0, 1), "clip box"),
    (lambda: feasible_region(GOOD).clip(0, math.nan, 0, 1), "xmax"),
    (lambda: RobustRegion([]), "strips"),
    (lambda: RobustRegion([GRAVITY]), r"strips\[0\]"),
    (lambda: equilibrium_residual_function(0), "k"),
    (lambda: equilibrium_residual_function(2.0), "k"),
    (lambda: equilibrium_multipliers(GOOD, (math.nan, 0.0)), "com"),
    (lambda: equilibrium_multipliers(GOOD, [[0.0, 0.0]]), "com"),
])
def test_bad_input_names_the_argument(call, argument):
    with pytest.raises(ModelInputError, match=argument):
        call()


def test_more_than_two_force_directions_are_refused():
    strips = [Strip(Wrench((p, -1.0)), -1.0, 1.0) for p in (-0.1, 0.0, 0.1)]
    with pytest.raises(ModelInputError, match="two force directions"):
        RobustRegion(strips)
