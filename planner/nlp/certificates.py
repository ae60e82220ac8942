"""Infeasibility certificates: necessary conditions that no plan can meet, checked before and after solving.

A failed solve proves nothing (`planner.strategy.attempts`). These conditions are exact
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
  box vertex at some height between the lowest COM and those tops: decided over the
  whole interval of heights by interval arithmetic (`models.strong_segment`), which
  proves that no height is strongly balanced, or finds one that is, or (a height
  exactly on a mode's boundary) claims nothing.

The lowest COM the base allows is compared with each upper bound (`liftoff_violation`).

Later liftoffs, after every solve attempt failed (`check_later_liftoffs`). Their pads stand
partly on footholds the plan chooses, each anywhere on its segment within the foothold
margin: the same bounds (without the strong-equilibrium scan) are evaluated on a grid of
those arc parameters, `SCAN_POINTS` per free foothold. The scan certifies only when every
placement fails and the smallest violation exceeds twice the largest change between
neighbouring placements: the bounds are continuous in the arc parameters, and that margin
keeps a placement between grid points from passing unless a bound bends faster between two
grid points than its differences show (a scan with a safety factor, not an interval-arithmetic
proof). A jump (a terrain vertex entering a leg's span, another bound becoming the first to
fail) makes the change large and the scan says nothing.
"""

import itertools
import math
from dataclasses import dataclass

import numpy as np

from models.equilibrium import feasible_region
from models.interval import sqrt as interval_sqrt
from models.stability import kappa_G_function, normal_intersection
from models.strong_segment import strong_heights

from planner.base.errors import InfeasibleError
from planner.nlp.initial_guess import contacts_of, foothold_points, new_footholds
from planner.plan.body import squared_radius_of_gyration
from planner.plan.schedule import LIFTOFF

FAMILY = "certificate"
SCAN_POINTS = {1: 201, 2: 41, 3: 13}   # grid points per free foothold of a later liftoff, by their number
LEG_END = 1e-6       # [m] a vertex this close (in x) to a pad is its own foothold's
SLACK = 1e-6         # [m] the verifier's tolerance: bounds are loosened by it


@dataclass(frozen=True)
class LiftoffViolation:
    """A condition no COM on a liftoff's equilibrium line can meet, for one placement of its footholds."""

    amount: float             # [m] by how much (inf: no height at all, from the strong-equilibrium scan)
    message: str              # what fails, with the numbers


def check_first_liftoff(scenario, schedule, points):
    """Raise `InfeasibleError` (family "certificate") when the first liftoff cannot be met (module docstring)."""
    if not _graph(scenario.terrain_model):
        return
    k = next(i for i, knot in enumerate(schedule.knots) if knot.kind == LIFTOFF)
    knot = schedule.knots[k]
    violation = liftoff_violation(scenario, schedule, knot, points, strong=True, placed="the pads on the start footholds")
    if violation is not None:
        raise InfeasibleError(f"{_where(scenario, knot)}: {violation.message}", phase=knot.phase, knot=knot.index,
                              family=FAMILY, violation=violation.amount)


def check_later_liftoffs(scenario, schedule):
    """Raise `InfeasibleError` (family "certificate") when a liftoff after the first fails for every placement
    of its chosen footholds (module docstring); called when no solve attempt found a plan."""
    if not _graph(scenario.terrain_model):
        return
    points = foothold_points(scenario, schedule, new_footholds(scenario, schedule))
    liftoffs = [knot for knot in schedule.knots if knot.kind == LIFTOFF]
    for knot in liftoffs[1:]:
        certify_later_liftoff(scenario, schedule, knot, points)


def certify_later_liftoff(scenario, schedule, knot, points):
    """Raise `InfeasibleError` when the later liftoff ``knot`` fails for every placement of its chosen footholds
    (module docstring; ``points``: every foothold's point, the chosen ones anywhere on their segments). It
    depends only on the segments of the pads at that liftoff, the lifted leg and the start footholds among
    them (the contact-sequence search caches it by those, `planner.strategy.goal_search`)."""
    terrain, margin = scenario.terrain_model, scenario.robot.foothold_margin
    if not _graph(terrain):
        return
    free = sorted({f for f in knot.footholds if f >= schedule.start_count})
    grids = [np.linspace(margin, terrain.length(schedule.segments[f]) - margin, SCAN_POINTS[len(free)])
             for f in free]
    amounts, least = np.empty([len(g) for g in grids]), None
    for index in itertools.product(*(range(len(g)) for g in grids)):
        placed = points.copy()
        for f, grid, i in zip(free, grids, index):
            placed[f] = terrain.point(schedule.segments[f], grid[i])
        where = ", ".join(f"foothold {f} at s = {grid[i]:.4g} m" for f, grid, i in zip(free, grids, index))
        violation = liftoff_violation(scenario, schedule, knot, placed, strong=False, placed=where)
        if violation is None:
            break                            # a placement passes: no certificate for this liftoff
        amounts[index] = violation.amount
        if least is None or violation.amount < least.amount:
            least = violation
    else:
        jump = max((float(np.abs(np.diff(amounts, axis=axis)).max(initial=0.0)) for axis in range(amounts.ndim)),
                   default=0.0)
        if amounts.min() > 2 * jump + SLACK:
            ranges = "; ".join(f"foothold {f} on segment {schedule.segments[f]}, s in [{g[0]:.4g}, {g[-1]:.4g}] m"
                               for f, g in zip(free, grids))
            raise InfeasibleError(
                f"{_where(scenario, knot)}: for every placement of its chosen footholds ({ranges}; scanned at "
                f"{amounts.size} placements, every one fails by at least {amounts.min():.3g} m, more than twice "
                f"the largest change between neighbours, {jump:.3g} m), e.g. the least violated: {least.message}",
                phase=knot.phase, knot=knot.index, family=FAMILY, violation=float(amounts.min()))


def _graph(terrain):
    """Whether the terrain is a graph of x (the bounds from below need it)."""
    xs = [v[0] for v in terrain.vertices]
    return all(b > a for a, b in zip(xs, xs[1:]))


def _where(scenario, knot):
    return f"swing {knot.swing} liftoff (leg {scenario.gait.leg(knot.swing)} lifts)"


def liftoff_violation(scenario, schedule, knot, points, strong, placed):
    """The `LiftoffViolation` of liftoff ``knot`` with its pads on ``points`` (by foothold), or None.

    ``strong``: also scan the heights for strong equilibrium (stability.equilibrium = "strong");
    ``placed`` says where the pads are, for the message.
    """
    terrain, robot = scenario.terrain_model, scenario.robot
    pads = np.array([points[f] for f in knot.footholds], dtype=float)
    staying = contacts_of(scenario, schedule, points, [knot.footholds[leg] for leg in knot.support])
    p, _ = normal_intersection(staying)
    base_x = (robot.total_mass * p[0] - robot.pad_mass * pads[:, 0].sum()) / robot.base_mass
    base_low, why = _lowest_base(terrain, robot, base_x, pads)
    for leg, (px, py) in enumerate(pads):        # the reach annulus bounds the base from above
        gap = abs(px - base_x)
        if gap > robot.reach[1] + SLACK:
            return LiftoffViolation(gap - robot.reach[1], (
                f"the COM on the two-leg equilibrium line x = {p[0]:.4g} m puts the base at x = {base_x:.4g} m, "
                f"{gap:.4g} m from leg {leg}'s pad at ({px:.3g}, {py:.3g}), beyond robot.reach[1] = "
                f"{robot.reach[1]:g} m ({placed}): no plan exists; change the footholds or the reach"))
        base_high = py + math.sqrt(max(robot.reach[1] ** 2 - gap ** 2, 0.0)) + SLACK
        if base_low > base_high:
            return LiftoffViolation(base_low - base_high, (
                f"on the vertical x = {base_x:.4g} m that the two-leg equilibrium line x = {p[0]:.4g} m gives the "
                f"base, robot.reach[1] = {robot.reach[1]:g} m to leg {leg}'s pad keeps the base below y = "
                f"{base_high:.4g} m, but it must be above y = {base_low:.4g} m ({why}, {placed}): no plan exists; "
                f"change the footholds, the reach or the clearance"))

    def com_y(base_y):
        return (robot.base_mass * base_y + robot.pad_mass * pads[:, 1].sum()) / robot.total_mass

    lowest = com_y(base_low)
    where = f"the COM lies on the two-leg equilibrium line x = {p[0]:.4g} m of the legs that stay"
    base_bound = f"the base must be above y = {base_low:.4g} m ({why}, {placed})"
    because = (f"{base_bound}, which puts the COM at y >= {lowest:.4g} m: no plan exists; change the footholds, the "
               f"robot or the margins")
    tops = _tops(scenario, staying, p)
    for top, condition in tops:
        if lowest > top + SLACK:
            return LiftoffViolation(lowest - top, f"{where}; {condition} needs the COM at or below y = {top:.4g} m "
                                                  f"there, but {because}")
    if strong and scenario.stability.equilibrium == "strong":
        upper = min(top for top, _ in tops)
        verdict = strong_heights(staying, p[0], lowest, upper, _liftoff_radius(robot, p[0], base_x, pads),
                                 scenario.disturbance.vertices()) if lowest <= upper else None
        if verdict is not None and verdict.none:
            return LiftoffViolation(math.inf, (
                f"{where}; strong equilibrium at every box vertex (stability.equilibrium = \"strong\") holds at no "
                f"COM height there between y = {lowest:.4g} m, the lowest the base allows ({base_bound}), and "
                f"y = {upper:.4g} m, above which robust_equilibrium or liftoff_curvature fails (proved by interval "
                f"arithmetic on {verdict.cells} sub-intervals: at every height some box vertex lets a contact "
                f"mode start): no plan exists; change the footholds, the robot or the margins, or plan with "
                f"stability.equilibrium = \"weak\""))
    return None


def _liftoff_radius(robot, x, base_x, pads):
    """The locked body's radius of gyration as a function of the COM height on the vertical ``x`` (floats or
    `models.interval.Interval` heights), the pads on ``pads``; None for a point mass (`Robot.point_mass`)."""
    if robot.point_mass:
        return None

    def radius(y):
        base_y = (robot.total_mass * y - robot.pad_mass * pads[:, 1].sum()) / robot.base_mass
        return interval_sqrt(squared_radius_of_gyration((x, y), (base_x, base_y), [tuple(q) for q in pads],
                                                        robot.base_mass, robot.pad_mass, robot.base_inertia))

    return radius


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
