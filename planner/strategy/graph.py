"""The graph of contact sequences: stances on terrain segments, linked by swings that pass cheap necessary
conditions (issue 15's contact-sequence search, `planner.strategy.goal_search`).

A *state* is where the three pads are, by segment, and which swing comes next: ``(segments, fixed, turn)``
with ``segments[leg]`` the segment of each leg, ``fixed`` the legs still on their start footholds (whose
points are known) and ``turn`` the position in ``gait.order``. A *swing* moves leg ``gait.leg(turn)`` onto
any segment beyond its own that holds a foothold: in front of the other pads (the 3-2-3 gait of Rimon et al.
Sec. VI-C) or behind the front-most one (often cheaper: a shorter swing). Every swing increases the sum of
the segment indices, so the graph has no cycle. A swing is kept only if these necessary conditions hold;
each one failing proves that no footholds on those segments give a plan:

- ``prop_5_1``: the two legs that stay have normals positively spanning the vertical (Rimon et al.
  Prop. 5.1, `pair_spans_vertical`); the COM is put on their equilibrium line at liftoff (eq. 20).
- ``friction``: the two that stay can cancel the force part of every wrench of the disturbance box
  (Or & Rimon Thm. 1, `pair_force_closure`) - every two-legged knot asks for the robust region.
- ``reach``: after touchdown, every two of the three pads can be within ``2 reach[1]`` of each other
  (the base is within ``reach[1]`` of each pad): segment-to-segment distances (`segment_distance`).

A segment shorter than ``2 foothold_margin`` holds no foothold (``too_short``). Each swing also carries a
lower bound of what it adds to the NLP's cost (`Graph.swing_bound`: the swing's price, the pad's travel over
the terrain, the base's shift between two liftoffs), and a whole sequence a lower bound of its robustness
term (`Graph.robustness_bound`), so the search can rank sequences and bound the cost of those it did not
solve.
"""

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from models.foothold_conditions import force_margin_bound, pair_force_closure, pair_spans_vertical, segment_distance
from models.stability import PARALLEL_TOL

RAY = 1e3   # [m] the vertical half-line above a terrain vertex, as a segment this long (`Graph.pad_travel`)
TOO_SHORT, PROP_5_1, FRICTION, REACH = "too_short", "prop_5_1", "friction", "reach"
PRUNE_REASONS = {
    TOO_SHORT: "shorter than 2 x robot.foothold_margin, so no foothold fits on it",
    PROP_5_1: "the two legs that stay lean the same way, so no equilibrium line exists at liftoff (Rimon et al. "
              "Prop. 5.1)",
    FRICTION: "the two legs that stay cannot cancel every force of the disturbance box with their friction "
              "(Or & Rimon Thm. 1)",
    REACH: "two pads would be more than 2 x robot.reach[1] apart, beyond any base position",
}


@dataclass(frozen=True)
class State:
    segments: tuple     # segment per leg
    fixed: frozenset    # legs still on their start footholds
    turn: int           # index into gait.order of the next swing


@dataclass(frozen=True)
class Swing:
    leg: int
    target: int
    state: State        # the state after touchdown
    bound: float        # lower bound of the cost this swing adds, robustness aside (`Graph.swing_bound`)


class Graph:
    """The swings of a goal scenario (`planner.inputs.scenario.Scenario` with a `Goal`); built lazily, memoised."""

    def __init__(self, scenario):
        self.scenario = scenario
        self.terrain = scenario.terrain_model
        robot = scenario.robot
        self.margin, self.reach = robot.foothold_margin, robot.reach[1]
        self.order = scenario.gait.order
        self.box = scenario.disturbance
        self.goal_x = scenario.goal.x
        self.swing_cost = scenario.goal.swing_cost
        self.smoothness = scenario.cost.smoothness
        self.air_intervals = scenario.knots.swing   # pad intervals from liftoff to touchdown (`planner.plan.schedule`)
        self.liftoff_intervals = scenario.knots.swing + scenario.knots.stance   # from one liftoff to the next
        count = self.terrain.segment_count
        self.usable = tuple(self.terrain.length(i) > 2 * self.margin for i in range(count))
        self.start_points = tuple(self.terrain.point(f.segment, f.s) for f in scenario.start)
        self.pruned = {PROP_5_1: 0, FRICTION: 0, REACH: 0}      # swings refused, by reason
        self.refused_onto = {}       # target segment -> {reason: count} of the swings refused onto it
        self.pair_bounds = {}        # (segment, segment) -> force margin bound of that staying pair
        self._pairs, self._swings, self._weights, self._travel = {}, {}, {}, {}

    @cached_property
    def start(self):
        return State(tuple(f.segment for f in self.scenario.start), frozenset(range(len(self.scenario.start))), 0)

    def extent(self, segment):
        """The part of ``segment`` that can hold a foothold: its ends moved in by the margin, as two points."""
        return self._extents[segment]

    @cached_property
    def _extents(self):
        terrain, margin = self.terrain, self.margin
        return [(terrain.point(i, margin), terrain.point(i, terrain.length(i) - margin)) if usable else None
                for i, usable in enumerate(self.usable)]

    def _region(self, state, leg):
        """Where leg ``leg`` of ``state`` can be: its start point, or the usable part of its segment."""
        if leg in state.fixed:
            point = self.start_points[leg]
            return point, point
        return self.extent(state.segments[leg])

    def reached(self, state):
        """Whether every pad of ``state`` can be at x >= goal.x (the goal of `planner.inputs.scenario.Goal`)."""
        return all(max(p[0] for p in self._region(state, leg)) >= self.goal_x for leg in range(len(state.segments)))

    def _pair_fails(self, a, b):
        """The reason (`PROP_5_1`, `FRICTION`) why legs on segments ``a``, ``b`` cannot stay while one swings."""
        key = (min(a, b), max(a, b))
        if key not in self._pairs:
            slopes, mus = (self.terrain.angle(a), self.terrain.angle(b)), (self.terrain.mu(a), self.terrain.mu(b))
            reason = None
            if not pair_spans_vertical(*slopes):
                reason = PROP_5_1
            elif not pair_force_closure(slopes[0], mus[0], slopes[1], mus[1], self.box):
                reason = FRICTION
            else:
                self.pair_bounds[key] = force_margin_bound(slopes, mus)
            self._pairs[key] = reason
        return self._pairs[key]

    def _apart(self, region_a, region_b):
        return segment_distance(*region_a, *region_b)

    def swings(self, state):
        """The swings out of ``state`` that pass the necessary conditions (memoised)."""
        if state not in self._swings:
            self._swings[state] = list(self._expand(state))
        return self._swings[state]

    def _expand(self, state):
        leg = self.order[state.turn % len(self.order)]
        staying = [other for other in range(len(state.segments)) if other != leg]
        reason = self._pair_fails(*(state.segments[o] for o in staying))
        targets = [t for t in range(state.segments[leg] + 1, self.terrain.segment_count) if self.usable[t]]
        if reason is not None:
            self._refuse(reason, targets)
            return
        regions = {o: self._region(state, o) for o in staying}
        if self._apart(regions[staying[0]], regions[staying[1]]) > 2 * self.reach:
            self._refuse(REACH, targets)
            return
        old = self._region(state, leg)
        for target in targets:
            region = self.extent(target)
            if any(self._apart(regions[o], region) > 2 * self.reach for o in staying):
                self._refuse(REACH, [target])
                if min(p[0] for p in region) > min(
                        max(q[0] for q in r) for r in regions.values()) + 2 * self.reach:
                    self._refuse(REACH, targets[targets.index(target) + 1:])
                    break               # every later target is further right still
                continue
            segments = tuple(target if o == leg else s for o, s in enumerate(state.segments))
            after = State(segments, state.fixed - {leg}, (state.turn + 1) % len(self.order))
            yield Swing(leg, target, after, self.swing_bound(state, after, old, region))

    def _refuse(self, reason, targets):
        self.pruned[reason] += len(targets)
        for target in targets:
            counts = self.refused_onto.setdefault(target, {})
            counts[reason] = counts.get(reason, 0) + 1

    def swing_bound(self, state, after, old, new):
        """A lower bound of the cost the swing from ``state`` to ``after`` adds, robustness aside (bounded by
        `robustness_bound`, sliding by 0): ``goal.swing_cost`` plus the smoothness weight times the pad's and the
        base's parts. Over ``n`` intervals ``sum |step|^2 >= d^2 / n`` for a total displacement ``d``
        (Cauchy-Schwarz). The pad goes from its old foothold (region ``old``) to the new one (``new``) in
        ``knots.swing`` intervals, at least `pad_travel`; the base goes from this liftoff to the next in
        ``knots.swing + knots.stance`` intervals, at least `base_shift`."""
        leg = self.order[state.turn % len(self.order)]
        key = (("start", leg) if leg in state.fixed else state.segments[leg], after.segments[leg])
        if key not in self._travel:
            self._travel[key] = self.pad_travel(old, new)
        pad, base = self._travel[key], self.base_shift(state, after)
        return self.swing_cost + self.smoothness * (pad * pad / self.air_intervals
                                                    + base * base / self.liftoff_intervals)

    def pad_travel(self, old, new):
        """[m] a lower bound of the length of the swinging pad's path from region ``old`` to region ``new``: their
        distance, and, for a terrain vertex between them, the distance from ``old`` to the vertical half-line
        above the vertex plus the distance from it to ``new``. The path stays above the terrain (the pad
        clearance holds along the motion between knots, and the terrain is a graph of x on a goal scenario), so
        it crosses that vertical at or above the vertex: over a ridge the bound rises with the ridge."""
        travel = segment_distance(*old, *new)
        left, right = max(old[0][0], old[1][0]), min(new[0][0], new[1][0])
        for vx, vy in self.terrain.vertices:
            if left < vx < right:
                ray = ((vx, vy), (vx, vy + RAY))
                travel = max(travel, segment_distance(*old, *ray) + segment_distance(*ray, *new))
        return travel

    def base_shift(self, state, after):
        """[m] a lower bound of |dx| of the base from the liftoff of ``state`` to the liftoff of ``after`` (0 when
        ``after`` reaches the goal: no liftoff follows). At a liftoff the COM is on the vertical through ``p``,
        the intersection of the normal lines of the two legs that stay (eq. 20), so the base's x is
        ``(M p_x - m_pad sum pad_x) / m_base`` (the lifted pad still on its foothold), linear in the pads'
        points (`_liftoff_weights`). The difference of the two liftoffs, which share the footholds of the legs
        that did not swing, is then affine in the arc parameters, each on its interval: its least absolute
        value is at an end of its range, or 0 when the range holds 0."""
        if self.reached(after):
            return 0.0
        first, second = self._liftoff_weights(state), self._liftoff_weights(after)
        if first is None or second is None:
            return 0.0
        leg = self.order[state.turn % len(self.order)]
        terms = [(second[o] - first[o], self._region(state, o)) for o in range(len(state.segments)) if o != leg]
        terms += [(-first[leg], self._region(state, leg)), (second[leg], self.extent(after.segments[leg]))]
        low = high = 0.0
        for weight, (start, end) in terms:      # the pad at start + u (end - start), u in [0, 1]
            slope = weight @ (np.asarray(end) - np.asarray(start))
            low += weight @ start + min(slope, 0.0)
            high += weight @ start + max(slope, 0.0)
        return 0.0 if low <= 0.0 <= high else min(abs(low), abs(high))

    def _liftoff_weights(self, state):
        """``w`` (legs, 2) with the base's x at the liftoff of ``state`` equal to ``sum_leg w[leg] . pad[leg]``, or
        None when the two legs that stay have parallel normals (memoised). The normal lines of the staying pads
        ``a`` and ``b`` meet at ``p = a + t n_a``, ``t = ((b - a) x n_b) / (n_a x n_b)``: ``p_x`` is linear in
        the two points."""
        key = (state.segments, state.turn)
        if key not in self._weights:
            lifted = self.order[state.turn % len(self.order)]
            a, b = (o for o in range(len(state.segments)) if o != lifted)
            na, nb = (np.asarray(self.terrain.normal(state.segments[o]), dtype=float) for o in (a, b))
            det = na[0] * nb[1] - na[1] * nb[0]
            weights = None
            if abs(det) > PARALLEL_TOL:
                robot = self.scenario.robot
                along = na[0] / det * np.array([nb[1], -nb[0]])      # the gradient of t n_a,x in b (minus it in a)
                weights = np.tile([-robot.pad_mass, 0.0], (len(state.segments), 1))
                weights[a] += robot.total_mass * (np.array([1.0, 0.0]) - along)
                weights[b] += robot.total_mass * along
                weights /= robot.base_mass
            self._weights[key] = weights
        return self._weights[key]

    def stance_bound(self, state):
        """`force_margin_bound` of the three contacts of ``state``: a bound of sigma at its three-legged knots."""
        segments = state.segments
        return force_margin_bound([self.terrain.angle(s) for s in segments], [self.terrain.mu(s) for s in segments])

    def least_robustness(self, states):
        """A lower bound of the weighted robustness term over every sequence through ``states`` (any subset of
        the graph), the same for all: ``-w`` times the largest sigma bound of a staying pair or a stance
        (`force_margin_bound`; -inf when one is infinite, since the pads may then squeeze). The A* heuristic
        adds it; `robustness_bound` is the tighter bound of one sequence."""
        weight = self.scenario.cost.robustness
        if weight == 0.0:
            return 0.0
        sigma = max([*self.pair_bounds.values(), *(self.stance_bound(s) for s in states)], default=0.0)
        return -math.inf if math.isinf(sigma) else -weight * sigma

    def robustness_bound(self, states):
        """A lower bound of the weighted robustness term, ``-w mean_k sigma_k``, of the sequence through ``states``
        (the stance before each swing, then the last): each three-legged knot's force margin is at most the
        bound of its stance, each two-legged knot's (liftoff and air knots) the bound of the pair that stays
        (`force_margin_bound`); -inf when one of them is infinite."""
        weight = self.scenario.cost.robustness
        if weight == 0.0:
            return 0.0
        knots = self.scenario.knots
        total, count = 0.0, 0
        for j, state in enumerate(states):
            total += knots.stance * self.stance_bound(state)
            count += knots.stance
            if j + 1 < len(states):
                lifted = self.order[state.turn % len(self.order)]
                a, b = (state.segments[o] for o in range(len(state.segments)) if o != lifted)
                total += knots.swing * self.pair_bounds[(min(a, b), max(a, b))]
                count += knots.swing
        return -math.inf if math.isinf(total) else -weight * total / count
