"""Log a `planner.sim.simulation.Simulation` to a rerun recording: the plan (`viz.recording.log_plan`, its knots
and its timed trajectory) and over it, on the `time` timeline at plan time (simulated time x speed, so a plan
played faster still lies under its robot), the simulated robot and the measured series.

The simulated robot (`viz.entities.SIM`): its base, its legs from the base to each ankle, each sole's arc as it
is posed, and the terrain's force on each sole (an arrow, `viz.recording.FORCE_SCALE` per weight). It is drawn
every `DRAW_EVERY`-th record (100 Hz); the plots (`viz.entities.SIM_PLOTS`) have every record (500 Hz) with the
verdict's thresholds as constant lines. The verdict and the summary are a text panel, shown first. Only the
evaluated records are logged (up to the first fall, `planner.sim.verdict`).
"""

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from planner.sim import report

from viz import entities as E
from viz.blueprint import default_blueprint, plot_view
from viz.palette import BLACK, LEG_COLORS, VERMILLION
from viz.recording import FORCE_SCALE, AtomicRrd, log_plan, nanos, new_recording, series_ranges, view_box, view_frame

DRAW_EVERY = 5            # records between drawings of the simulated robot
SOLE_SEGMENTS = 12        # straight pieces of a drawn sole arc
SIM_COLOR = BLACK


def write_simulation_rrd(sim, path, recording_id=None):
    """Write ``sim`` (the plan and the simulated robot over it) to the .rrd file ``path``, atomically."""
    rec = new_recording(recording_id)
    sink = AtomicRrd(rec, path)
    try:
        rec.send_blueprint(simulation_blueprint(sim))
        log_plan(rec, sim.plan)
        log_simulation(rec, sim)
    except BaseException:
        sink.abort()
        raise
    sink.commit()
    return path


def simulation_blueprint(sim):
    """The plan's default blueprint with the simulation's verdict and plots as the first tabs."""
    plan = sim.plan
    views = [rrb.TextDocumentView(name="simulation verdict", origin=E.SIM_TEXT),
             *(plot_view(f"simulated {name}", f"{E.SIM_PLOTS}/{name}", None)
               for name in ("base_error", "angle", "slip", "travel", "gap", "normal_force")),
             plot_view("servo forces", E.SIM_SERVOS, None)]
    return default_blueprint(view_frame(view_box(plan)), timed=True, ranges=series_ranges(plan), first=views)


def log_simulation(rec, sim):
    """Log the simulated robot and the measured series of ``sim`` on `time` (module docstring)."""
    m = sim.measures
    rows = np.arange(sim.verdict.evaluated)
    key = ("The simulated robot, on the time timeline over the planned one: black base and legs, the soles' arcs "
           "in the legs' colours, the terrain's force on each sole as an arrow.\n\n")
    rec.log(E.SIM_TEXT, rr.TextDocument(key + report.summary_text(sim, sim.scenario.name),
                                        media_type=rr.MediaType.TEXT), static=True)
    _log_robot(rec, sim, rows[::DRAW_EVERY])
    index = [rr.TimeColumn(E.TIME_TIMELINE, duration=nanos(m.time[rows] * sim.speed))]
    span = [rr.TimeColumn(E.TIME_TIMELINE, duration=nanos([0.0, m.time[rows[-1]] * sim.speed]))]
    limits = report.thresholds(sim)
    series = {"base_error": (m.base_error, limits["base_error_m"]), "angle": (m.angle, limits["base_angle_rad"])}
    for name, (values, limit) in series.items():
        _log_series(rec, f"{E.SIM_PLOTS}/{name}", f"{name} [{'rad' if name == 'angle' else 'm'}]", index,
                    values[rows], SIM_COLOR, span, limit)
    per_leg = {"slip": (m.slip, limits["slip_m"], "m"), "travel": (m.travel, limits["travel_m"], "m"),
               "gap": (m.gap, limits["separation_m"], "m"), "normal_force": (m.normal_force, None, "N")}
    for name, (values, limit, unit) in per_leg.items():
        for leg in range(m.loaded.shape[1]):
            _log_series(rec, f"{E.SIM_PLOTS}/{name}/leg{leg}", f"leg {leg} [{unit}]", index, values[rows, leg],
                        LEG_COLORS[leg % 3], span, limit if leg == 0 else None, name)
    for k, name in enumerate(report.header(m.loaded.shape[1])[-m.force.shape[1]:]):
        leg = k // 3
        _log_series(rec, f"{E.SIM_SERVOS}/{name.split(' ')[0]}", name, index, m.force[rows, k],
                    LEG_COLORS[leg % 3], span, None)


def _log_series(rec, path, label, index, values, color, span, limit, name=None):
    """A measured series (a gap where NaN) and, when ``limit`` is given, its threshold as a constant line."""
    rec.log(path, rr.SeriesLines(colors=color, widths=1.5, names=label), static=True)
    rec.send_columns(path, index, rr.Scalars.columns(scalars=np.asarray(values, dtype=float)))
    if limit is not None:
        bound = f"{path.rsplit('/leg', 1)[0]}/limit"
        rec.log(bound, rr.SeriesLines(colors=VERMILLION, widths=1.0, names=f"{name or path.rsplit('/', 1)[1]} limit"),
                static=True)
        rec.send_columns(bound, span, rr.Scalars.columns(scalars=[limit, limit]))


def _log_robot(rec, sim, rows):
    """The simulated robot at records ``rows``: base, legs, sole arcs, contact forces, as columns on `time`."""
    m, robot = sim.measures, sim.robot
    n, legs = len(rows), m.loaded.shape[1]
    index = [rr.TimeColumn(E.TIME_TIMELINE, duration=nanos(m.time[rows] * sim.speed))]
    base, pads = m.sim_base[rows], m.sim_pads[rows]
    q = sim.record.qpos[rows]
    angles = q[:, 2, None] + q[:, 3::3] + q[:, 5::3]               # each sole's world angle
    u = np.linspace(-robot.sole_half_angle, robot.sole_half_angle, SOLE_SEGMENTS + 1)
    arc = np.column_stack([robot.sole_radius * np.sin(u), robot.sole_radius * (1.0 - np.cos(u))])   # pad frame
    c, s = np.cos(angles)[..., None], np.sin(angles)[..., None]
    soles = pads[:, :, None] + np.stack([c * arc[:, 0] - s * arc[:, 1], s * arc[:, 0] + c * arc[:, 1]], axis=-1)
    per_row = [legs] * n
    colors = np.array([LEG_COLORS[leg % 3] for _ in range(n) for leg in range(legs)], dtype=np.uint8)
    strips = np.stack([np.repeat(base, legs, axis=0), pads.reshape(-1, 2)], axis=1)
    scale = FORCE_SCALE / robot.weight
    rec.send_columns(E.SIM_BASE, index, [*rr.Points2D.columns(positions=base),
                                         *rr.Points2D.columns(radii=[0.04] * n, colors=[SIM_COLOR] * n)])
    rec.send_columns(E.SIM_LEGS, index, [*rr.LineStrips2D.columns(strips=strips).partition(per_row),
                                         *rr.LineStrips2D.columns(radii=[0.006] * n, colors=[SIM_COLOR] * n)])
    rec.send_columns(E.SIM_SOLES, index, [*rr.LineStrips2D.columns(strips=soles.reshape(-1, SOLE_SEGMENTS + 1, 2),
                                                                   colors=colors).partition(per_row),
                                          *rr.LineStrips2D.columns(radii=[0.01] * n)])
    rec.send_columns(E.SIM_FORCES, index, [*rr.Arrows2D.columns(origins=pads.reshape(-1, 2),
                                                                vectors=sim.record.contact[rows].reshape(-1, 2) * scale,
                                                                colors=colors).partition(per_row),
                                           *rr.Arrows2D.columns(radii=[0.008] * n)])
