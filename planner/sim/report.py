"""What a `planner.sim.simulation.Simulation` reports: per phase, per swing and in total; as text, JSON and CSV.

Every number comes from the measured series (`planner.sim.measure.Measures`) up to the end of the evaluation
(the first fall, `planner.sim.verdict`), except the plan's own prediction of the rotation during each swing
(``predicted_rotation``: twice the largest |delta theta| of eq. 25 over the swing's knots, the excursion of
the frictionless stance of Lemma 6.2; ``predicted_travel``: the footprints' travel at its far end), which is
there to be compared with, never judged by.

Units: m, rad, N (N m for the hips and ankles), s of simulated time (plan time = simulated time x speed).
Null where a quantity does not apply (a pad that never rests in a phase, the rotation outside swings).
"""

import csv
import io
import math

import numpy as np

from planner.sim.mjcf import JOINT_UNITS, JOINTS, SERVOED
from planner.sim.verdict import ANGLE_TOLERANCE, BASE_TOLERANCE, LEG_DEPTH, SEPARATION_GAP, SLIP_TOLERANCE

FORCE_WINDOW = 0.01       # [s] normal forces are averaged over this: MuJoCo's soft contacts flicker for a step
SIMULATION_SCHEMA = "climb.simulation/1"
ALSO = 6                  # later failures listed in the summary


def _finite(values, reduce):
    """``reduce`` of the finite entries of ``values``, or None when there is none."""
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    return float(reduce(values)) if values.size else None


def _window_mean(values, count):
    """(m, k) the mean of each column over the ``count`` records ending at each record, NaN entries left out
    (NaN where the window holds none)."""
    finite = np.isfinite(values)
    sums = np.cumsum(np.where(finite, values, 0.0), axis=0)
    counts = np.cumsum(finite, axis=0)
    sums[count:] = sums[count:] - sums[:-count]
    counts[count:] = counts[count:] - counts[:-count]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(finite & (counts > 0), sums / np.maximum(counts, 1), np.nan)


def _stats(sim, rows):
    """The measured extremes over the records ``rows`` (a boolean mask), one dict."""
    m = sim.measures
    legs = m.loaded.shape[1]
    period = float(m.time[1] - m.time[0]) if len(m.time) > 1 else FORCE_WINDOW
    normal = _window_mean(np.where(m.handover, np.nan, m.normal_force), max(1, round(FORCE_WINDOW / period)))
    forces = np.abs(m.force[rows]).reshape(-1, legs, len(JOINTS))
    swing = rows & np.isfinite(m.rotation)
    per_leg = lambda a, reduce: [_finite(a[rows, leg], reduce) for leg in range(legs)]   # noqa: E731
    return {
        "base_error": _finite(m.base_error[rows], np.max),
        "base_angle": _finite(np.abs(m.angle[rows & ~np.isfinite(m.rotation)]), np.max),
        "rotation": _finite(np.abs(m.rotation[swing]), np.max),
        "rotation_bound": _finite(m.rotation_bound[swing], np.min),
        "travel": per_leg(np.abs(m.travel), np.max),
        "slip": per_leg(np.abs(m.slip), np.max),
        "gap": per_leg(np.where(m.handover, np.nan, m.gap), np.max),      # as judged: not on a handover interval
        "min_normal_force": per_leg(normal, np.min),
        "peak_force": ([{joint: float(forces[:, leg, j].max()) for j, joint in enumerate(JOINTS)}
                        for leg in range(legs)] if rows.any() else None),
        "leg_depth": _finite(m.leg_depth[rows], np.max),
        "base_height": _finite(m.base_height[rows], np.min),
    }


def evaluated(sim):
    """(m,) the records the verdict evaluated (up to the first fall)."""
    rows = np.zeros(len(sim.measures.time), dtype=bool)
    rows[:sim.verdict.evaluated] = True
    return rows


def phase_summaries(sim):
    """Per plan phase: its kind, its span of simulated time and `_stats` over it (None when not reached)."""
    m, out = sim.measures, []
    for p, phase in enumerate(sim.plan.phases):
        rows = evaluated(sim) & (m.phase == p)
        span = m.time[rows]
        out.append({"phase": p, "kind": phase.kind, "swing_leg": phase.swing_leg,
                    "start": float(span[0]) if span.size else None, "end": float(span[-1]) if span.size else None,
                    **(_stats(sim, rows) if rows.any() else {})})
    return out


def swing_summaries(sim):
    """Per swing (from its liftoff to its touchdown): the rotation against its bound and the plan's prediction,
    the staying footprints' travel since the liftoff against the plan's predicted excursion (the exact travel
    at the far end of the frictionless swing, `models.sliding.exact_excursion`), and where the pad came down:
    its gap above and its offset along its new segment at the first record after the touchdown (None when the
    evaluation ended before)."""
    m, out = sim.measures, []
    moving = np.isfinite(m.rotation) & evaluated(sim)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], moving.astype(int), [0]])))
    swing_phases = [p for p, phase in enumerate(sim.plan.phases) if phase.kind == "swing"]
    for (first, end), p in zip(zip(edges[::2], edges[1::2]), swing_phases):
        phase = sim.plan.phases[p]
        predicted = [k.predicted_sliding for k in phase.knots if k.predicted_sliding]
        landed = end < sim.verdict.evaluated
        staying = [leg for leg in range(m.loaded.shape[1]) if leg != phase.swing_leg]
        travel = np.abs(m.travel[first:end, staying] - m.travel[first, staying])
        out.append({"phase": p, "leg": phase.swing_leg, "start": float(m.time[first]), "end": float(m.time[end - 1]),
                    "rotation": float(np.abs(m.rotation[first:end]).max()),
                    "rotation_bound": float(m.rotation_bound[first]),
                    "predicted_rotation": 2.0 * max(abs(k["rotation"]) for k in predicted) if predicted else None,
                    "travel": _finite(travel, np.max),
                    "predicted_travel": max(abs(v) for k in predicted for v in k["excursion"]) if predicted else None,
                    "touchdown_gap": float(m.gap[end, phase.swing_leg]) if landed else None,
                    "touchdown_offset": float(m.travel[end, phase.swing_leg]) if landed else None})
    return out


def thresholds(sim):
    """The verdict's thresholds for this run, with their units in the keys."""
    return {"base_error_m": BASE_TOLERANCE, "base_angle_rad": ANGLE_TOLERANCE, "slip_m": SLIP_TOLERANCE,
            "travel_m": sim.scenario.stability.sliding_tolerance, "separation_m": SEPARATION_GAP,
            "leg_depth_m": LEG_DEPTH, "base_clearance_m": sim.scenario.robot.base_clearance - BASE_TOLERANCE,
            "rotation": "theta_max of Lemma 6.2 per swing (swings[].rotation_bound)"}


def failure_dict(sim, failure):
    """A `planner.sim.verdict.Failure` as JSON data."""
    return {"check": failure.check, "fall": failure.fall, "phase": failure.phase, "leg": failure.leg,
            "time": failure.time, "plan_time": failure.time * sim.speed, "value": failure.value,
            "limit": failure.limit, "message": failure.describe()}


def to_dict(sim, source=None):
    """The simulation as JSON data (everything but the wall-clock time, so that one plan gives one document)."""
    robot = sim.robot
    return {
        "schema": SIMULATION_SCHEMA, "plan": None if source is None else str(source),
        "scenario": sim.scenario.name, "speed": sim.speed, "mu_scale": sim.mu_scale,
        "feedforward": sim.feedforward,
        "executed": sim.verdict.executed, "stopped": sim.record.stopped,
        "climb_time": sim.climb_time, "simulated": float(sim.measures.time[-1]), "settle": sim.record.settle,
        "failures": [failure_dict(sim, f) for f in sim.verdict.failures],
        "thresholds": thresholds(sim),
        "robot": {"servos": {joint: {"kp": s.kp, "kv": s.kv, "limit": s.limit}
                             for joint, s in zip(SERVOED, (robot.hip, robot.length))},
                  "base_inertia": robot.base_inertia, "pad_inertia": robot.pad_inertia,
                  "link_mass": robot.link_mass, "sole_radius": robot.sole_radius,
                  "sole_half_angle": robot.sole_half_angle, "point_pad": robot.point_pad},
        "phases": phase_summaries(sim), "swings": swing_summaries(sim),
        "total": _stats(sim, evaluated(sim)),
    }


def _mm(value):
    return "-" if value is None else f"{value * 1e3:.1f}"


def _number(value):
    return "-" if value is None else f"{value:.1f}"


def _worst(values, reduce=max):
    values = [v for v in values if v is not None]
    return reduce(values) if values else None


def summary_text(sim, source):
    """The summary on stdout: the verdict first, then one line per phase, per swing, the worst values, the
    peak servo forces and the later failures."""
    return "\n".join([_headline(sim, source), *_phase_lines(sim), *_swing_lines(sim), *_totals(sim),
                      *_later_failures(sim)])


def _headline(sim, source):
    """Executed or failed (where, when, what), and how fast the run was."""
    first, how = sim.verdict.first, f"speed x{sim.speed:g}, friction x{sim.mu_scale:g}" + (
        "" if sim.feedforward else ", position servos only")
    if first is None:
        head = f"{source} ({sim.scenario.name}): executed in MuJoCo ({how}): every check holds"
    else:
        phase = sim.plan.phases[first.phase]
        what = "stance" if phase.kind == "stance" else f"swing of leg {phase.swing_leg}"
        head = (f"{source} ({sim.scenario.name}): FAILED in MuJoCo ({how}): phase {first.phase} ({what}), "
                f"t = {first.time:.3f} s (plan time {first.time * sim.speed:.3f} s): {first.describe()}")
    stopped = f"; {sim.record.stopped}" if sim.record.stopped else ""
    return (f"{head}\n  {sim.climb_time:.2f} s of climb simulated in {sim.wall_time:.1f} s "
            f"({sim.real_time_factor:.1f}x real time){stopped}")


def _phase_lines(sim):
    lines = ["  phase  kind             t [s]         base [mm]  travel [mm]  slip [mm]  gap [mm]  min N [N]"]
    for s in phase_summaries(sim):
        kind = s["kind"] if s["swing_leg"] is None else f"swing (leg {s['swing_leg']})"
        if s["start"] is None:
            lines.append(f"  {s['phase']:>5}  {kind:<15}  not reached")
            continue
        lines.append(f"  {s['phase']:>5}  {kind:<15}  {s['start']:6.2f}-{s['end']:6.2f}  {_mm(s['base_error']):>9}  "
                     f"{_mm(_worst(s['travel'])):>11}  {_mm(_worst(s['slip'])):>9}  {_mm(_worst(s['gap'])):>8}  "
                     f"{_number(_worst(s['min_normal_force'], min)):>9}")
    return lines


def _swing_lines(sim):
    lines = []
    for s in swing_summaries(sim):
        predicted = ("" if s["predicted_rotation"] is None else f"; the plan's frictionless excursion "
                     f"{s['predicted_rotation']:.3g} rad and {_mm(s['predicted_travel'])} mm")
        landing = ("" if s["touchdown_gap"] is None else f"; lands {_mm(s['touchdown_gap'])} mm above and "
                   f"{_mm(s['touchdown_offset'])} mm along its foothold")
        lines.append(f"  swing of leg {s['leg']} (t {s['start']:.2f}-{s['end']:.2f} s): rotation "
                     f"{s['rotation']:.3g} rad, footprint travel {_mm(s['travel'])} mm (bound "
                     f"{s['rotation_bound']:.3g} rad{predicted}){landing}")
    return lines


def _totals(sim):
    total = _stats(sim, evaluated(sim))
    limits = dict(zip(SERVOED, (f" of {sim.robot.hip.limit:.3g}", f" of {sim.robot.length.limit:.3g}")))
    peaks = ", ".join(f"{joint} {max(p[joint] for p in total['peak_force']):.3g}{limits.get(joint, '')} "
                      f"{JOINT_UNITS[joint]}" for joint in JOINTS)
    return [f"  worst: base error {_mm(total['base_error'])} mm (limit {BASE_TOLERANCE * 1e3:g}), footprint travel "
            f"{_mm(_worst(total['travel']))} mm (limit {sim.scenario.stability.sliding_tolerance * 1e3:g}), slip "
            f"{_mm(_worst(total['slip']))} mm (limit {SLIP_TOLERANCE * 1e3:g}), separation "
            f"{_mm(_worst(total['gap']))} mm (limit {SEPARATION_GAP * 1e3:g})",
            f"  peak joint forces: {peaks} (the ankle: the foot coupling's torque, no limit)"]


def _later_failures(sim):
    later = sim.verdict.failures[1:]
    lines = [f"  also: phase {f.phase}, t = {f.time:.3f} s: {f.describe()}" for f in later[:ALSO]]
    if len(later) > ALSO:
        lines.append(f"  ... and {len(later) - ALSO} more (every one in --json)")
    return lines


def header(legs):
    """The CSV column names, units in brackets."""
    pads = [f"pad{leg}_{name}" for leg in range(legs) for name in (
        "x [m]", "y [m]", "travel [m]", "slip [m]", "gap [m]", "normal_force [N]")]
    servos = [f"{joint}{leg} [{JOINT_UNITS[joint]}]" for leg in range(legs) for joint in JOINTS]
    return ["t [s]", "plan_t [s]", "phase", *(f"loaded{leg}" for leg in range(legs)), "base_x [m]", "base_y [m]",
            "base_angle [rad]", "plan_base_x [m]", "plan_base_y [m]", "base_error [m]", "rotation [rad]",
            *pads, *servos]


def csv_text(sim):
    """One row per record of the evaluated run (module docstring; empty cells where a value does not apply)."""
    m = sim.measures
    legs = m.loaded.shape[1]
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(header(legs))
    cell = lambda v: "" if not math.isfinite(v) else repr(float(v))   # noqa: E731
    for i in range(sim.verdict.evaluated):
        pads = [cell(v) for leg in range(legs) for v in (
            m.sim_pads[i, leg, 0], m.sim_pads[i, leg, 1], m.travel[i, leg], m.slip[i, leg], m.gap[i, leg],
            m.normal_force[i, leg])]
        writer.writerow([cell(m.time[i]), cell(m.time[i] * sim.speed), int(m.phase[i]),
                         *(int(v) for v in m.loaded[i]), cell(m.sim_base[i, 0]), cell(m.sim_base[i, 1]),
                         cell(m.angle[i]), cell(m.plan_base[i, 0]), cell(m.plan_base[i, 1]), cell(m.base_error[i]),
                         cell(m.rotation[i]), *pads, *(cell(v) for v in m.force[i])])
    return out.getvalue()
