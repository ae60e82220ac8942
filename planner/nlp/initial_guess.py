"""The default initial guess: a COM path through the stability regions of the gait (Sec. VI-C).

Footholds: the start footholds and the middle of every target segment (of its
larger free part when another pad stands on it). The COM then follows the
paper's recipe:

- in a stance phase it moves on a straight line from where it is (the middle of
  the first three-leg strip, `models.stability.stable_region`, at the start) to
  the liftoff point: the two-leg equilibrium line ``x = p_x`` of the legs that
  stay, NOMINAL_HEIGHT above the mean foothold, lowered if needed below the top
  ``y_max`` of the stable half-line (eq. 20) by the kappa margin plus
  SLIDING_ROOM for the sliding cone;
- while the leg swings (and at touchdown) the COM stays at its liftoff value: the
  base moves against the pad, so the guess predicts no sliding at all;
- the final stance moves it to the middle of the last three-leg strip.

The base follows from the COM and the pads, raised (with the COM) where that puts it less than
``robot.base_clearance`` above the terrain under it. The swinging pad lifts off along
its old segment's normal to the pad clearance plus ARC_HEIGHT, travels on the
straight line to the same point above its new foothold, raised above the highest
terrain of its neighbouring intervals, and comes down along the new segment's
normal: its first and last intervals then share their segment's half-plane, so
the clearance rows chosen here (`planner.nlp.solve.structure_of`) are right for the
motion between knots. Forces are the least-norm solution of eq. (1) at each box
vertex (from the twin, which is linear in them), also for the two legs that carry
the touchdown instant, floored at FORCE_FLOOR so that Ipopt starts inside the
bounds; ``sigma`` starts at 0.

Measured on the shipped scenarios (Ipopt iterations from this guess, adaptive
barrier, AMD ordering): zigzag_30 31, rough_slope 39, stairs 36, ledge 56, long_zigzag 32. Without
the raised base, ledge took 181 (its guess put the base 5 mm over the top of its wall); ledge is the
sensitive one: a guess height of 0.55 or 0.65 m instead of 0.6 takes it to 249 or 176. A half-sine pad arc with
uniformly spaced abscissae put its first air knot over the next segment, across a
ridge from the old foothold, which the knot-only plans never noticed. Two further
alternatives were tried and rejected before the checks between knots: all
multipliers at a constant 0.1 (ledge stops at the 500-iteration limit), and a
base that stays still while the leg swings, so the COM follows the pad (ledge
stops at the limit too; long_zigzag lands in another local optimum). The guess costs a few ms, so no feasibility pre-solve or homotopy is
needed. The NLP is not convex: another guess can end in another local optimum;
the golden costs are those reached from this one.
"""

import functools
from dataclasses import dataclass

import casadi as ca
import numpy as np

from models import Contact
from models.contact import check_contacts
from models.equilibrium import equilibrium_residual_function
from models.stability import kappa_G_function, multipliers_function, stable_region

from planner.plan.schedule import LIFTOFF, STANCE

NOMINAL_HEIGHT = 0.6   # [m] COM above the mean foothold (before the y_max cap)
SLIDING_ROOM = 0.5     # [m] kept between the COM and y_max at liftoff, for the sliding cone
ARC_HEIGHT = 0.15      # [m] extra lift of the swinging pad above pad_clearance
FORCE_FLOOR = 0.02     # [-] smallest initial cone-edge multiplier (weight-relative)


@dataclass(frozen=True)
class Guess:
    """Initial values of the decision variables, knot-indexed; plain numpy."""

    foothold_s: np.ndarray    # (new footholds,) [m]
    base: np.ndarray          # (knots, 2) [m]
    air: np.ndarray           # (air knots, 2) [m]
    com: np.ndarray           # (knots, 2) [m] the COM path the guess is built from
    forces: tuple             # per knot: (2k, 4) cone-edge multipliers, weight-relative
    touchdown_forces: dict    # touchdown knot -> (4, 4) multipliers of the two legs that carried the swing
    sigma: np.ndarray         # (knots,)


def foothold_points(scenario, schedule, new_s):
    """(footholds, 2) contact points [m] of the start footholds and of the new ones at ``new_s``."""
    terrain = scenario.terrain_model
    s_values = [f.s for f in scenario.start] + list(new_s)
    return np.array([terrain.point(seg, s) for seg, s in zip(schedule.segments, s_values)])


def contacts_of(scenario, schedule, points, footholds):
    """`models.contact.Contacts` of each foothold index in ``footholds`` (straight segments, kappa_A = 0), validated
    here
    once for every model function they are passed to."""
    terrain = scenario.terrain_model
    return check_contacts([Contact(point=tuple(points[f]), normal=terrain.normal(schedule.segments[f]),
                                   mu=terrain.mu(schedule.segments[f]), pad_curvature=scenario.robot.pad_curvature)
                           for f in footholds])


def initial_guess(scenario, schedule, height=NOMINAL_HEIGHT, foothold_fraction=0.5):
    """The `Guess` of ``scenario`` laid out on ``schedule``, the COM ``height`` [m] above the mean foothold
    (before the cap below the stable half-line), the new footholds ``foothold_fraction`` along their free
    segments (`new_footholds`); the defaults are the default guess."""
    robot = scenario.robot
    new_s = new_footholds(scenario, schedule, foothold_fraction)
    points = foothold_points(scenario, schedule, new_s)
    knots = schedule.knots
    com = np.zeros((len(knots), 2))
    waypoints = _com_waypoints(scenario, schedule, points, height)
    for phase in schedule.phases:
        ids = phase.knots
        start, end = waypoints[ids[0]], waypoints[ids[-1]]
        # before a liftoff the last stance knot stops short of the line (lambda > 0 there)
        steps = len(ids) if _before_liftoff(schedule, ids[-1]) else len(ids) - 1
        for i, k in enumerate(ids):
            com[k] = start + (i / steps) * (end - start) if phase.kind == STANCE else start
    air = np.zeros((schedule.air_count, 2))
    pads = np.zeros((len(knots), robot.legs, 2))
    for k, knot in enumerate(knots):
        for leg, foothold in enumerate(knot.footholds):
            if foothold is not None:
                pads[k, leg] = points[foothold]
        if knot.air is not None:
            air[knot.air] = _arc_point(scenario, schedule, points, knot)
            pads[k, knot.lifted_leg] = air[knot.air]
    base = (robot.total_mass * com - robot.pad_mass * pads.sum(axis=1)) / robot.base_mass
    # no base in the ground: where the COM path puts it below robot.base_clearance over the terrain under it (the
    # ledge's wall), raise it to that height, and the COM with it
    terrain = scenario.terrain_model
    lift = np.maximum([terrain.height(x) + robot.base_clearance - y for x, y in base], 0.0)
    base[:, 1] += lift
    com[:, 1] += lift * robot.base_mass / robot.total_mass
    touchdowns = [k for k, knot in enumerate(knots) if knot.touchdown]
    stances = ([([knot.footholds[leg] for leg in knot.support], com[k]) for k, knot in enumerate(knots)]
               + [(carried_footholds(schedule, knots[k]), com[k]) for k in touchdowns])
    forces = _forces(scenario, schedule, points, stances)
    touchdown_forces = dict(zip(touchdowns, forces[len(knots):]))
    forces = tuple(forces[:len(knots)])
    return Guess(foothold_s=new_s, base=base, air=air, com=com, forces=forces, touchdown_forces=touchdown_forces,
                 sigma=np.zeros(len(knots)))


def carried_footholds(schedule, knot):
    """Footholds of the legs that carried the swing a touchdown ``knot`` ends."""
    swing_leg = schedule.swings[knot.swing][0]
    return [knot.footholds[leg] for leg in knot.support if leg != swing_leg]


def new_footholds(scenario, schedule, fraction=0.5):
    """Arc parameter of every new foothold: ``fraction`` of the way along its segment (the middle by default),
    or along the larger free part of it when another pad stands on that segment at touchdown."""
    terrain = scenario.terrain_model
    s_values = [f.s for f in scenario.start]
    for swing, (leg, foothold) in enumerate(schedule.swings):
        segment = schedule.segments[foothold]
        length = terrain.length(segment)
        touchdown = next(k for k in schedule.knots if k.touchdown and k.swing == swing)
        taken = [s_values[f] for other, f in enumerate(touchdown.footholds)
                 if other != leg and schedule.segments[f] == segment]
        if taken:
            # in this form the default fraction 0.5 gives the middle to the last bit (ledge's optimum depends on it)
            s = fraction * taken[0] if taken[0] > length / 2 else (1 - fraction) * taken[0] + fraction * length
        else:
            s = fraction * length
        s_values.append(s)
    return np.array(s_values[schedule.start_count:])


def _before_liftoff(schedule, k):
    return k + 1 < len(schedule.knots) and schedule.knots[k + 1].kind == LIFTOFF


def _com_waypoints(scenario, schedule, points, height):
    """COM at the end points of every phase: ``{knot id: com}`` for phase first and last knots."""
    knots = schedule.knots
    waypoints = {}
    current = None
    for phase in schedule.phases:
        first, last = phase.knots[0], phase.knots[-1]
        if phase.kind == STANCE:
            begin = current if current is not None else _strip_middle(scenario, schedule, points, knots[first], height)
            nxt = last + 1
            end = (_liftoff_com(scenario, schedule, points, knots[nxt], height) if nxt < len(knots)
                   else _strip_middle(scenario, schedule, points, knots[last], height))
            waypoints[first], waypoints[last] = begin, end
            current = end
        else:
            waypoints[first] = waypoints[last] = current
    return waypoints


def _mean_height(points, knot):
    return float(np.mean([points[f][1] for f in knot.footholds if f is not None]))


def _strip_middle(scenario, schedule, points, knot, height):
    """Middle of the three-leg stable strip of ``knot``'s footholds, ``height`` above their mean."""
    region = stable_region(contacts_of(scenario, schedule, points, knot.footholds))
    lo, hi = region.x_interval
    xs = [points[f][0] for f in knot.footholds]
    lo, hi = max(lo, min(xs)), min(hi, max(xs))
    return np.array([0.5 * (lo + hi), _mean_height(points, knot) + height])


def _liftoff_com(scenario, schedule, points, knot, height):
    """On the two-leg equilibrium line, ``height`` above the mean foothold, capped below the stable half-line."""
    support = [knot.footholds[leg] for leg in knot.support]
    xs = np.array([points[f] for f in support]).T
    normals = np.array([scenario.terrain_model.normal(schedule.segments[f]) for f in support]).T
    trial = np.array([0.0, _mean_height(points, knot) + height])
    _, line_x = multipliers_function(2)(xs, normals, trial)
    curvature = np.full((1, 2), scenario.robot.pad_curvature)
    _, _, _, y_max = kappa_G_function()(xs, normals, curvature, np.zeros((1, 2)), trial)
    capped = min(trial[1], float(y_max) - scenario.stability.kappa_margin - SLIDING_ROOM)
    return np.array([float(line_x), capped])


def _arc_point(scenario, schedule, points, knot):
    """The swinging pad at ``knot``: lifted off its old foothold along that segment's normal, put down on the
    new one along its normal, and in between on the straight line joining those two lifted points, raised
    above the highest terrain on its neighbouring intervals."""
    terrain = scenario.terrain_model
    swing = knot.swing
    leg, new = schedule.swings[swing]
    old = schedule.knots[schedule.liftoff_knot(swing)].footholds[leg]
    lift = scenario.robot.pad_clearance + ARC_HEIGHT
    air = scenario.knots.swing - 1
    ends = [np.asarray(points[f]) + lift * np.asarray(terrain.normal(schedule.segments[f])) for f in (old, new)]
    if air == 1:
        ends = [np.asarray(points[old]), np.asarray(points[new])]
    t = 0.5 if air == 1 else (knot.index - 1) / (air - 1)
    point = (1.0 - t) * ends[0] + t * ends[1]
    if 0 < t < 1:
        step = abs(ends[1][0] - ends[0][0]) / max(air - 1, 2)
        point[1] = max(point[1], _highest(terrain, point[0] - step, point[0] + step) + lift)
    return point


def _highest(terrain, lo, hi):
    """[m] the highest terrain point with abscissa in [lo, hi] (clipped to the terrain's span)."""
    xs = terrain.vertices[:, 0]
    lo, hi = max(lo, xs.min()), min(hi, xs.max())
    inside = terrain.vertices[(xs >= lo) & (xs <= hi), 1]
    return max([terrain.height(lo), terrain.height(hi), *inside])


def _forces(scenario, schedule, points, stances):
    """Least-norm cone-edge multipliers of eq. (1), per box vertex (2k, 4), floored at FORCE_FLOOR, of every stance
    ``(footholds, com)`` of ``stances``; the stances of one size in one evaluation of the linear twin."""
    terrain = scenario.terrain_model
    wrenches = np.array([[w.force[0], w.force[1], w.torque] for w in scenario.disturbance.vertices()]).T
    out = [None] * len(stances)
    by_size = {}
    for i, (support, _) in enumerate(stances):
        by_size.setdefault(len(support), []).append(i)
    for k, members in by_size.items():
        footholds = [f for i in members for f in stances[i][0]]
        xs = points[footholds].T                                                          # (2, k n)
        normals = np.array([terrain.normal(schedule.segments[f]) for f in footholds]).T
        mu = np.array([[terrain.mu(schedule.segments[f]) for f in footholds]])
        coms = np.array([stances[i][1] for i in members]).T
        repeat = np.repeat(np.arange(len(members)), wrenches.shape[1])                    # every stance x vertex
        columns = np.concatenate([np.arange(k) + k * j for j in repeat])
        calls = len(repeat)
        matrix, offset = (np.array(v) for v in _linearised_residual(k).map(calls)(
            xs[:, columns], normals[:, columns], mu[:, columns], coms[:, repeat], np.tile(wrenches, len(members))))
        matrices = matrix.reshape(3, calls, 2 * k).transpose(1, 0, 2)                    # (calls, 3, 2k)
        least = np.einsum("nij,nj->ni", np.linalg.pinv(matrices), -offset.T)               # (calls, 2k)
        least = np.maximum(least, FORCE_FLOOR).reshape(len(members), wrenches.shape[1], 2 * k)
        for i, values in zip(members, least):
            out[i] = values.T
    return out


@functools.lru_cache(maxsize=None)
def _linearised_residual(k):
    """The residual of eq. (1) is linear in the multipliers: (matrix, residual at zero) from the twin."""
    twin = equilibrium_residual_function(k)
    inputs = [ca.SX.sym(twin.name_in(i), twin.sparsity_in(i)) for i in range(twin.n_in())]
    residual = twin(*inputs)
    forces = inputs[4]
    zero = ca.substitute(residual, forces, ca.DM.zeros(forces.shape))
    return ca.Function("linearised_residual", inputs[:4] + inputs[5:], [ca.jacobian(residual, forces), zero])
