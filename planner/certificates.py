"""Infeasibility certificates: necessary conditions that no plan can meet, checked before solving.

A failed solve proves nothing (`planner.strategy`). These conditions are exact
consequences of the constraints a plan must pass, so when one fails the scenario
has no plan, and `climb plan` exits 3 naming it instead of trying.

The first liftoff. Its three pads rest on the start footholds, which are fixed, and
its COM lies on the two-leg equilibrium line ``x = p_x`` of the two legs that stay
(Rimon et al. eqs. 20-22), so the base lies on a vertical line too. On that line:

* the reach annulus bounds the base from above: ``|pad - base| <= reach[1]`` for each pad;
* from below, the base must clear the terrain (``y >= height(x) + base_clearance``,
  since the signed distance is at most the vertical gap) and every leg must pass
  above every terrain vertex strictly between the base and its pad (a leg below a
  vertex of a graph terrain crosses it): linear bounds in the base height, exact;
* from above, the COM must be at most ``y_max - kappa_margin`` (eq. 20, ``kappa_G =
  com_y - y_max``), inside the robust strip of every box vertex (Or & Rimon Thm. 2,
  an exact interval on the line), and, in strong plans, strongly balanced at every
  box vertex (the highest such COM, from a scan in `SCAN_STEP` steps with the exact
  test `models.contact_modes.strongly_balanced`).

The lowest COM the base allows is compared with each upper bound. Later liftoffs
have footholds the plan chooses, so they are not certified here.
"""

import math

import numpy as np

from models.contact_modes import strongly_balanced
from models.equilibrium import feasible_region
from models.stability import kappa_G_function, normal_intersection

from .body import radius_of_gyration
from .errors import InfeasibleError
from .initial_guess import contacts_of
from .schedule import LIFTOFF

FAMILY = "certificate"
SCAN_STEP = 0.001    # [m] along the equilibrium line, for the strong-equilibrium top
LEG_END = 1e-6       # [m] a vertex this close (in x) to a pad is its own foothold's
SLACK = 1e-6         # [m] the verifier's tolerance: bounds are loosened by it


def check_first_liftoff(scenario, schedule, points):
    """Raise `InfeasibleError` (family "certificate") when the first liftoff cannot be met (module docstring)."""
    terrain, robot = scenario.terrain_model, scenario.robot
    xs = [v[0] for v in terrain.vertices]
    if not all(b > a for a, b in zip(xs, xs[1:])):
        return                                   # not a graph of x: the bounds from below do not hold
    k = next(i for i, knot in enumerate(schedule.knots) if knot.kind == LIFTOFF)
    knot = schedule.knots[k]
    pads = np.array([points[f] for f in knot.footholds], dtype=float)
    staying = contacts_of(scenario, schedule, points, [knot.footholds[leg] for leg in knot.support])
    p, _ = normal_intersection(staying)
    base_x = (robot.total_mass * p[0] - robot.pad_mass * pads[:, 0].sum()) / robot.base_mass
    base_low, why = _lowest_base(terrain, robot, base_x, pads)

    def com_y(base_y):
        return (robot.base_mass * base_y + robot.pad_mass * pads[:, 1].sum()) / robot.total_mass

    for leg, (px, py) in enumerate(pads):        # the reach annulus bounds the base from above
        gap = abs(px - base_x)
        if gap > robot.reach[1] + SLACK:
            raise InfeasibleError(
                f"swing 0 liftoff (leg {scenario.gait.leg(0)} lifts): the COM on the two-leg equilibrium line "
                f"x = {p[0]:.4g} m puts the base at x = {base_x:.4g} m, {gap:.4g} m from leg {leg}'s pad at "
                f"({px:.3g}, {py:.3g}), beyond robot.reach[1] = {robot.reach[1]:g} m: no plan exists; change the start "
                f"footholds or the reach", phase=knot.phase, knot=knot.index, family=FAMILY, violation=gap - robot.reach[1])
        base_high = py + math.sqrt(max(robot.reach[1] ** 2 - gap ** 2, 0.0)) + SLACK
        if base_low > base_high:
            raise InfeasibleError(
                f"swing 0 liftoff (leg {scenario.gait.leg(0)} lifts): on the vertical x = {base_x:.4g} m that the "
                f"two-leg equilibrium line x = {p[0]:.4g} m gives the base, robot.reach[1] = {robot.reach[1]:g} m to "
                f"leg {leg}'s pad keeps the base below y = {base_high:.4g} m, but it must be above y = "
                f"{base_low:.4g} m ({why}, the pads on the start footholds): no plan exists; change the start "
                f"footholds, the reach or the clearance", phase=knot.phase, knot=knot.index, family=FAMILY,
                violation=base_low - base_high)
    lowest = com_y(base_low)
    where = (f"swing 0 liftoff (leg {scenario.gait.leg(0)} lifts): the COM lies on the two-leg equilibrium line "
             f"x = {p[0]:.4g} m of the legs that stay")
    base_bound = f"the base must be above y = {base_low:.4g} m ({why}, the pads on the start footholds)"
    because = (f"{base_bound}, which puts the COM at y >= {lowest:.4g} m: no plan exists; change the start "
               f"footholds, the robot or the margins")
    tops = _tops(scenario, staying, p)
    for top, condition in tops:
        if lowest > top + SLACK:
            raise InfeasibleError(f"{where}; {condition} needs the COM at or below y = {top:.4g} m there, but "
                                  f"{because}", phase=knot.phase, knot=knot.index, family=FAMILY,
                                  violation=lowest - top)
    if scenario.stability.equilibrium == "strong":
        upper = min(top for top, _ in tops)
        heights = np.arange(lowest, upper + SCAN_STEP / 2, SCAN_STEP)

        def strong(y):
            base_y = (robot.total_mass * y - robot.pad_mass * pads[:, 1].sum()) / robot.base_mass
            rho = radius_of_gyration((p[0], y), (base_x, base_y), [tuple(q) for q in pads], robot)
            return all(strongly_balanced(staying, (p[0], y), w, rho) for w in scenario.disturbance.vertices())

        if len(heights) and not any(strong(y) for y in heights):
            raise InfeasibleError(
                f"{where}; strong equilibrium at every box vertex (stability.equilibrium = \"strong\") holds at no "
                f"COM height there between y = {lowest:.4g} m, the lowest the base allows ({base_bound}), and "
                f"y = {upper:.4g} m, above which robust equilibrium or kappa_G fails (scanned in "
                f"{SCAN_STEP * 1000:g} mm steps): no plan exists; change the start footholds, the robot or the "
                f"margins, or plan with stability.equilibrium = \"weak\"", phase=knot.phase, knot=knot.index,
                family=FAMILY,
                violation=math.inf)


def _lowest_base(terrain, robot, base_x, pads):
    """The lowest base height on the vertical ``x = base_x`` that clearance and legs allow, and which bound."""
    bounds = [(terrain.height(base_x) + robot.base_clearance - SLACK, f"base_clearance {robot.base_clearance:g} m")]
    for leg, (px, py) in enumerate(pads):
        for vx, vy in terrain.vertices:
            if not min(base_x, px) < vx < max(base_x, px) or abs(vx - px) < LEG_END:
                continue
            t = (vx - base_x) / (px - base_x)      # the leg at vx: base_y + t (py - base_y) >= vy
            bounds.append(((vy - t * py) / (1 - t) - SLACK,
                           f"leg {leg} above the terrain vertex ({vx:.3g}, {vy:.3g})"))
    return max(bounds)


def _tops(scenario, staying, p):
    """(highest COM height, what demands it) of the exact upper bounds on the equilibrium line."""
    robot, stability = scenario.robot, scenario.stability
    points = np.array([c.point for c in staying]).T
    normals = np.array([c.normal for c in staying]).T
    _, _, _, y_max = kappa_G_function()(points, normals, np.full((1, 2), robot.pad_curvature), np.zeros((1, 2)),
                                        np.array([p[0], 0.0]))
    robust = math.inf
    for wrench in scenario.disturbance.vertices():
        A, b = feasible_region(staying, wrench).halfplanes()
        for (ax, ay), bi in zip(A, b):
            if ay > 0:
                robust = min(robust, (bi - ax * p[0]) / ay)
    return [(float(y_max) - stability.kappa_margin, f"kappa_G <= -{stability.kappa_margin:g} m (eq. 20)"),
            (robust, "robust equilibrium at every box vertex (Or & Rimon Thm. 2)")]
