"""Climb to a goal: choose the target segments and the number of swings (issue 15).

The algorithm, and why (docs/cli.md, "Planning to a goal" has the user's view):

1. The graph (`planner.strategy.graph`): stances on segments linked by swings that pass cheap
   necessary conditions (Rimon et al. Prop. 5.1 on the two legs that stay, Or & Rimon Thm. 1 with their
   friction, reach). Every state reachable in at most ``goal.max_swings`` swings is enumerated; a
   *candidate* is a path from the start to the first state at which every pad can be beyond ``goal.x``.
2. Every swing carries a lower bound of the cost it adds (``goal.swing_cost`` plus a Cauchy-Schwarz
   bound of the pad's smoothness term); the robustness term is bounded below by a constant and sliding by
   0. So a candidate's *lower bound* is at most the cost of any plan on it. The exact least bound from each
   state to the goal (a shortest path on the acyclic graph) is the A* heuristic, so candidates come out in
   non-decreasing lower bound (Hart, Nilsson & Raphael 1968; consistent heuristic).
3. The NLP evaluates them in that order: each candidate is planned like ``climb plan`` with
   ``gait.targets`` set (`planner.strategy.attempts.plan_scenario`, every attempt, the same verification). The
   best verified plan is kept. The search stops when the next lower bound is at least the best cost:
   then no unsolved candidate can be cheaper, and the chosen sequence is the best of the whole graph (up
   to Ipopt's local optima, the same for any evaluation). Or after ``goal.evaluations`` solves: the gap
   ``best cost - next lower bound`` bounds how much better an unsolved candidate could be; it is in the
   plan file and the summary.
4. Two shortcuts keep the solves few. A candidate with a liftoff that `planner.nlp.certificates` certifies
   infeasible is dropped before solving, and so is every candidate through that liftoff's stance (the
   certificate depends on the stance only; for later liftoffs it is the scan with a safety factor that
   `planner.nlp.certificates` describes, as trusted as when `climb plan` reports it after failed attempts). The swing
   at which an earlier candidate's solve
   failed (the phase of its diagnosis, from that stance onto that target) is set aside (``suspect``), and
   so is every candidate that makes it: not a proof - a failed solve proves nothing - so "proved" then
   holds over the candidates not set aside, and the summary says so. On a long climb the candidates of
   nearly equal bound differ in their first swings and share the rest, so one failure late in the climb
   would otherwise cost one solve per variant of the beginning.

Mixed-integer alternative considered (bonmin, bundled with casadi): the segment of each foothold becomes
binaries with big-M disjunctions on the terrain, the number of swings an outer loop, and the NLP is
nonconvex (bilinear torques, the curvature and sliding conditions), so bonmin's branch and bound gives no
bound either (its B-BB is a heuristic on nonconvex problems), each node solves the relaxed multiphase NLP,
and a solution would still have to pass `planner.verify.knots`. The graph search keeps every NLP the one
``climb plan`` solves and verifies, prunes with proven conditions only, and states its own gap.
"""

import heapq
from collections import Counter
import math
import time
from dataclasses import dataclass, field, replace

from planner.base.errors import InfeasibleError, SolverError
from planner.nlp.certificates import certify_later_liftoff, check_first_liftoff
from planner.nlp.initial_guess import foothold_points, new_footholds
from planner.nlp.solve import report_stage
from planner.plan.schedule import LIFTOFF, build_schedule
from planner.strategy.graph import PRUNE_REASONS, TOO_SHORT, Graph

ALGORITHM = "best-first over segment sequences, A* on lower bounds, each candidate solved by the NLP"


@dataclass
class Candidate:
    targets: tuple            # target segment per swing
    legs: tuple               # the leg of each swing
    lower_bound: float        # no plan on this sequence costs less
    status: str = "not solved"   # "planned", "infeasible" (a certificate), "not solved" (no attempt verified)
    cost: float | None = None
    detail: str | None = None    # why it has no plan
    time_s: float = 0.0
    iterations: int = 0
    states: tuple = field(default=(), repr=False)   # the graph states before each swing, then the last
    failed_swings: int | None = None   # not solved: the swings up to the diagnosed phase (`failed_prefix`)

    def to_dict(self):
        return {"targets": list(self.targets), "legs": list(self.legs), "lower_bound": _finite(self.lower_bound),
                "status": self.status, "cost": self.cost, "detail": self.detail, "time_s": self.time_s,
                "iterations": self.iterations}


@dataclass
class SearchRecord:
    """What the search did: stored in the plan file (``search``) and printed by ``climb plan``."""

    goal_x: float
    candidates: list = field(default_factory=list)    # `Candidate`, in evaluation order
    chosen: int | None = None                         # index into candidates
    stop: str = ""                                    # "proved", "budget", "exhausted"
    next_lower_bound: float | None = None             # the least bound of the candidates not solved
    states: int = 0
    pruned: dict = field(default_factory=dict)        # swings refused, by reason
    skipped: list = field(default_factory=list)       # {"segment", "reason", "detail"} of segments never used
    certified: int = 0                                # candidates dropped by a liftoff certificate, not solved
    suspect: int = 0                                  # swings set aside after a failed solve at them
    dead_states: int = 0                              # liftoff states certified infeasible
    graph_time_s: float = 0.0
    time_s: float = 0.0

    @property
    def best(self):
        return None if self.chosen is None else self.candidates[self.chosen]

    @property
    def gap(self):
        """How much cheaper than the chosen plan an unsolved candidate could be (0: proved best)."""
        if self.best is None or self.next_lower_bound is None:
            return 0.0
        return max(0.0, self.best.cost - self.next_lower_bound)

    def to_dict(self):
        return {"algorithm": ALGORITHM, "goal_x": self.goal_x, "chosen": self.chosen, "stop": self.stop,
                "gap": _finite(self.gap), "next_lower_bound": _finite(self.next_lower_bound),
                "states": self.states, "pruned": dict(self.pruned), "certified": self.certified,
                "suspect": self.suspect,
                "dead_states": self.dead_states, "skipped": list(self.skipped),
                "graph_time_s": self.graph_time_s, "time_s": self.time_s,
                "candidates": [c.to_dict() for c in self.candidates]}


def _finite(value):
    return None if value is None or not math.isfinite(value) else value


class SequenceSearch:
    """The graph of one goal scenario, its A* heuristic, and the candidates in non-decreasing lower bound."""

    def __init__(self, scenario):
        self.scenario = scenario
        self.graph = Graph(scenario)
        self.max_swings = scenario.goal.max_swings
        self.states = self._reachable()
        self.to_goal = self._distances_to_goal()
        self.robustness = self.graph.robustness_bound(self.states)
        self.dead, self.alive = {}, set()     # liftoff states certified infeasible (with why), and not
        self.suspect = set()                  # (state, target) swings at which a solve failed

    def _reachable(self):
        """Every state within ``max_swings`` swings of the start (goal states are not expanded)."""
        graph, frontier, seen = self.graph, [self.graph.start], {self.graph.start}
        for _ in range(self.max_swings):
            following = []
            for state in frontier:
                if graph.reached(state):
                    continue
                for swing in graph.swings(state):
                    if swing.state not in seen:
                        seen.add(swing.state)
                        following.append(swing.state)
            frontier = following
        return seen

    def _distances_to_goal(self):
        """The least sum of swing bounds from each reachable state to a goal state (inf: none), by dynamic
        programming on the acyclic graph: every swing raises the sum of the segment indices."""
        distance = {}
        for state in sorted(self.states, key=lambda s: (-sum(s.segments), s.segments, sorted(s.fixed), s.turn)):
            if self.graph.reached(state):
                distance[state] = 0.0
                continue
            distance[state] = min((swing.bound + distance.get(swing.state, math.inf)
                                   for swing in self.graph.swings(state)), default=math.inf)
        return distance

    def candidates(self):
        """Candidate sequences, lazily, in non-decreasing lower bound (A* with the exact heuristic)."""
        start = self.graph.start
        if not math.isfinite(self.to_goal.get(start, math.inf)):
            return
        heap = [(self.to_goal[start], (), 0.0, (), (start,))]
        while heap:
            _, targets, cost, legs, states = heapq.heappop(heap)
            if not self.dead.keys().isdisjoint(states) or any(
                    swing in self.suspect for swing in zip(states, targets)):
                continue               # certified, or set aside after a failed solve, since this was queued
            if self.graph.reached(states[-1]):
                yield Candidate(targets, legs, cost + self.robustness, states=states)
                continue
            if len(targets) == self.max_swings:
                continue
            for swing in self.graph.swings(states[-1]):
                rest = self.to_goal.get(swing.state, math.inf)
                if math.isfinite(rest) and swing.state not in self.dead and (states[-1], swing.target) \
                        not in self.suspect:
                    g = cost + swing.bound
                    heapq.heappush(heap, (g + rest, targets + (swing.target,), g, legs + (swing.leg,),
                                          states + (swing.state,)))

    def certified(self, candidate, scenario):
        """The infeasibility certificate (`planner.nlp.certificates`) of a liftoff of ``candidate`` (whose scenario
        is ``scenario``), or None. A liftoff's certificate depends only on its state, so a certified state is
        dead for every candidate (A* stays exact: removing swings only raises the true distances the heuristic
        bounds)."""
        schedule = build_schedule(scenario)
        points = foothold_points(scenario, schedule, new_footholds(scenario, schedule))
        liftoffs = [knot for knot in schedule.knots if knot.kind == LIFTOFF]
        for j, (knot, state) in enumerate(zip(liftoffs, candidate.states)):
            if state in self.dead:
                return self.dead[state]
            if state in self.alive:
                continue
            try:
                if j == 0:
                    check_first_liftoff(scenario, schedule, points)
                else:
                    certify_later_liftoff(scenario, schedule, knot, points)
            except InfeasibleError as error:
                self.dead[state] = str(error)
                return self.dead[state]
            self.alive.add(state)
        return None

    def skipped_segments(self, chosen):
        """Why each usable segment ahead of the start is on no candidate, or not on the chosen one."""
        used = {s for state in self.states if math.isfinite(self.to_goal.get(state, math.inf)) for s in state.segments}
        front = max(f.segment for f in self.scenario.start)
        rows = []
        for segment in range(front + 1, self.scenario.terrain.segment_count):
            if not self.graph.usable[segment]:
                length = self.scenario.terrain_model.length(segment)
                rows.append({"segment": segment, "reason": TOO_SHORT,
                             "detail": f"{length:.3g} m long; a foothold needs more than 2 x {self.graph.margin:g} m"})
            elif segment not in used:
                refused = self.graph.refused_onto.get(segment, {})
                if self.scenario.terrain_model.vertices[segment][0] >= self.scenario.goal.x:
                    reason, detail = "beyond the goal", ("a sequence ends at its first stance with every pad "
                                                         "beyond the goal, which needs no foothold this far")
                elif refused:
                    reason = max(sorted(refused), key=refused.get)
                    detail = "; ".join(f"{PRUNE_REASONS[r]} ({n} swing(s))" for r, n in sorted(refused.items()))
                else:
                    reason, detail = "unreached", (f"no swing within goal.max_swings = {self.max_swings} reaches it "
                                                   f"on a path to the goal")
                rows.append({"segment": segment, "reason": reason, "detail": detail})
            elif chosen is not None and segment not in chosen:
                rows.append({"segment": segment, "reason": "not chosen",
                             "detail": "on some candidate sequence, not on the chosen one"})
        return rows


def plan_to_goal(scenario, listener, plan_sequence):
    """Search the contact sequence of the goal scenario ``scenario`` (module docstring); the `Outcome` of the
    chosen candidate, its plan carrying the `SearchRecord` (``plan.search``).

    ``plan_sequence(candidate_scenario, listener)`` plans one candidate (`planner.strategy.attempts.plan_scenario`
    passes itself: the search never imports the attempts, which call it for a ``[goal]``). Raises `InfeasibleError`
    when no candidate exists (a proof: every
    sequence fails a necessary condition) or every candidate of the exhausted graph has a certificate, and
    `SolverError` when candidates remain unproven but none was planned.
    """
    began = time.perf_counter()
    report_stage(listener, "building the graph of contact sequences")
    search = SequenceSearch(scenario)
    record = SearchRecord(goal_x=scenario.goal.x, states=len(search.states), pruned=dict(search.graph.pruned),
                          graph_time_s=time.perf_counter() - began)
    outcomes = {}
    record.stop = "exhausted"
    for candidate in search.candidates():
        best = record.best
        if best is not None and candidate.lower_bound >= best.cost:
            record.stop, record.next_lower_bound = "proved", candidate.lower_bound
            break
        if len(record.candidates) == scenario.goal.evaluations:
            record.stop, record.next_lower_bound = "budget", candidate.lower_bound
            break
        candidate_scenario = scenario.with_sequence(candidate.targets)
        if search.certified(candidate, candidate_scenario) is not None:
            record.certified += 1
            continue
        report_stage(listener, f"candidate {len(record.candidates) + 1} of at most {scenario.goal.evaluations}: "
                               f"{len(candidate.targets)} swings onto segments {list(candidate.targets)}")
        outcome = _evaluate(candidate, candidate_scenario, listener, plan_sequence)
        record.candidates.append(candidate)
        if candidate.failed_swings is not None:
            j = candidate.failed_swings - 1
            search.suspect.add((candidate.states[j], candidate.targets[j]))
            record.suspect = len(search.suspect)
        if outcome is not None:
            outcomes[len(record.candidates) - 1] = outcome
            if best is None or candidate.cost < best.cost:
                record.chosen = len(record.candidates) - 1
    chosen = record.best
    record.skipped = search.skipped_segments(None if chosen is None else set(chosen.targets))
    record.dead_states = len(search.dead)
    record.time_s = time.perf_counter() - began
    if chosen is None:
        raise _no_plan(scenario, record)
    outcome = outcomes[record.chosen]
    return replace(outcome, plan=replace(outcome.plan, search=record.to_dict()))


def failed_prefix(diagnosis, swings):
    """How many leading swings hold the phase where a failed solve was diagnosed: swing phases are 1, 3, ...
    (swing j is phase 2 j + 1) and the stance after swing j is phase 2 j + 2. None for the first stance or
    without a diagnosis: the failure then says nothing about a prefix."""
    if diagnosis is None or diagnosis.phase == 0:
        return None
    return min(swings, (diagnosis.phase + 1) // 2)


def _evaluate(candidate, scenario, listener, plan_sequence):
    """Plan one candidate (its scenario ``scenario``); fill its status, cost and detail; its `Outcome` when it has
    a plan."""
    began = time.perf_counter()
    try:
        outcome = plan_sequence(scenario, listener)
    except InfeasibleError as error:       # a certificate: this sequence has no plan
        candidate.status, candidate.detail = "infeasible", str(error)
        candidate.time_s = time.perf_counter() - began
        candidate.iterations = sum(a["iterations"] for a in getattr(error, "attempts", None) or ())
        return None
    candidate.time_s = time.perf_counter() - began
    candidate.iterations = sum(a["iterations"] for a in outcome.attempts)
    if outcome.plan is None:
        diagnosis, error = outcome.failure()
        candidate.status, candidate.detail = "not solved", str(error)
        candidate.failed_swings = failed_prefix(diagnosis, len(candidate.targets))
        return None
    candidate.status, candidate.cost = "planned", outcome.plan.cost
    return outcome


def _skipped_counts(record):
    counts = Counter(row["reason"] for row in record.skipped)
    return ", ".join(f"{n} {reason}" for reason, n in sorted(counts.items())) or "none"


def _no_plan(scenario, record):
    """The error when no candidate was planned: a proof only when the graph was exhausted and every candidate
    it had was certified infeasible."""
    goal = f"x = {scenario.goal.x:g} m"
    if not record.candidates and record.certified:
        return InfeasibleError(f"{scenario.name}: every candidate sequence to the goal {goal} has a liftoff certified "
                               f"infeasible ({record.certified} checked; {record.dead_states} liftoff stances "
                               f"certified, dropping every sequence through them)", family="goal")
    if not record.candidates:
        pruned = ", ".join(f"{n} by {reason}" for reason, n in sorted(record.pruned.items()) if n)
        return InfeasibleError(
            f"{scenario.name}: no sequence of at most goal.max_swings = {scenario.goal.max_swings} swings reaches "
            f"the goal {goal} through stances that pass the necessary conditions ({record.states} states reached; "
            f"swings refused: {pruned or 'none'}); segments skipped: {_skipped_counts(record)}", family="goal")
    first = record.candidates[0]
    tried = len(record.candidates)
    if record.stop == "exhausted" and all(c.status == "infeasible" for c in record.candidates):
        return InfeasibleError(f"{scenario.name}: every one of the {tried} candidate sequences to the goal {goal} "
                               f"is certified infeasible; the first: {first.detail}", family="goal")
    more = ("every candidate of the graph was tried" if record.stop == "exhausted" else
            f"goal.evaluations = {scenario.goal.evaluations} candidates were tried and more remain; raise it")
    return SolverError(f"{scenario.name}: no plan to the goal {goal}: {tried} candidate sequence(s) solved, none "
                       f"verified ({more}); the first, onto segments {list(first.targets)}: {first.detail}")
