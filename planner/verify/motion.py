"""Verification of what a plan asks between its knots and at its touchdown instants (part of `climb verify`).

`planner.verify.knots` re-checks every knot; this module re-checks the motion the plan
file implies between them (`planner.plan.motion`: straight lines at one common parameter)
and the instants no knot holds:

=========================  ==========================================================  =====================
condition                  test (paper)                                                where
=========================  ==========================================================  =====================
touchdown_equilibrium      the COM in the robust region of the two legs that carried   touchdown instants
                           the swing: an LP per box vertex (Or & Rimon Thm. 1-2); the
                           arriving pad carries nothing yet
footprint_on_segment       each loaded footprint stays on its segment through the      swing knots and the
                           exact bounded-sliding excursion (`exact_excursion`), over   intervals between
                           the whole rotation range the interval admits                them
interval_base_clearance    the base's distance to the terrain minus base_clearance,    every interval
                           exact minimum along the straight motion (`path_clearance`)
interval_pad_clearance     the same for the swinging pad, required clearance linear    swing intervals
                           from 0 at a foothold to pad_clearance at an air knot
interval_leg_terrain       no leg (base to pad) meets the terrain at any instant,      every interval,
                           exactly (`leg_sweep`, continuous collision events)          every leg
interval_reach             |pad - base| >= reach[0] all along (closed-form closest     every interval,
                           approach, `min_distance_along`)                             every leg
=========================  ==========================================================  =====================

Why the knot checks of `planner.verify.knots` suffice for the rest. Along an interval the
loaded contacts are fixed (`planner.plan.motion`) and the COM is affine in the interval
parameter. The robust region is an intersection of strips (convex), the frictionless
multipliers are affine in the COM, and the Lemma 6.2 cone is convex, so each holds on the
whole interval when it holds at both ends: robust equilibrium (the interval into a liftoff
is three-legged, and the liftoff COM, in the two-leg region, is in the larger three-leg one;
the interval into a touchdown is two-legged and ends at the touchdown instant, checked here),
three-leg lambda (into a liftoff it falls linearly from >= lambda_margin to 0 at the liftoff
line), two-leg lambda and the sliding cone. The outer reach bound is convex in (base, pad).
The footprint excursion rotation ``theta_eq = atan(dx / (com_y - y_max))`` is monotone along
an interval (a ratio of affine functions whose denominator keeps its sign inside the cone),
so the rotations an interval admits lie in the hull of 0 and both ends' ``2 theta_eq``.
"""

import math

import numpy as np

from models import Contact, Wrench
from models.contact import check_contacts
from models.equilibrium import Strip, feasible_region, feasible_regions
from models.errors import ModelInputError
from models.motion_geometry import leg_sweeps, min_distance_along, path_clearances
from models.sliding import exact_excursion, travel_extent

from planner.plan.motion import intervals, knot_list, required_pad_clearance
from planner.verify.strong import check_strong

MOTION_CONDITIONS = ("touchdown_equilibrium", "footprint_on_segment", "interval_base_clearance",
                     "interval_pad_clearance", "interval_leg_terrain", "interval_reach")


def check_motion(plan, scenario, points, check, decisions=None, strips=None):
    """Record every motion condition of ``plan`` on ``check`` (a `planner.verify.knots` checker).

    ``points``: the foothold points recomputed from the terrain, by foothold index; ``decisions``: the plan's
    `planner.verify.strong.StrongDecisions` (None: decided here); ``strips``: `check_equilibrium`'s cache.
    """
    _check_touchdowns(plan, scenario, points, check, decisions, strips)
    _check_footprints(plan, scenario, points, check)
    motions = intervals(plan)
    for interval, exact in zip(motions, _exact_geometry(motions, scenario)):
        p, i = interval.start
        check.at(p, plan.phases[p].kind, i)
        _check_interval(interval, scenario, check, *exact)


def _pt(v):
    return "(" + ", ".join(f"{float(x):.6g}" for x in v) + ")"


def _span(interval):
    (p0, i0), (p1, i1) = interval.start, interval.end
    return f"between phase {p0} knot {i0} and phase {p1} knot {i1}"


def _exact_geometry(motions, scenario):
    """Per interval of ``motions``: (the base's `path_clearance`, the swinging pad's or None, the `leg_sweep` of
    every leg), each family computed for all intervals at once (`models.motion_geometry.path_clearances`,
    `leg_sweeps`)."""
    terrain, robot = scenario.terrain_model, scenario.robot
    bases = path_clearances(terrain, [(*interval.base, robot.base_clearance, robot.base_clearance)
                                      for interval in motions])
    swinging = [interval for interval in motions if interval.swinging is not None]
    pads = iter(path_clearances(terrain, [(interval.pads[0, interval.swinging], interval.pads[1, interval.swinging],
                                           *required_pad_clearance(interval, robot.pad_clearance))
                                          for interval in swinging]))
    legs = iter(leg_sweeps(terrain, [(*interval.base, interval.pads[0, leg], interval.pads[1, leg])
                                     for interval in motions for leg in range(interval.pads.shape[1])]))
    return [(base, None if interval.swinging is None else next(pads),
             [next(legs) for _ in range(interval.pads.shape[1])]) for interval, base in zip(motions, bases)]


def _check_interval(interval, scenario, check, worst, pad, sweeps):
    """The motion conditions of one interval, from its exact geometry (`_exact_geometry`)."""
    terrain, robot = scenario.terrain_model, scenario.robot
    base0, base1 = interval.base
    where = _span(interval)
    check.slack("interval_base_clearance", worst.slack, lambda: (
        f"{where}, at t = {worst.t:.3g}, the base is {worst.slack + robot.base_clearance:.4g} m from the terrain "
        f"(segment {worst.segment}), less than robot.base_clearance = {robot.base_clearance:g} m"))
    if interval.swinging is not None:
        leg = interval.swinging
        check.slack("interval_pad_clearance", pad.slack, lambda: (
            f"{where}, at t = {pad.t:.3g}, the swinging pad {leg} is {-pad.slack:.3g} m short of its required "
            f"clearance (robot.pad_clearance = {robot.pad_clearance:g} m, 0 at a foothold, linear in between) "
            f"near segment {pad.segment}"))
    for leg, sweep in enumerate(sweeps):
        depth = sweep.depth if sweep.crosses else -math.inf
        check.slack("interval_leg_terrain", -depth, lambda: (
            f"{where}, at t = {sweep.t:.3g}, leg {leg} (base to pad) passes {sweep.depth:.3g} m under the terrain"
            + ("" if sweep.vertex is None else f" at vertex {sweep.vertex} {_pt(terrain.vertices[sweep.vertex])}")))
        distance, t = min_distance_along(interval.pads[0, leg], interval.pads[1, leg], base0, base1)
        check.slack("interval_reach", distance - robot.reach[0], lambda: (
            f"{where}, at t = {t:.3g}, leg {leg}'s pad is {distance:.4g} m from the base, inside robot.reach[0] = "
            f"{robot.reach[0]:g} m"))


def _check_footprints(plan, scenario, points, check):
    """Footprints on their segments through the exact excursion, at swing knots and between them."""
    terrain, robot = scenario.terrain_model, scenario.robot
    legs = robot.legs
    current, swings = list(range(legs)), 0
    for p, phase in enumerate(plan.phases):
        if phase.kind != "swing":
            continue
        staying = [leg for leg in range(legs) if leg != phase.swing_leg]
        footholds = [current[leg] for leg in staying]
        contacts = check_contacts([Contact(tuple(points[f]), terrain.normal(plan.footholds[f]["segment"]),
                                           terrain.mu(plan.footholds[f]["segment"]), pad_curvature=robot.pad_curvature)
                                   for f in footholds])
        moments = [(p, i, knot) for i, knot in enumerate(phase.knots)]
        if p + 1 < len(plan.phases):
            moments.append((p + 1, 0, plan.phases[p + 1].knots[0]))     # the touchdown knot
        rotations = []
        for q, i, knot in moments:
            try:
                rotations.append(0.0 if knot.liftoff else exact_excursion(contacts, knot.com).theta_far)
            except ModelInputError as error:
                check.at(q, plan.phases[q].kind, i)
                check.fail("footprint_on_segment", None, f"no bounded-sliding excursion here: {error}")
                rotations.append(None)
        for (q, i, _), first, second in zip(moments[1:], rotations, rotations[1:]):
            if first is None or second is None:
                continue
            check.at(q, plan.phases[q].kind, i)
            lo, hi = min(0.0, first, second), max(0.0, first, second)
            try:
                extents = travel_extent(contacts, lo, hi)
            except ModelInputError as error:     # e.g. a rotation range of pi or more: no bounded sliding at all
                check.fail("footprint_on_segment", None, f"cannot bound the footprints' excursion up to here: {error}")
                continue
            for f, leg, (low, high) in zip(footholds, staying, extents):
                s, length = plan.footholds[f]["s"], terrain.length(plan.footholds[f]["segment"])
                room = min(s + low, length - (s + high))
                check.slack("footprint_on_segment", room, lambda: (
                    f"leg {leg}'s footprint (foothold {f} at s = {s:.4g} m) rolls to s in [{s + low:.4g}, "
                    f"{s + high:.4g}] m during the bounded-sliding excursion up to here, off its {length:.4g} m "
                    f"segment {plan.footholds[f]['segment']} (Lemmas 6.1-6.2 need it on the segment)"))
        current[phase.swing_leg] = legs + swings
        swings += 1


def _swing_contacts(plan, scenario, points):
    """``{touchdown (phase, knot): contacts of the legs that carried the swing}`` rebuilt from the terrain."""
    terrain, robot = scenario.terrain_model, scenario.robot
    legs = robot.legs
    current = list(range(legs))
    segments = [foothold["segment"] for foothold in plan.footholds]
    out, swings = {}, 0
    for p, phase in enumerate(plan.phases):
        if phase.kind != "swing":
            continue
        contacts = check_contacts([Contact(tuple(points[current[leg]]), terrain.normal(segments[current[leg]]),
                                           terrain.mu(segments[current[leg]]), pad_curvature=robot.pad_curvature)
                                   for leg in range(legs) if leg != phase.swing_leg])
        out[(p + 1, 0)] = contacts
        current[phase.swing_leg] = legs + swings
        swings += 1
    return out


def _check_touchdowns(plan, scenario, points, check, decisions=None, strips=None):
    vertices = scenario.disturbance.vertices()
    carried = _swing_contacts(plan, scenario, points)
    for p, i, knot, _ in knot_list(plan):
        if not knot.touchdown or (p, i) not in carried:
            continue
        check.at(p, plan.phases[p].kind, i)
        check_equilibrium(carried[(p, i)], vertices, np.array(knot.com, dtype=float), check, "touchdown_equilibrium",
                          "the two legs that carried the swing, at the touchdown instant (the arriving pad "
                          "carries nothing yet)", strips)
        check_strong(carried[(p, i)], knot, scenario, check,
                     "the two legs that carried the swing, at the touchdown instant", decisions)


def equilibrium_ranges(contact_sets, vertices):
    """`check_equilibrium`'s cache filled for ``contact_sets``: ``{(contacts, force): (tau_min, tau_max)}``, the
    LPs (4) of every set at every horizontal force of the box solved together (`models.equilibrium.feasible_regions`);
    empty when a set cannot be evaluated (each knot then solves its own)."""
    keys = list(dict.fromkeys((tuple(contacts), vertex.force) for contacts in contact_sets for vertex in vertices))
    try:
        regions = feasible_regions([(contacts, Wrench(force, 0.0)) for contacts, force in keys])
    except ModelInputError:
        return {}
    return {key: (region.tau_min, region.tau_max) for key, region in zip(keys, regions)}


def check_equilibrium(contacts, vertices, com, check, condition, who, strips=None):
    """The COM in the equilibrium strip of ``contacts`` for every box vertex: an LP pair per vertex (Or & Rimon
    Thm. 1-2); ``strips`` caches their torque ranges by (contacts, horizontal force) across knots: the LPs (4) do
    not involve the torque, so the vertices of one p share them (Theorem 2, as `models.equilibrium.robust_region`)."""
    strips = {} if strips is None else strips
    for vertex in vertices:
        key = (tuple(contacts), vertex.force)
        if key not in strips:
            region = feasible_region(contacts, Wrench(vertex.force, 0.0))
            strips[key] = (region.tau_min, region.tau_max)
        strip = Strip(vertex, *strips[key])
        p, q = vertex.force[0], vertex.torque
        if strip.is_empty:
            check.fail(condition, None, f"box vertex p = {p:g}, q = {q:g}: {who} cannot hold this wrench anywhere "
                                        f"(empty strip, Or & Rimon Thm. 1)")
            continue
        margin = strip.margin(com)
        check.slack(condition, margin, lambda: (
            f"COM {_pt(com)} is {-margin:.3g} m outside the equilibrium strip of box vertex p = {p:g}, q = {q:g} "
            f"of {who} (Or & Rimon Thm. 1 LP)"))
