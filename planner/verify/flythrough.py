"""Verification of a fly-through trajectory (part of `climb verify`): the path, its blends and the time law.

Nothing stored is trusted. From the plan's knots and its stored blend fractions the path is rebuilt
(`planner.plan.timing.path`: the runs between the knots where the robot must rest, straight between knots and blended
at the corners); every sample must lie on it at its stored path parameter ``s``, and the samples' ``s``, ``s_dot``
and ``s_ddot`` must follow one another with a constant path acceleration from each sample to the next (how the
time law is built: `planner.plan.timing.optimal`). The exact accelerations of the bodies at every sample are then
``X'(s) s_ddot + X''(s) s_dot^2``; `planner.verify.timing` checks the inertial budget, the limits and the
dynamic sliding with them.

===============  ===============================================================  ===========================
condition        test                                                              where
===============  ===============================================================  ===========================
timing_samples   times increase from 0; s increases through every moving interval  every sample
                 (the plan's knot index, fractional between knots); the positions,
                 the COM, the loaded legs and the phase are the path's at s; from
                 one sample to the next ``s`` and ``s_dot`` follow ``s_ddot``; the
                 durations are the times at which s passes the knots; the robot
                 rests (``s_dot = 0``) at the first and last knot, at liftoff and
                 at touchdown
blend_geometry   every blend fraction in [0, BLEND]; 0 at the knots where the      every knot
                 robot rests; every blended corner passes the exact geometry of
                 `planner.plan.timing.blends.blend_failures` (terrain clearances,
                 legs, reach)
===============  ===============================================================  ===========================
"""

import numpy as np

from planner.plan.motion import intervals
from planner.plan.timing.blends import BLEND, blend_failures
from planner.plan.timing.durations import masses_of
from planner.plan.timing.path import moving_index, moving_parameter, runs

ON_PATH = 1e-6       # [m] a sample this far from the path at its s is off it
LAW_TOL = 1e-7       # [-] relative: s and s_dot from one sample to the next against a constant path acceleration
REST = 1e-9          # [1/s] a path speed this small is at rest


def check_flythrough(plan, scenario, samples, check):
    """Record this module's conditions on ``check``; ``(velocity, acceleration)`` (n, bodies, 2) of the bodies at
    every sample, exact, or None when the samples cannot be trusted for the conditions of the motion."""
    check.at(None, None, None)
    if samples.s is None:
        check.fail("timing_samples", None, "the samples carry no path parameter s")
        return None
    motions = intervals(plan)
    blended = _check_blends(plan, scenario, motions, check)
    if blended is None:
        return None
    index = moving_index(motions)
    if not _law(samples, index, check):
        return None
    return _on_path(plan, samples, blended, index, motions, check)


def _check_blends(plan, scenario, motions, check):
    """The runs of the plan with its stored blends, each checked; None when the fractions do not fit the plan."""
    stored = np.asarray(plan.timing.get("blends") or [], dtype=float)
    if len(stored) != len(motions) + 1:
        check.fail("blend_geometry", None, f"{len(stored)} blend fractions, the plan has {len(motions) + 1} knots")
        return None
    out = []
    for run in runs(motions):
        fractions = stored[run.plan_knots()]
        rests = [0, run.length]
        bad = [k for k in range(run.length + 1) if not 0.0 <= fractions[k] <= BLEND or (k in rests and fractions[k])]
        if bad:
            k = run.plan_knots()[bad[0]]
            check.fail("blend_geometry", float(fractions[bad[0]]), (
                f"knot {k} (plan order): blend fraction {fractions[bad[0]]:g} must be in [0, {BLEND:g}], and 0 where "
                f"the robot rests"))
            return None
        out.append(type(run)(intervals=run.intervals, starts=run.starts, knots=run.knots, blends=fractions))
    failing = blend_failures(out, scenario, {(r, k): run.blends[k] for r, run in enumerate(out)
                                             for k in range(1, run.length) if run.blends[k] > 0})
    for r, run in enumerate(out):
        for k in range(1, run.length):
            if run.blends[k] > 0:
                failures = failing[(r, k)]
                if failures:
                    check.fail("blend_geometry", None, f"knot {run.plan_knots()[k]} (plan order), blend fraction "
                                                       f"{run.blends[k]:g}: {failures[0]}")
                else:
                    check.match("blend_geometry", 0.0, lambda: "")
    return out


def sample_times_increase(t, check):
    """Whether the sample times ``t`` start at 0 and increase (else a ``timing_samples`` violation naming the first
    that does not)."""
    steps = np.diff(t)
    if t[0] == 0.0 and np.all(steps > 0):
        return True
    bad = 0 if t[0] != 0.0 else int(np.argmax(steps <= 0)) + 1
    check.fail("timing_samples", None, f"sample {bad} at t = {t[bad]:.6g} s: sample times must start at 0 and "
                                       f"increase")
    return False


def _law(samples, index, check):
    """Times increase from 0, s from 0 to the last knot, and every step follows a constant path acceleration."""
    t, s = samples.t, samples.s
    if not sample_times_increase(t, check):
        return False
    if s[0] != 0.0 or s[-1] != len(index) - 1 or np.any(np.diff(s) < 0):
        check.fail("timing_samples", None, f"the path parameter must run from 0 to {len(index) - 1} (the last knot) "
                                           f"without going back; it runs from {s[0]:.6g} to {s[-1]:.6g}")
        return False
    c = moving_parameter(index, s)
    v, a = samples.s_dot, samples.s_ddot
    steps = np.diff(t)
    predicted = c[:-1] + v[:-1] * steps + 0.5 * a[:-1] * steps ** 2
    scale = np.maximum(1.0, np.abs(c[1:]))
    error = np.abs(predicted - c[1:]) / scale
    speed = np.abs(v[:-1] + a[:-1] * steps - v[1:]) / np.maximum(1.0, np.abs(v[1:]))
    worst = int(np.argmax(np.maximum(error, speed)))
    check.match("timing_samples", float(max(error[worst], speed[worst])), lambda: (
        f"samples {worst} and {worst + 1} (t = {t[worst]:.6g} s): s and s_dot do not follow the stored path "
        f"acceleration {a[worst]:.6g} /s^2 between them"), limit=LAW_TOL)
    return max(error[worst], speed[worst]) <= LAW_TOL


def _on_path(plan, samples, runs_, index, motions, check):
    """Positions, COM, loaded legs and phase at every sample against the path at its s; rests; durations."""
    n = len(samples)
    positions = samples.positions
    velocity, acceleration = np.zeros_like(positions), np.zeros_like(positions)
    filled = np.zeros(n, dtype=bool)
    for r, run in enumerate(runs_):       # a rest knot between two runs is the later one's first sample
        lo, hi = float(run.starts[0]), float(run.starts[-1] + 1)
        last = r == len(runs_) - 1
        mine = np.flatnonzero((samples.s >= lo) & ((samples.s <= hi) if last else (samples.s < hi)) & ~filled)
        local = np.interp(samples.s[mine], np.append(run.starts, run.starts[-1] + 1.0),
                          np.arange(run.length + 1.0))
        points, first, second = run.evaluate(local, side=1)
        off = np.abs(points - positions[mine]).max(axis=(1, 2))
        if len(off) and off.max() > ON_PATH:
            i = mine[int(np.argmax(off))]
            check.fail("timing_samples", float(off.max()), f"sample {i} at t = {samples.t[i]:.6g} s is "
                                                           f"{off.max():.3g} m off the path at s = {samples.s[i]:.6g}")
            return None
        v, a = samples.s_dot[mine], samples.s_ddot[mine]
        velocity[mine] = first * v[:, None, None]
        acceleration[mine] = first * a[:, None, None] + second * (v ** 2)[:, None, None]
        interval = np.minimum(np.floor(local).astype(int), run.length - 1)
        loaded = np.array([np.isin(np.arange(positions.shape[1] - 1), i.loaded) for i in run.intervals])[interval]
        phase = np.array([i.end[0] for i in run.intervals])[interval]
        wrong = np.flatnonzero((loaded != samples.loaded[mine]).any(axis=1) | (phase != samples.phase[mine]))
        if len(wrong):
            i = mine[wrong[0]]
            check.fail("timing_samples", None, f"sample {i} at t = {samples.t[i]:.6g} s: loaded legs "
                                               f"{np.flatnonzero(samples.loaded[i]).tolist()} in phase "
                                               f"{samples.phase[i]}, but the path there loads "
                                               f"{np.flatnonzero(loaded[wrong[0]]).tolist()} and ends in phase "
                                               f"{phase[wrong[0]]}")
            return None
        filled[mine] = True
    masses = masses_of(plan_robot(plan))
    com = np.einsum("j,njk->nk", masses, positions) / masses.sum()
    error = np.abs(samples.com - com).max(axis=1)
    i = int(np.argmax(error))
    check.match("timing_samples", float(error[i]), lambda: (
        f"sample {i} at t = {samples.t[i]:.6g} s: the stored COM is not the recomputed {tuple(com[i].tolist())}"))
    _rests_and_durations(plan, samples, motions, index, check)
    return velocity, acceleration


def plan_robot(plan):
    """The robot of the plan's embedded scenario, as `masses_of` reads it (masses and legs only)."""
    robot = plan.scenario["robot"]
    return type("Robot", (), {"base_mass": robot["base_mass"], "pad_mass": robot["pad_mass"],
                              "legs": robot["legs"]})


def _rests_and_durations(plan, samples, motions, index, check):
    """At rest where the model needs it, and every stored duration the time s takes through its interval."""
    knots = [0] + [k + 1 for k, m in enumerate(motions) if m.rests[1]] + [k for k, m in enumerate(motions)
                                                                         if m.rests[0]] + [len(motions)]
    for k in sorted(set(knots)):
        at = np.flatnonzero(np.abs(samples.s - k) <= 1e-12)
        moving = at[np.abs(samples.s_dot[at]) > REST]
        if not len(at) or len(moving):
            where = "no sample" if not len(at) else f"s_dot = {samples.s_dot[moving[0]]:.3g} /s"
            check.fail("timing_samples", None, f"knot {k} (plan order), where the robot must rest: {where}")
    t_at = np.interp(np.arange(len(motions) + 1.0), samples.s, samples.t)
    stored = np.array([d["duration"] for d in plan.timing["intervals"]], dtype=float)
    residual = float(np.abs(np.diff(t_at) - stored).max(initial=0.0))
    residual = max(residual, abs(plan.timing["total"] - samples.t[-1]))
    check.match("timing_samples", residual, lambda: (
        f"the stored durations (total {plan.timing['total']:.6g} s) are not the times the samples take between the "
        f"knots (last sample at {samples.t[-1]:.6g} s)"))
