"""Verification of a timed plan's trajectory (part of `climb verify`): the samples, the inertial budget, the limits.

Nothing stored is trusted: not the durations, not the samples' inertial (p, q). Velocities and
accelerations are recomputed from the samples' times and positions by finite differences (three-point
formulas on the possibly uneven grid), and the effective wrench of every sample from them
(`models.inertial.homogeneous_coordinates`).

=================  ==============================================================  =====================
condition          test                                                            where
=================  ==============================================================  =====================
timing_samples     times increase from 0; every sample lies on the straight        every sample
                   motion of its interval (`planner.plan.motion`), the intervals in
                   plan order, each starting at its knot, the last sample at the
                   last knot; its COM, loaded legs and phase are the interval's;
                   the durations and total match the sample times
inertial_budget    gravity plus the inertial wrench of the masses plus every       every sample between
                   vertex of the external box, in homogeneous coordinates, lies    the first and the last
                   in the box (Or & Rimon Sec. III-A)
timing_limits      base and swinging-pad speeds and accelerations within           every sample between
                   ``[timing]``'s limits                                           the first and the last
=================  ==============================================================  =====================

Why the samples suffice for the conditions of the whole motion: each sample is checked to lie on its
interval's straight motion, every point of which `planner.verify.motion` and the knot checks already
verify exactly; the samples are where the robot is at their times.

Resolution. A central difference of a minimum-jerk motion is exact up to h^2 x'''' / 12, which at
the profile's acceleration peaks points inwards (the difference is slightly smaller than the true
peak, with the 8 or more steps of every interval), so a plan timed at its minimum is not rejected; a
plan played faster by a factor k has k^2 the accelerations and leaves the box by far.

The stated profile. The samples must also follow ``timing.profile``: each sample's path parameter
along its interval is the profile's at its time, to `PROFILE_TOL`; the inertial (p, q) a sample
stores must then equal the one of the profile's exact accelerations at that time (to 1e-6).
"""

import math

import numpy as np

from models import Contact, WrenchBox
from models.contact import check_contacts
from models.errors import ModelInputError
from models.inertial import homogeneous_coordinates
from models.sliding import theta_max_from_tolerance, tilted_cone_margins, tilted_excursion

from planner.inputs.scenario import budget_inside
from planner.plan.motion import intervals
from planner.plan.timing import profile
from planner.plan.timing.durations import displacement, external_vertices, masses_of, moves
from planner.plan.timing.optimal import FLY_THROUGH, STOP_AND_GO
from planner.plan.timing.summary import motion_summary
from planner.verify.flythrough import check_flythrough, sample_times_increase

TIMING_CONDITIONS = ("timing_samples", "blend_geometry", "inertial_budget", "timing_limits", "dynamic_sliding")
ON_MOTION = 1e-6      # [m] a sample this far from its interval's straight motion is off it
PROFILE_TOL = 1e-6    # [-] a sample's path parameter against the profile's at its time
TIME_TOL = 1e-9       # [s] (relative past 1 s) a knot's sample time against the sum of the durations before it


def with_planned_budget(plan, scenario, check):
    """``scenario`` with the inertial budget ``plan`` was tilted and timed for (``timing.inertial_budget``: a solve
    attempt that keeps part of the budget for outside pushes, `planner.strategy.attempt_order`), once it is found
    inside the scenario's own (the box minus its external part); else, or for a plan that took all of it, the
    scenario as it is, so that every check below holds the plan to the file's budget."""
    stored = (plan.timing or {}).get("inertial_budget")
    if stored is None:
        return scenario
    available = scenario.available_budget
    if not budget_inside(stored["p"], stored["q"], available):     # checked before a WrenchBox: lo > hi is a violation
        check.fail("inertial_budget", None, (
            f"the plan's inertial budget (timing.inertial_budget) p {list(stored['p'])}, q {list(stored['q'])} must "
            f"hold 0 and lie inside its scenario's, disturbance.p/q minus disturbance.external_p/q: p "
            f"{list(available.p)}, q {list(available.q)}"))
        return scenario
    return scenario.with_motion_budget(WrenchBox(p=tuple(stored["p"]), q=tuple(stored["q"])))


def check_timing(plan, scenario, check):
    """Record the `TIMING_CONDITIONS` of ``plan``'s trajectory on ``check``; untimed plans have none.

    Each condition is recorded once per phase, at its worst sample there.
    """
    if plan.trajectory is None:
        return
    samples = plan.trajectory["samples"]
    masses = masses_of(scenario.robot)
    if plan.timing["profile"] == FLY_THROUGH:
        exact = check_flythrough(plan, scenario, samples, check)
        if exact is None:
            return
        velocity, acceleration = exact
        rows = np.arange(len(samples))
    else:
        times, positions = samples.t, samples.positions
        walk = _check_samples(plan, samples, times, positions, masses, check)
        if walk is None:
            return
        exact = _profile_accelerations(plan, times, walk, check)
        velocity, acceleration = (d[1:-1] for d in _differences(times, positions))
        rows = np.arange(1, len(samples) - 1)
    _check_wrench(plan, scenario, samples, rows, velocity, acceleration,
                  None if exact is None else exact[1][rows], check)
    if exact is not None:
        _check_summary(plan, scenario, samples, *exact, check)


def _check_summary(plan, scenario, samples, velocity, acceleration, check):
    """The stored peaks and reserve (`planner.plan.timing.summary`) against their recomputation from the exact motion
    (plans timed before they were stored have none)."""
    if plan.timing.get("peaks") is None:
        return
    check.at(None, None, None)
    recomputed = motion_summary(scenario, samples.t, samples.positions, velocity, acceleration)
    for name in ("peaks", "reserve"):
        stored = plan.timing.get(name) or {}
        for key, value in recomputed[name].items():
            error = abs(stored.get(key, math.inf) - value) / max(1.0, abs(value))
            check.match("timing_samples", error, lambda name=name, key=key, value=value: (
                f"timing.{name}.{key} = {stored.get(key)} is not the {value:.6g} recomputed from the samples"))


def _check_wrench(plan, scenario, samples, rows, velocity, acceleration, exact, check):
    """The inertial budget, the stored inertial (p, q), the limits and the dynamic sliding at the samples ``rows``
    (their bodies' ``velocity`` and ``acceleration``; ``exact``: the profile's accelerations, when known)."""
    masses = masses_of(scenario.robot)
    inner, at, phases = samples.positions[rows], samples.t[rows], samples.phase[rows]
    box, gravity = scenario.disturbance, scenario.gravity
    budget, external = np.full(len(at), np.inf), np.zeros((len(at), 2))
    try:     # the profile's accelerations, then the samples' (a failed iterate's can outrun gravity too)
        recomputed = None if exact is None else np.column_stack(
            homogeneous_coordinates(masses, inner, exact, gravity))
        for vertex in external_vertices(scenario):
            p, q = homogeneous_coordinates(masses, inner, acceleration, gravity, vertex)
            slack = np.min([p - box.p[0], box.p[1] - p, q - box.q[0], box.q[1] - q], axis=0)
            worse = slack < budget
            budget[worse], external[worse] = slack[worse], vertex
        inertial = np.column_stack(homogeneous_coordinates(masses, inner, acceleration, gravity))
    except ValueError as error:
        check.at(None, None, None)
        check.fail("inertial_budget", None, str(error))
        return
    margins, owners, stances = dynamic_sliding(plan, scenario, samples, rows, inertial)
    stored = samples.inertial[rows]
    limits = _limit_slacks(scenario.timing, velocity, acceleration)
    for phase, mine in _by_phase(phases):
        check.at(phase, plan.phases[phase].kind, None)
        i = mine[np.argmin(budget[mine])]
        p, q = homogeneous_coordinates(masses, inner[i], acceleration[i], gravity, tuple(external[i]))
        check.slack("inertial_budget", budget[i], lambda i=i, p=p, q=q: (
            f"t = {at[i]:.4g} s: gravity plus the inertial wrench (recomputed from the samples) plus the external "
            f"({external[i][0]:g}, {external[i][1]:g}) is (p, q) = ({p:.4g}, {q:.4g} m), outside the box p "
            f"[{box.p[0]:g}, {box.p[1]:g}], q [{box.q[0]:g}, {box.q[1]:g}] m: the plan moves faster here than its "
            f"inertial budget allows"))
        if recomputed is not None:
            error = np.abs(stored[mine] - recomputed[mine]).max(axis=1)
            i = mine[np.argmax(error)]
            check.match("timing_samples", float(error.max()), lambda i=i: (
                f"t = {at[i]:.4g} s: the stored inertial (p, q) = ({stored[i][0]:.4g}, {stored[i][1]:.4g}) is not "
                f"the ({recomputed[i][0]:.4g}, {recomputed[i][1]:.4g}) of the profile at that time"))
        for key, (slack, values, limit, unit) in limits.items():
            i = mine[np.argmin(slack[mine])]
            check.slack("timing_limits", slack[i], lambda i=i, key=key, values=values, limit=limit, unit=unit: (
                f"t = {at[i]:.4g} s: {values[i]:.4g} {unit} (recomputed from the samples) is above "
                f"timing.{key} = {limit:g} {unit}"))
        swinging = mine[np.isfinite(margins[mine])]
        if len(swinging):
            i = swinging[np.argmin(margins[swinging])]
            check.slack("dynamic_sliding", margins[i], lambda i=i: _dynamic_sliding_detail(
                stances[owners[i]], samples.com[rows[i]], inertial[i], margins[i], at[i]))


def dynamic_sliding(plan, scenario, samples, rows, inertial):
    """``(margins, owners, stances)``: per sample of ``rows`` on two loaded legs, the first-order slack [m] of Lemma
    6.2's cone tilted by its inertial wrench ``inertial`` (p, q) (`models.sliding.tilted_cone_margins`, the shift
    measured from the swing's liftoff COM; NaN elsewhere: three loaded legs, no swing), the swing phase it belongs
    to (-1 elsewhere), and the `_swing_stances`."""
    margins, owners = np.full(len(rows), np.nan), np.full(len(rows), -1)
    stances = _swing_stances(plan, scenario)
    rows = np.asarray(rows)
    phases = samples.phase[rows]
    swinging = np.array([phase.kind == "swing" for phase in plan.phases], dtype=bool)[phases]
    two = samples.loaded[rows].sum(axis=1) == 2
    owner = np.where(swinging, phases, phases - 1)        # a touchdown's stance sample belongs to the swing before
    for phase, (_, contacts, com0, theta_max) in stances.items():
        mine = np.flatnonzero(two & (owner == phase))
        if len(mine) and math.isfinite(theta_max):
            margins[mine] = tilted_cone_margins(contacts, com0, samples.com[rows[mine]], inertial[mine, 0],
                                                inertial[mine, 1], theta_max)
            owners[mine] = phase
    return margins, owners, stances


def _dynamic_sliding_detail(stance, com, wrench, margin, t):
    """The words of a dynamic_sliding violation at time ``t``: the swing, the wrench, how far outside the cone, and
    the exact swing from rest under that wrench (`models.sliding.tilted_excursion`)."""
    leg, contacts, com0, theta_max = stance
    p, q = wrench
    try:
        far = f"the exact swing from rest reaches {tilted_excursion(contacts, com, p, q, line_x=com0[0]).theta_far:.4g} rad"
    except ModelInputError as error:
        far = f"the stance is not stable under that wrench: {error}"
    return (f"swing of leg {leg}, t = {t:.4g} s: the inertial wrench (p, q) = ({p:.4g}, {q:.4g} m) tilts the "
            f"two-leg stance {-margin:.3g} m outside Lemma 6.2's cone ({far}, theta_max = {theta_max:.4g} rad)")


def _swing_stances(plan, scenario):
    """``{swing phase: (leg, two-leg contacts, liftoff COM, theta_max)}`` of the plan's swings (liftoff knots)."""
    curvature = scenario.robot.pad_curvature
    out = {}
    for p, phase in enumerate(plan.phases):
        if phase.kind != "swing":
            continue
        liftoff = phase.knots[0]
        contacts = check_contacts([Contact(c.point, c.normal, c.mu, curvature) for c in liftoff.contacts
                                   if c.leg != phase.swing_leg])
        try:
            theta_max = theta_max_from_tolerance(contacts, liftoff.com, scenario.stability.sliding_tolerance)
        except ModelInputError:
            continue                     # the knot checks report a stance with no cone
        out[p] = (phase.swing_leg, contacts, liftoff.com, theta_max)
    return out


def _by_phase(phases):
    """``(phase, indices of its samples in increasing order)`` for every phase of ``phases``, in increasing order."""
    order = np.argsort(phases, kind="stable")
    values, starts = np.unique(phases[order], return_index=True)
    return [(int(value), order[start:end]) for value, start, end in zip(values, starts, [*starts[1:], len(order)])]


def _check_samples(plan, samples, times, positions, masses, check):
    """The samples follow the plan's motion (module docstring): ``(moving intervals, interval index and path
    parameter per sample, start time of every moving interval and the end)``, or None when the rest cannot be
    checked."""
    check.at(None, None, None)
    if not sample_times_increase(times, check):
        return None
    moving = [m for m in intervals(plan) if moves(m)]   # the planner's rule: the others take no time, no sample
    if not moving:
        check.fail("timing_samples", None, "the plan has no motion to time")
        return None
    starts = _interval_starts(plan, times)
    if starts is None or len(starts) != len(moving):
        check.fail("timing_samples", None, f"the sample times do not start a sample at every knot the stored "
                                           f"durations give ({len(moving)} moving intervals)")
        return None
    if np.abs(positions[-1] - _end(moving[-1])).max() > ON_MOTION:
        check.fail("timing_samples", None, f"the last sample (t = {times[-1]:.6g} s) is not at the last knot")
        return None
    bounds = list(starts) + [len(samples)]
    which, along, ok = np.zeros(len(samples), dtype=int), np.zeros(len(samples)), True
    for j, interval in enumerate(moving):
        block = slice(bounds[j], bounds[j + 1])
        s, off = _on(interval, positions[block])
        off[0] = max(off[0], float(np.abs(positions[bounds[j]] - displacement(interval)[0]).max()))   # at its knot
        bad = np.flatnonzero((off > ON_MOTION) | (s < -ON_MOTION) | (s > 1 + ON_MOTION))
        if len(bad):
            i = bounds[j] + int(bad[0])
            check.fail("timing_samples", float(off[bad[0]]), (
                f"sample {i} at t = {times[i]:.6g} s is not on the plan's motion: {off[bad[0]]:.3g} m off the "
                f"straight motion from phase {interval.start[0]} knot {interval.start[1]} at path parameter "
                f"{s[bad[0]]:.6g}"))
            return None
        which[block], along[block] = j, s
        loaded, phase = np.isin(np.arange(samples.loaded.shape[1]), interval.loaded), interval.end[0]
        wrong = np.flatnonzero((samples.loaded[block] != loaded).any(axis=1) | (samples.phase[block] != phase))
        if len(wrong):
            i = bounds[j] + int(wrong[0])
            check.fail("timing_samples", None, (
                f"sample {i} at t = {times[i]:.6g} s: loaded legs {np.flatnonzero(samples.loaded[i]).tolist()} in "
                f"phase {samples.phase[i]}, but its interval loads {list(interval.loaded)} and ends in phase {phase}"))
            ok = False
    com = np.einsum("j,njk->nk", masses, positions) / masses.sum()
    error = np.abs(samples.com - com).max(axis=1)
    i = int(np.argmax(error))
    check.match("timing_samples", float(error[i]), lambda: (
        f"sample {i} at t = {times[i]:.6g} s: the stored COM {tuple(samples.com[i].tolist())} is not the "
        f"recomputed {tuple(com[i].tolist())}"))
    knot_times = [float(times[b]) for b in starts]
    knot_times.append(times[-1])
    stored = [d["duration"] for d in plan.timing["intervals"] if d["duration"] > 0]
    measured = np.diff(knot_times)
    residual = (math.inf if len(stored) != len(measured)
                else float(np.abs(np.array(stored) - measured).max(initial=0.0)))
    residual = max(residual, abs(plan.timing["total"] - times[-1]))
    check.match("timing_samples", residual, lambda: (
        f"the stored durations {len(stored)} intervals, total {plan.timing['total']:.6g} s do not match the sample "
        f"times ({len(measured)} moving intervals, last sample at {times[-1]:.6g} s)"))
    return (moving, which, along, np.array(knot_times)) if ok else None


def _profile_accelerations(plan, times, walk, check):
    """``(velocities, accelerations)`` (samples, bodies, 2) of the stated profile at the samples' times, once the
    samples are checked to follow it (their path parameters are the profile's at their times); None when they do
    not."""
    moving, which, along, knot_times = walk
    if plan.timing["profile"] not in (STOP_AND_GO, profile.PROFILE):    # climb.plan/2 and /3 name the profile
        check.fail("timing_samples", None, f"the profile {plan.timing['profile']!r} is not one of "
                                           f"{FLY_THROUGH!r}, {STOP_AND_GO!r}")
        return None
    durations = np.diff(knot_times)[which]
    tau = np.clip((times - knot_times[which]) / durations, 0.0, 1.0)
    tau[-1] = 1.0                                # the last sample closes the last interval
    error = np.abs(along - profile.position(tau))
    i = int(np.argmax(error))
    check.match("timing_samples", float(error[i]), lambda: (
        f"sample {i} at t = {times[i]:.6g} s is at path parameter {along[i]:.6g} of its interval, but the profile "
        f"puts it at {float(profile.position(tau[i])):.6g}"), limit=PROFILE_TOL)
    if error[i] > PROFILE_TOL:
        return None
    deltas = np.array([displacement(m)[1] for m in moving])[which]
    return ((profile.speed(tau) / durations)[:, None, None] * deltas,
            (profile.acceleration(tau) / durations ** 2)[:, None, None] * deltas)


def _on(interval, positions):
    """(path parameters s, distances [m]) of ``positions`` (samples, bodies, 2) from ``interval``'s straight motion."""
    start, delta = displacement(interval)
    s = np.einsum("nbk,bk->n", positions - start, delta) / np.sum(delta * delta)
    off = np.abs(positions - start - np.clip(s, 0.0, 1.0)[:, None, None] * delta).max(axis=(1, 2))
    return s, off


def _interval_starts(plan, times):
    """The index of the sample at the start of every moving interval: where the sample time is the sum of the
    stored durations before it (the samples must then be at that knot: checked by the caller), or None."""
    t0, starts = 0.0, []
    for interval in plan.timing["intervals"]:
        if interval["duration"] > 0:
            i = _nearest(times, t0)
            if abs(times[i] - t0) > TIME_TOL * max(1.0, t0):
                return None
            starts.append(i)
            t0 += interval["duration"]
    return starts


def _nearest(times, t):
    """The index of the sample time nearest ``t`` (the first of two as near) in the increasing ``times``."""
    i = int(np.searchsorted(times, t))
    if i == len(times) or (i > 0 and t - times[i - 1] <= times[i] - t):
        return i - 1
    return i


def _end(interval):
    start, delta = displacement(interval)
    return start + delta


def _differences(times, positions):
    """(velocity, acceleration) per sample and body, three-point differences on the uneven grid (0 at the ends)."""
    velocity, acceleration = np.zeros_like(positions), np.zeros_like(positions)
    h1 = (times[1:-1] - times[:-2])[:, None, None]
    h2 = (times[2:] - times[1:-1])[:, None, None]
    back = (positions[1:-1] - positions[:-2]) / h1
    ahead = (positions[2:] - positions[1:-1]) / h2
    velocity[1:-1] = (h2 * back + h1 * ahead) / (h1 + h2)
    acceleration[1:-1] = 2.0 * (ahead - back) / (h1 + h2)
    return velocity, acceleration


def _limit_slacks(timing, velocity, acceleration):
    """``{timing key: (slack per sample, value per sample, limit, unit)}`` of the finite ``[timing]`` limits."""
    speed, accel = np.hypot(velocity[..., 0], velocity[..., 1]), np.hypot(acceleration[..., 0], acceleration[..., 1])
    values = {"max_base_speed": (speed[:, 0], "m/s"), "max_base_acceleration": (accel[:, 0], "m/s^2"),
              "max_pad_speed": (speed[:, 1:].max(axis=1), "m/s"),
              "max_pad_acceleration": (accel[:, 1:].max(axis=1), "m/s^2")}
    out = {}
    for key, (value, unit) in values.items():
        limit = getattr(timing, key)
        if math.isfinite(limit):
            out[key] = (limit - value, value, limit, unit)
    return out
