"""The graph of contact sequences: stances on terrain segments, linked by swings that pass cheap necessary
conditions (issue 15's contact-sequence search, `planner.strategy.goal_search`).

A *state* is where the three pads are, by segment, and which swing comes next: ``(segments, fixed, turn)``
with ``segments[leg]`` the segment of each leg, ``fixed`` the legs still on their start footholds (whose
points are known) and ``turn`` the position in ``gait.order``. A *swing* moves leg ``gait.leg(turn)`` onto
a target segment at or beyond the front-most one (the 3-2-3 gait of Rimon et al. Sec. VI-C: the swinging
leg goes to the front) and beyond its own, so every swing increases the sum of the segment indices and the
graph has no cycle. A swing is kept only if these necessary conditions hold; each one failing proves that
no footholds on those segments give a plan:

- ``prop_5_1``: the two legs that stay have normals positively spanning the vertical (Rimon et al.
  Prop. 5.1, `pair_spans_vertical`); the COM is put on their equilibrium line at liftoff (eq. 20).
- ``friction``: the two that stay can cancel the force part of every wrench of the disturbance box
  (Or & Rimon Thm. 1, `pair_force_closure`) - every two-legged knot asks for the robust region.
- ``reach``: after touchdown, every two of the three pads can be within ``2 reach[1]`` of each other
  (the base is within ``reach[1]`` of each pad): segment-to-segment distances (`segment_distance`).

A segment shorter than ``2 foothold_margin`` holds no foothold (``too_short``). Each swing also carries a
lower bound of what it adds to the NLP's cost (`Graph.swing_bound`), so the search can rank sequences and
bound the cost of those it did not solve.
"""

import math
from dataclasses import dataclass
from functools import cached_property

from models.foothold_conditions import force_margin_bound, pair_force_closure, pair_spans_vertical, segment_distance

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
    bound: float        # lower bound of the cost this swing adds (`Graph.swing_bound`)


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
        count = self.terrain.segment_count
        self.usable = tuple(self.terrain.length(i) > 2 * self.margin for i in range(count))
        self.start_points = tuple(self.terrain.point(f.segment, f.s) for f in scenario.start)
        self.pruned = {PROP_5_1: 0, FRICTION: 0, REACH: 0}      # swings refused, by reason
        self.refused_onto = {}       # target segment -> {reason: count} of the swings refused onto it
        self.pair_bounds = {}        # (segment, segment) -> force margin bound of that staying pair
        self._pairs, self._swings = {}, {}

    @cached_property
    def start(self):
        return State(tuple(f.segment for f in self.scenario.start), frozenset(range(len(self.scenario.start))), 0)

    def extent(self, segment):
        """The part of ``segment`` that can hold a foothold: its ends moved in by the margin, as two points."""
        length = self.terrain.length(segment)
        return self.terrain.point(segment, self.margin), self.terrain.point(segment, length - self.margin)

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
        first = max(max(state.segments), state.segments[leg] + 1)
        targets = [t for t in range(first, self.terrain.segment_count) if self.usable[t]]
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
            yield Swing(leg, target, after, self.swing_bound(old, region))

    def _refuse(self, reason, targets):
        self.pruned[reason] += len(targets)
        for target in targets:
            counts = self.refused_onto.setdefault(target, {})
            counts[reason] = counts.get(reason, 0) + 1

    def swing_bound(self, old, new):
        """A lower bound of the cost one swing adds: ``goal.swing_cost`` plus its smoothness term. The pad goes
        from its old foothold (region ``old``) to the new one (region ``new``) in ``knots.swing`` steps, and
        ``sum |step|^2 >= d^2 / steps`` for a total displacement ``d`` (Cauchy-Schwarz); ``d`` is at least the
        distance between the two regions. Robustness and sliding are bounded in `Graph.robustness_bound`
        and by 0."""
        d = segment_distance(*old, *new)
        return self.swing_cost + self.smoothness * d * d / self.air_intervals

    def stance_bound(self, state):
        """`force_margin_bound` of the three contacts of ``state``: a bound of sigma at its three-legged knots."""
        segments = state.segments
        return force_margin_bound([self.terrain.angle(s) for s in segments], [self.terrain.mu(s) for s in segments])

    def robustness_bound(self, states):
        """A lower bound of the weighted robustness term, ``-w max sigma``, over every sequence through
        ``states``: a two-legged knot's force margin is at most the bound of the pair that stays, a
        three-legged knot's the bound of its stance (`force_margin_bound`; infinite when a cone edge points
        down, since the pads may then squeeze). -inf when any bound is infinite."""
        weight = self.scenario.cost.robustness
        if weight == 0.0:
            return 0.0
        sigma = max([*self.pair_bounds.values(), *(self.stance_bound(s) for s in states)], default=0.0)
        return -math.inf if math.isinf(sigma) else -weight * sigma
