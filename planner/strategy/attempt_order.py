"""The solve attempts and their fixed order (`ATTEMPTS`): what `planner.strategy.attempts.plan_scenario` tries until
a plan verifies, and what the goal search (`planner.strategy.evaluate`) retries a failed candidate with.

Each `Attempt` says how one Ipopt solve starts: the COM height and the new footholds of the initial guess
(`planner.nlp.initial_guess`), the barrier update, weak first, or an explicit start (a warm start). The list lives
below both of its users, so that the search, which `plan_scenario` calls for a ``[goal]``, never imports
`planner.strategy.attempts`.
"""

from dataclasses import dataclass

from planner.inputs.scenario import MAX_ATTEMPTS
from planner.nlp.initial_guess import NOMINAL_HEIGHT


@dataclass(frozen=True)
class Attempt:
    name: str
    guess_height: float       # [m] COM above the mean foothold in the initial guess
    other_barrier: bool       # Ipopt's mu_strategy: the scenario's (False) or the other one
    foothold_fraction: float = 0.5   # [-] where along their segments the guess puts the new footholds
    weak_first: bool = False  # strong scenarios only: solve the weak problem from the guess, then the strong one
                              # from its solution (`weak_problem`); a weak scenario has no such attempt
    start: object = None      # a `Guess` or `Solution` Ipopt starts from instead of the guess
                              # (`planner.nlp.solve.solve`): the goal search's warm starts and restarts; None for
                              # every attempt of `ATTEMPTS`
    budget_share: float = 1.0  # [-] the share of the inertial budget the plan's motion takes
                              # (`planner.inputs.scenario.Scenario.with_motion_share`); the rest of it stays for outside
                              # pushes, so the bounded-sliding cones tilt less and the plan moves slower

    def applies(self, scenario):
        """Whether the attempt is tried on ``scenario``: a weak-first attempt only on strong scenarios, a smaller
        budget only where the box leaves an inertial budget to share."""
        budget = scenario.available_budget
        return ((not self.weak_first or scenario.stability.equilibrium == "strong")
                and (self.budget_share == 1.0 or budget.p != (0.0, 0.0) or budget.q != (0.0, 0.0)))

    def scenario_of(self, scenario):
        """``scenario`` as this attempt solves it: its motion taking `budget_share` of the inertial budget."""
        return scenario if self.budget_share == 1.0 else scenario.with_motion_share(self.budget_share)


# Chosen on the random corpus (tests/random_scenarios.py, bench/bench_corpus.py): the high guess at 1.2 m
# (not 0.9 m) plans zigzag_0006, which the multi-start oracle proved feasible; the early footholds plan the
# two scenarios of seeds 150-249 that only the oracle's starts at 30 % planned. The other barrier update
# planned none of the 250 (the default is the adaptive one): it is last, for scenarios that choose monotone.
# Weak first (issue 31): on 40 never-seen terrains it reached two of the three feasible strong scenarios the
# other attempts missed; it costs two solves, so it comes after the single-solve guesses. Half the inertial budget
# (issue 31): seeds 9 and 12 of the corpus, whose boxes keep no external part, plan with no attempt while their
# motion may take the whole box (the bounded-sliding cones tilted by its corners), and at once with half of it; a
# slower plan, so it is last, after every attempt at the whole budget.
ATTEMPTS = (
    Attempt("default", NOMINAL_HEIGHT, False),
    Attempt("low COM guess", 0.35, False),
    Attempt("high COM guess", 1.2, False),
    Attempt("early footholds", 0.9, False, foothold_fraction=0.3),
    Attempt("weak first", NOMINAL_HEIGHT, False, weak_first=True),
    Attempt("other barrier update", NOMINAL_HEIGHT, True),
    Attempt("half the inertial budget", NOMINAL_HEIGHT, False, budget_share=0.5),
)
assert len(ATTEMPTS) == MAX_ATTEMPTS


def applicable_attempts(scenario):
    """The attempts `plan_scenario` tries on ``scenario``: the first ``solver.attempts`` of `ATTEMPTS` that apply."""
    return [attempt for attempt in ATTEMPTS if attempt.applies(scenario)][:scenario.solver.attempts]


def remaining_attempts(scenario):
    """The attempts of `ATTEMPTS` that apply to ``scenario`` beyond its ``solver.attempts``: what the goal search
    retries a failed candidate with, before a warm start (`planner.strategy.evaluate`)."""
    return [attempt for attempt in ATTEMPTS if attempt.applies(scenario)][scenario.solver.attempts:]


def started_attempt(name, start):
    """An attempt of the scenario's barrier update from ``start`` (a `Guess` or `Solution`), named ``name``."""
    return Attempt(name, NOMINAL_HEIGHT, False, start=start)
