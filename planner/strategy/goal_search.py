"""Climb to a goal: choose the target segments and the number of swings (issue 15).

The algorithm, and why (docs/cli.md, "Planning to a goal" has the user's view):

1. The search space (stated there too): swing j moves leg ``gait.leg(j)`` onto any
   segment beyond its own that holds a foothold (longer than twice the foothold margin), in front of the
   other pads or behind the front-most one; a sequence ends at its first stance where every pad can be at
   x >= ``goal.x``, after at most ``goal.max_swings`` swings. The graph (`planner.strategy.graph`) holds
   every such sequence except those a necessary condition refuses, each refusal a proof (Rimon et al.
   Prop. 5.1 on the two legs that stay, Or & Rimon Thm. 1 with their friction, reach); a *candidate* is a
   path from the start to a goal stance.
2. Every swing carries a lower bound of the cost it adds (``goal.swing_cost``, Cauchy-Schwarz bounds of
   the smoothness of the pad's path over the terrain and of the base's shift between liftoffs), and every
   candidate a lower bound of its robustness term from the force margins its stances allow; sliding is
   bounded by 0. So a candidate's *lower bound* is at most the cost of any plan on it. The exact least
   bound from each state to the goal (a shortest path on the acyclic graph, with the graph-wide robustness
   bound) is the A* heuristic, and a candidate reaching the goal goes back into the queue with its own,
   larger robustness bound, so candidates come out in non-decreasing lower bound (Hart, Nilsson & Raphael
   1968; consistent heuristic).
3. The NLP evaluates them in that order (`planner.strategy.evaluate`): first exactly like ``climb plan``
   with ``gait.targets`` set (``plan_sequence``, `planner.strategy.attempts.plan_scenario`); a candidate without
   a plan and without a certificate is retried (the other attempts, then a warm start from its neighbour's
   solution) and, when that fails too, stays *open*: not ruled out, listed by the summary, its lower bound kept
   in the gap. The best verified plan is kept. The search stops when the next lower bound is at least the best
   cost, or when the queue is empty: the chosen sequence is then the best of the stated space (up to Ipopt's
   local optima, the same for any evaluation) when no open candidate has a lower bound below its cost, and the
   gap says by how much an open one could be cheaper otherwise. Or after ``goal.evaluations`` candidates: the
   gap then counts the next lower bound too. It is in the plan file and the summary.
4. A candidate with a liftoff that `planner.nlp.certificates` certifies infeasible is dropped before solving,
   and so is every candidate through that liftoff's stance (the certificate depends on the stance only; for
   later liftoffs it is the scan with a safety factor that `planner.nlp.certificates` describes, as trusted as
   when `climb plan` reports it after failed attempts).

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
from planner.strategy.evaluate import evaluate
from planner.strategy.graph import PRUNE_REASONS, TOO_SHORT, Graph

ALGORITHM = "best-first over segment sequences, A* on lower bounds, each candidate solved by the NLP"


@dataclass
class Candidate:
    targets: tuple            # target segment per swing
    legs: tuple               # the leg of each swing
    lower_bound: float        # no plan on this sequence costs less
    status: str = "not solved"   # "planned", "infeasible" (a certificate), "not solved" (no attempt verified)
    cost: float | None = None
    detail: str | None = None    # why it has no plan, or why its plan is only feasible
    time_s: float = 0.0
    iterations: int = 0
    solves: int = 0              # NLP solves (attempts) made for it
    states: tuple = field(default=(), repr=False)   # the graph states before each swing, then the last

    def to_dict(self):
        return {"targets": list(self.targets), "legs": list(self.legs), "lower_bound": _finite(self.lower_bound),
                "status": self.status, "cost": self.cost, "detail": self.detail, "time_s": self.time_s,
                "iterations": self.iterations, "solves": self.solves}


@dataclass
class SearchRecord:
    """What the search did: stored in the plan file (``search``) and printed by ``climb plan``."""

    goal_x: float
    candidates: list = field(default_factory=list)    # `Candidate`, in evaluation order
    chosen: int | None = None                         # index into candidates
    stop: str = ""                                    # "proved", "exhausted", "open", "budget" (`explain.STOPS`)
    next_lower_bound: float | None = None             # the least bound of the candidates not solved
    states: int = 0
    pruned: dict = field(default_factory=dict)        # swings refused, by reason
    skipped: list = field(default_factory=list)       # {"segment", "reason", "detail"} of segments never used
    certified: int = 0                                # candidates dropped by a liftoff certificate, not solved
    dead_states: int = 0                              # liftoff states certified infeasible
    graph_time_s: float = 0.0
    time_s: float = 0.0

    @property
    def best(self):
        return None if self.chosen is None else self.candidates[self.chosen]

    @property
    def open(self):
        """Indices of the candidates solved without a plan and without a certificate, of lower bound below the
        chosen cost (all of them without a chosen plan): not ruled out."""
        cost = math.inf if self.best is None else self.best.cost
        return [i for i, c in enumerate(self.candidates) if c.status == "not solved" and c.lower_bound < cost]

    @property
    def gap(self):
        """How much cheaper than the chosen plan a candidate not ruled out could be: an open one, or (after the
        budget) one never solved. 0: the chosen plan is the best of the stated space."""
        if self.best is None:
            return None
        bounds = [self.candidates[i].lower_bound for i in self.open]
        if self.stop == "budget":
            bounds.append(self.next_lower_bound)
        return max([0.0, *(self.best.cost - b for b in bounds if b is not None)])

    @property
    def solves(self):
        """NLP solves made, over every candidate."""
        return sum(c.solves for c in self.candidates)

    def to_dict(self):
        return {"algorithm": ALGORITHM, "goal_x": self.goal_x, "chosen": self.chosen, "stop": self.stop,
                "gap": _finite(self.gap), "next_lower_bound": _finite(self.next_lower_bound),
                "open": self.open, "solves": self.solves,
                "states": self.states, "pruned": dict(self.pruned), "certified": self.certified,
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
        self.robustness = self.graph.least_robustness(self.states)
        self.dead, self.alive = {}, set()     # liftoff states certified infeasible (with why), and not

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
        """Candidate sequences, lazily, in non-decreasing lower bound (A* with the exact heuristic; a path that
        reaches the goal is queued again with its own robustness bound in place of the graph-wide one)."""
        start = self.graph.start
        if not math.isfinite(self.to_goal.get(start, math.inf)):
            return
        heap = [(self.to_goal[start] + self.robustness, (), 0.0, (), (start,), False)]
        while heap:
            bound, targets, cost, legs, states, final = heapq.heappop(heap)
            if not self.dead.keys().isdisjoint(states):
                continue               # certified since this was queued
            if final:
                yield Candidate(targets, legs, bound, states=states)
                continue
            if self.graph.reached(states[-1]):
                own = cost + self.graph.robustness_bound(states)
                heapq.heappush(heap, (max(own, bound), targets, cost, legs, states, True))
                continue
            if len(targets) == self.max_swings:
                continue
            for swing in self.graph.swings(states[-1]):
                rest = self.to_goal.get(swing.state, math.inf)
                if math.isfinite(rest) and swing.state not in self.dead:
                    g = cost + swing.bound
                    heapq.heappush(heap, (g + rest + self.robustness, targets + (swing.target,), g,
                                          legs + (swing.leg,), states + (swing.state,), False))

    def lower_bound(self, targets):
        """The lower bound the search gives the sequence ``targets`` (what its candidate would carry), or None when
        the graph has no such path (a necessary condition refuses a swing, or it does not end at the goal)."""
        state, cost, states = self.graph.start, 0.0, [self.graph.start]
        for target in targets:
            swing = next((s for s in self.graph.swings(state) if s.target == target), None)
            if swing is None or self.graph.reached(state):
                return None
            state, cost = swing.state, cost + swing.bound
            states.append(state)
        return cost + self.graph.robustness_bound(states) if self.graph.reached(state) else None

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
    `SolverError` when candidates remain unproven but none was planned; either carries the `SearchRecord`'s dict
    as its ``search`` attribute.
    """
    began = time.perf_counter()
    report_stage(listener, "building the graph of contact sequences")
    search = SequenceSearch(scenario)
    record = SearchRecord(goal_x=scenario.goal.x, states=len(search.states), pruned=dict(search.graph.pruned),
                          graph_time_s=time.perf_counter() - began)
    outcomes, solved = {}, []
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
        outcome = evaluate(candidate, candidate_scenario, listener, plan_sequence, solved)
        record.candidates.append(candidate)
        if outcome is not None:
            outcomes[len(record.candidates) - 1] = outcome
            solved.append((candidate.targets, outcome.solution))
            if best is None or candidate.cost < best.cost:
                record.chosen = len(record.candidates) - 1
    if record.stop != "budget" and record.open:
        record.stop = "open"       # the bound or the queue ended the search, but failed candidates remain
    chosen = record.best
    record.skipped = search.skipped_segments(None if chosen is None else set(chosen.targets))
    record.dead_states = len(search.dead)
    record.time_s = time.perf_counter() - began
    if chosen is None:
        error = _no_plan(scenario, record)
        error.search = record.to_dict()      # what the search did, for its callers (bench/bench_goal.py)
        raise error
    outcome = outcomes[record.chosen]
    return replace(outcome, plan=replace(outcome.plan, search=record.to_dict()))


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
    more = (f"every candidate of the graph was tried; {len(record.open)} of them found no plan, even retried with "
            f"every attempt and a warm start, and have no certificate, so they are not ruled out"
            if record.stop != "budget" else
            f"goal.evaluations = {scenario.goal.evaluations} candidates were tried and more remain; raise it")
    return SolverError(f"{scenario.name}: no plan to the goal {goal}: {tried} candidate sequence(s) solved, none "
                       f"verified ({more}); the first, onto segments {list(first.targets)}: {first.detail}")
