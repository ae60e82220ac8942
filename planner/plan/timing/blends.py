"""How much of each corner a fly-through run blends: the largest fraction that is provably as safe as the corner.

An interior knot of a run (`planner.plan.timing.path`) is blended with fraction ``beta`` when its blend keeps every
condition that holds along the straight intervals (docs/timing.md):

- robust equilibrium, the three-leg multipliers, the sliding cone, the footprints' excursions and the outer reach
  are convex in the COM (or in the pad-base vector) for the fixed contacts of a run: every body's blend lies in
  its triangle ``(A, K, B)``, so the COM stays in the convex hull of the COMs at the three knots around the
  corner, where they hold (strong equilibrium is a knot condition, as before);
- the base and the swinging pad clear the terrain: their triangles do, by the larger of the required clearances
  at A, K and B (`models.blend.triangle_clearance`);
- no leg enters the terrain: the hull of its base's and pad's triangles does not (`models.blend.polygon_enters_terrain`);
- the inner reach: the pad-minus-base triangle of every leg keeps its distance from the origin
  (`models.blend.triangle_distance`).

`corner_failures` lists what a blend fails; `choose_blends` tries BLEND, then halves it HALVINGS times, and keeps
the corner (0: the robot stops there) when none passes. `climb verify` runs `corner_failures` on the stored
fractions again.
"""

from dataclasses import replace

import numpy as np

from models.blend import convex_hull, polygon_enters_terrain, triangle_clearance, triangle_distance
from models.motion_geometry import path_clearances

from planner.plan.motion import required_pad_clearance

BLEND = 0.4       # [-] the largest share of each interval next to a knot that its blend takes (<= 1/2)
HALVINGS = 4      # smaller blends tried before a corner is kept
SLACK = 1e-6      # [m] the verifier's tolerance


def corner_failures(run, k, scenario, clearance=True):
    """Why the blend of interior knot ``k`` of ``run`` (with its fraction ``run.blends[k]``) is not provably safe:
    a list of short reasons, empty when it is (``clearance`` False: without the terrain clearances, which
    `choose_blends` decides for all candidates at once)."""
    before, after = run.intervals[k - 1], run.intervals[k]
    if before.loaded != after.loaded or before.swinging != after.swinging:
        return [f"the loaded legs change at the knot ({list(before.loaded)} -> {list(after.loaded)})"]
    robot, terrain = scenario.robot, scenario.terrain_model
    corner = run.corner(k)                                          # (3, bodies, 2): A, K, B
    failures = []
    for (triangle, needed), what in zip(_clearance_triangles(run, k, scenario) if clearance else [],
                                        ("base", "swinging pad")):
        slack = triangle_clearance(terrain, triangle, needed)
        if slack < -SLACK:
            failures.append(f"the {what}'s blend comes {-slack:.3g} m within its clearance {needed:.3g} m of the "
                            f"terrain")
    base = corner[:, 0]
    for leg in range(corner.shape[1] - 1):
        pad = corner[:, 1 + leg]
        if polygon_enters_terrain(terrain, convex_hull(np.vstack([base, pad]))):
            failures.append(f"leg {leg}'s blend may pass through the terrain")
        arm = pad - base
        inner = triangle_distance(arm)
        outer = float(np.hypot(arm[:, 0], arm[:, 1]).max())
        if inner < robot.reach[0] - SLACK or outer > robot.reach[1] + SLACK:
            failures.append(f"leg {leg}'s blend leaves the reach annulus [{robot.reach[0]:g}, {robot.reach[1]:g}] m "
                            f"(|pad - base| in [{inner:.4g}, {outer:.4g}] m)")
    return failures


def choose_blends(runs, scenario):
    """``runs`` with the blend fraction of every interior knot: the largest of BLEND, BLEND / 2, ... (HALVINGS
    halvings) whose blend passes `corner_failures`, else 0. Each round tries the next fraction at every knot
    still open, the terrain clearances of all of them in one evaluation (`clear_corners`)."""
    blends = [np.zeros(run.length + 1) for run in runs]
    open_knots = [(r, k) for r, run in enumerate(runs) for k in range(1, run.length)]
    for beta in (BLEND / 2 ** j for j in range(HALVINGS + 1)):
        if not open_knots:
            break
        clear = clear_corners(runs, scenario, open_knots, beta)
        still = []
        for r, k in open_knots:
            trial = blends[r].copy()
            trial[k] = beta
            if clear[(r, k)] and not corner_failures(replace(runs[r], blends=trial), k, scenario, clearance=False):
                blends[r][k] = beta
            else:
                still.append((r, k))
        open_knots = still
    return [replace(run, blends=b) for run, b in zip(runs, blends)]


def clear_corners(runs, scenario, knots, beta):
    """``{(run, knot): the base's and the swinging pad's blends clear the terrain}`` for ``knots`` of ``runs``
    blended with ``beta``, from one evaluation of every triangle edge (`models.motion_geometry.path_clearances`)."""
    edges, owners = [], []
    for r, k in knots:
        run = runs[r]
        trial = replace(run, blends=np.where(np.arange(run.length + 1) == k, beta, 0.0))
        for triangle, needed in _clearance_triangles(trial, k, scenario):
            edges += [(triangle[i], triangle[(i + 1) % 3], needed, needed) for i in range(3)]
            owners += [(r, k)] * 3
    slacks = dict.fromkeys(knots, np.inf)
    for owner, result in zip(owners, path_clearances(scenario.terrain_model, edges) if edges else []):
        slacks[owner] = min(slacks[owner], result.slack)
    return {key: value >= -SLACK for key, value in slacks.items()}


def _clearance_triangles(run, k, scenario):
    """``[(triangle (3, 2), clearance)]`` of knot k's blend: the base's, and the swinging pad's at the largest
    clearance it needs at A, K or B."""
    before, after = run.intervals[k - 1], run.intervals[k]
    robot = scenario.robot
    corner = run.corner(k)
    out = [(corner[:, 0], robot.base_clearance)]
    if before.swinging is not None:
        beta = float(run.blends[k])
        c_before, c_after = (required_pad_clearance(i, robot.pad_clearance) for i in (before, after))
        needed = max(c_before[0] + (1 - beta) * (c_before[1] - c_before[0]), c_before[1],
                     c_after[0] + beta * (c_after[1] - c_after[0]))
        out.append((corner[:, 1 + before.swinging], needed))
    return out
