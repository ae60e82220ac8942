"""How much of each corner a fly-through run blends: the largest fraction that is provably as safe as the corner.

An interior knot of a run (`planner.plan.timing.path`) is blended with fraction ``beta`` when its blend keeps every
condition that holds along the straight intervals (docs/timing.md):

- robust equilibrium, the three-leg multipliers, the sliding cone, the footprints' excursions and the outer reach
  are convex in the COM (or in the pad-base vector) for the fixed contacts of a run: every body's blend lies in
  its triangle ``(A, K, B)``, so the COM stays in the convex hull of the COMs at the three knots around the
  corner, where they hold (strong equilibrium is a knot condition, as before);
- the base and the swinging pad clear the terrain: their triangles do, by the larger of the required clearances
  at A, K and B (`models.blend.triangle_clearances`);
- no leg enters the terrain: the hull of its base's and pad's triangles does not
  (`models.blend.polygons_enter_terrain`);
- the inner reach: the pad-minus-base triangle of every leg keeps its distance from the origin
  (`models.blend.triangle_distance`).

`blend_failures` lists what each of many blends fails; `choose_blends` tries BLEND, then halves it HALVINGS times,
and keeps the corner (0: the robot stops there) when none passes. `climb verify` runs `blend_failures` on the
stored fractions again.
"""

from dataclasses import replace

import numpy as np

from models.blend import convex_hull, polygons_enter_terrain, triangle_clearances, triangle_distance

from planner.plan.motion import required_pad_clearance

BLEND = 0.4       # [-] the largest share of each interval next to a knot that its blend takes (<= 1/2)
HALVINGS = 4      # smaller blends tried before a corner is kept
SLACK = 1e-6      # [m] the verifier's tolerance


def blend_failures(runs, scenario, fractions):
    """``{(run, knot): why its blend is not provably safe}`` (a list of short reasons, empty when it is) for the
    blends ``fractions`` (``{(run, knot): beta}``) of interior knots of ``runs``; each geometric test is one
    evaluation over all the knots (`models.blend.triangle_clearances`, `models.blend.polygons_enter_terrain`)."""
    robot, terrain = scenario.robot, scenario.terrain_model
    out = {key: [] for key in fractions}
    blended = {}
    for (r, k), beta in fractions.items():
        run = runs[r]
        before, after = run.intervals[k - 1], run.intervals[k]
        if before.loaded != after.loaded or before.swinging != after.swinging:
            out[(r, k)].append(f"the loaded legs change at the knot ({list(before.loaded)} -> {list(after.loaded)})")
        else:
            blended[(r, k)] = replace(run, blends=np.where(np.arange(run.length + 1) == k, beta, 0.0))
    owners, triangles = [], []
    for key, run in blended.items():
        for (triangle, needed), what in zip(_clearance_triangles(run, key[1], scenario), ("base", "swinging pad")):
            owners.append((key, what, needed))
            triangles.append((triangle, needed))
    for (key, what, needed), slack in zip(owners, triangle_clearances(terrain, triangles)):
        if slack < -SLACK:
            out[key].append(f"the {what}'s blend comes {-slack:.3g} m within its clearance {needed:.3g} m of the "
                            f"terrain")
    corners = {key: run.corner(key[1]) for key, run in blended.items()}           # (3, bodies, 2): A, K, B
    legs = [(key, leg) for key, corner in corners.items() for leg in range(corner.shape[1] - 1)]
    enters = polygons_enter_terrain(terrain, [convex_hull(np.vstack([corners[key][:, 0], corners[key][:, 1 + leg]]))
                                              for key, leg in legs])
    for (key, leg), into in zip(legs, enters):
        if into:
            out[key].append(f"leg {leg}'s blend may pass through the terrain")
        arm = corners[key][:, 1 + leg] - corners[key][:, 0]
        inner = triangle_distance(arm)
        outer = float(np.hypot(arm[:, 0], arm[:, 1]).max())
        if inner < robot.reach[0] - SLACK or outer > robot.reach[1] + SLACK:
            out[key].append(f"leg {leg}'s blend leaves the reach annulus [{robot.reach[0]:g}, {robot.reach[1]:g}] m "
                            f"(|pad - base| in [{inner:.4g}, {outer:.4g}] m)")
    return out


def choose_blends(runs, scenario):
    """``runs`` with the blend fraction of every interior knot: the largest of BLEND, BLEND / 2, ... (HALVINGS
    halvings) whose blend passes `blend_failures`, else 0. Each round tries the next fraction at every knot
    still open, all of them in one evaluation."""
    blends = [np.zeros(run.length + 1) for run in runs]
    open_knots = [(r, k) for r, run in enumerate(runs) for k in range(1, run.length)]
    for beta in (BLEND / 2 ** j for j in range(HALVINGS + 1)):
        if not open_knots:
            break
        failures = blend_failures(runs, scenario, dict.fromkeys(open_knots, beta))
        for r, k in open_knots:
            if not failures[(r, k)]:
                blends[r][k] = beta
        open_knots = [key for key in open_knots if failures[key]]
    return [replace(run, blends=b) for run, b in zip(runs, blends)]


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
