"""The time-optimal timing of a plan: rest-to-rest runs, blended corners, the fastest speed along each, and samples.

``[timing] profile``:

- ``"fly-through"`` (the default): the robot rests only at the first and the last knot, at liftoff knots and at
  touchdown knots (`planner.plan.timing.path`); the other knots are passed at speed on blended corners
  (`planner.plan.timing.blends`);
- ``"stop-and-go"``: at rest at every knot, straight between them (the same path as the plan's knots, the same
  constraints): the reference the fly-through is measured against.

Along each run the speed is the fastest the constraints of `planner.plan.timing.rows` allow
(`planner.plan.timing.topp`) on a
grid of CELLS cells per piece of the path (straight part, half of a blend). The samples (`Samples`) hold every grid
point, where the path acceleration changes, and as many more as ``timing.rate`` asks for, at equal times within each
cell; each carries its path parameter ``s`` (the plan's knot index, fractional between knots), ``s_dot`` and
``s_ddot`` (constant until the next sample), so that `climb verify` can recompute the positions on the path, their
exact accelerations ``X' s_ddot + X'' s_dot^2`` and every constraint at every sample, and check the motion from one
sample to the next (constant path acceleration).
"""

import math

import numpy as np

from models.inertial import homogeneous_coordinates

from planner.plan.motion import intervals
from planner.plan.timing.blends import choose_blends
from planner.plan.timing.durations import masses_of, moves
from planner.plan.timing.path import runs
from planner.plan.timing.rows import FAMILIES, row_bounds, run_rows
from planner.plan.timing.topp import Rows, Stuck, time_optimal
from planner.plan.timing.trajectory import Samples

FLY_THROUGH = "fly-through"
STOP_AND_GO = "stop-and-go"
PROFILES = {FLY_THROUGH: "time-optimal along the knots, corners blended, at rest at liftoff and touchdown",
            STOP_AND_GO: "time-optimal between the knots, at rest at every knot"}
CELLS = 8          # grid cells per piece of the path (a straight part, a half blend)


def optimal_timing(plan, scenario):
    """``(timing, motion)`` of ``plan`` under ``scenario.timing.profile``: ``motion`` is ``(samples, velocity,
    acceleration)``, the `Samples` and every body's exact velocity and acceleration at them (n, bodies, 2); or
    ``(timing, None)`` with its ``untimed`` reason when no motion is possible (the box leaves no budget where
    something must move).

    Every run is parameterised in one pass over the grid of all of them, at rest where one meets the next."""
    motions = intervals(plan)
    profile = scenario.timing.profile
    all_runs = runs(motions)
    if profile == FLY_THROUGH:
        all_runs = choose_blends(all_runs, scenario)
    blends = np.zeros(len(motions) + 1)
    grids, cells, families, rests = [], [], [], []
    offset, bounds = 0.0, row_bounds(scenario)
    for run in all_runs:
        blends[run.plan_knots()] = run.blends
        grid = _grid(run)
        rows, family = run_rows(bounds, run, grid)
        start = sum(len(g) - 1 for g in grids)
        rests += [start] + [start + int(np.argmin(np.abs(grid - k))) for k in range(1, run.length)
                            if run.blends[k] == 0.0]
        grids.append(grid + offset)
        cells.append(rows)
        families.append(family)
        offset += run.length
    grid = np.concatenate([grids[0]] + [g[1:] for g in grids[1:]])
    rows = _stacked(cells)
    try:
        x, u = time_optimal(grid, rows, rests)
    except Stuck as error:
        run, local = _where(all_runs, grid[error.cell])
        end = run.intervals[min(int(local), run.length - 1)].end
        return _untimed(plan, motions, profile, blends, (
            f"phase {end[0]} knot {end[1]}: {error}: the inertial budget (disturbance.p/q minus "
            f"disturbance.external_p/q) or the [timing] limits leave no motion; widen the box beyond its external "
            f"part or relax the limits"))
    times = np.concatenate([[0.0], np.cumsum(2 * np.diff(grid) / (np.sqrt(x[:-1]) + np.sqrt(x[1:])))])
    durations = np.zeros(len(motions))
    limited = ["no motion"] * len(motions)
    pieces, first = [], 0
    for run, run_grid, family in zip(all_runs, grids, families):
        span = slice(first, first + len(run_grid))
        at_knots = np.interp(np.arange(run.length + 1.0) + run_grid[0], run_grid, times[span])
        cells_of = slice(first, first + len(run_grid) - 1)
        for i, k in enumerate(run.starts):
            durations[k] = at_knots[i + 1] - at_knots[i]
            limited[k] = _binding(rows, family, grid[span] - run_grid[0], x[span], u[cells_of], cells_of, i)
        pieces.append((run, run_grid - run_grid[0], x[span], u[cells_of], times[span]))
        first += len(run_grid) - 1
    timing = {"profile": profile, "description": PROFILES[profile],
              "intervals": [{"start": list(m.start), "end": list(m.end), "duration": float(d), "limited_by": why}
                            for m, d, why in zip(motions, durations, limited)],
              "phases": _phases(plan, motions, durations), "total": float(times[-1]), "untimed": None,
              "blends": blends.tolist()}
    return timing, _samples(pieces, scenario)


def _where(all_runs, s):
    """``(run, local s)`` of the concatenated grid's parameter ``s`` (each run's length after the previous ones')."""
    for run in all_runs:
        if s <= run.length:
            return run, s
        s -= run.length
    return all_runs[-1], float(all_runs[-1].length)


def _stacked(parts):
    """One `Rows` of the cells of every run, padded to one row count with rows that always hold."""
    width = max(part.alpha.shape[2] for part in parts)

    def pad(a, fill):
        return np.concatenate([a, np.full(a.shape[:2] + (width - a.shape[2],), fill)], axis=2)

    return Rows(alpha=np.concatenate([pad(p.alpha, 0.0) for p in parts]),
                beta=np.concatenate([pad(p.beta, 0.0) for p in parts]),
                gamma=np.concatenate([pad(p.gamma, np.inf) for p in parts]))


def _grid(run):
    """The TOPP grid of ``run``: CELLS cells on every piece between its breakpoints and knots."""
    points = np.union1d(run.breakpoints(), np.arange(run.length + 1.0))
    return np.unique(np.concatenate([np.linspace(a, b, CELLS + 1) for a, b in zip(points[:-1], points[1:])]))


def _binding(rows, family, grid, x, u, cells_of, i):
    """The family of the row with the least slack over interval i's cells (what sets its pace); ``grid``, ``x``,
    ``u`` are the run's, ``cells_of`` its cells in ``rows``."""
    cells = np.flatnonzero((grid[:-1] >= i) & (grid[1:] <= i + 1))
    mine = np.arange(cells_of.start, cells_of.stop)[cells]
    width = len(family)
    ends = np.stack([x[:-1], x[1:]], axis=1)[cells][..., None]
    slack = (rows.gamma[mine, :, :width] - rows.alpha[mine, :, :width] * u[cells][:, None, None]
             - rows.beta[mine, :, :width] * ends)
    slack = np.where(np.isfinite(slack), slack / np.maximum(np.abs(rows.gamma[mine, :, :width]), 1e-12), np.inf)
    return FAMILIES[int(family[np.unravel_index(np.argmin(slack), slack.shape)[2]])]


def _phases(plan, motions, durations):
    totals = [0.0] * len(plan.phases)
    for interval, duration in zip(motions, durations):
        totals[interval.end[0]] += duration
    return [{"kind": phase.kind, "swing_leg": phase.swing_leg, "duration": d} for phase, d in zip(plan.phases, totals)]


def _untimed(plan, motions, profile, blends, why):
    timing = {"profile": profile, "description": PROFILES[profile],
              "intervals": [{"start": list(m.start), "end": list(m.end), "duration": math.inf, "limited_by": "untimed"}
                            for m in motions],
              "phases": [{"kind": p.kind, "swing_leg": p.swing_leg, "duration": math.inf}
                         for p in plan.phases],   # as the reader reads null: no duration is long enough
              "total": None, "untimed": why, "blends": blends.tolist()}
    return timing, None


def _samples(pieces, scenario):
    """``(Samples, velocity, acceleration)`` of every run (consecutive runs share their rest knot: its sample is
    the next run's first)."""
    rate = scenario.timing.rate
    masses = masses_of(scenario.robot)
    columns = {name: [] for name in ("t", "s", "s_dot", "s_ddot", "positions", "velocities", "accelerations", "phase",
                                     "loaded")}
    for r, (run, grid, x, u, times) in enumerate(pieces):
        dt = np.diff(times)
        steps = np.maximum(1, np.ceil(dt * rate).astype(int))
        cell = np.repeat(np.arange(len(dt)), steps)
        offset = np.arange(len(cell)) - np.repeat(np.cumsum(steps) - steps, steps)
        tau = offset / steps[cell] * dt[cell]        # each cell from its left end: a run's first is its rest knot
        last = r == len(pieces) - 1
        v0 = np.sqrt(x[cell])
        t = np.concatenate([times[cell] + tau, times[-1:] if last else []])
        path = np.concatenate([grid[cell] + v0 * tau + 0.5 * u[cell] * tau ** 2, grid[-1:] if last else []])
        speed = np.concatenate([v0 + u[cell] * tau, [0.0] if last else []])
        acceleration = np.concatenate([u[cell], [0.0] if last else []])
        _add(columns, run, t, path, speed, acceleration)
    positions, accelerations = np.concatenate(columns["positions"]), np.concatenate(columns["accelerations"])
    p, q = homogeneous_coordinates(masses, positions, accelerations, scenario.gravity)
    com = np.einsum("j,njk->nk", masses, positions) / masses.sum()
    samples = Samples(t=np.concatenate(columns["t"]), phase=np.concatenate(columns["phase"]),
                      base=positions[:, 0], com=com, pads=positions[:, 1:], loaded=np.concatenate(columns["loaded"]),
                      inertial=np.column_stack([p, q]), s=np.concatenate(columns["s"]),
                      s_dot=np.concatenate(columns["s_dot"]), s_ddot=np.concatenate(columns["s_ddot"]))
    return samples, np.concatenate(columns["velocities"]), accelerations


def _add(columns, run, t, s, s_dot, s_ddot):
    """Append the samples at run parameters ``s`` (with their times and path speeds) to ``columns``."""
    local = np.clip(s, 0.0, run.length)
    points, first_d, second_d = run.evaluate(local, side=1)
    interval = np.minimum(np.floor(local).astype(int), run.length - 1)
    legs = run.knots.shape[1] - 1
    phases = np.array([i.end[0] for i in run.intervals])
    loaded = np.array([np.isin(np.arange(legs), i.loaded) for i in run.intervals])
    columns["t"].append(t)
    columns["s"].append(run.plan_s(local))
    columns["s_dot"].append(s_dot)
    columns["s_ddot"].append(s_ddot)
    columns["positions"].append(points)
    columns["velocities"].append(first_d * s_dot[:, None, None])
    columns["accelerations"].append(first_d * s_ddot[:, None, None] + second_d * (s_dot ** 2)[:, None, None])
    columns["phase"].append(phases[interval])
    columns["loaded"].append(loaded[interval])
