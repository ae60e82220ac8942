"""Plan one candidate sequence of the contact-sequence search (`planner.strategy.goal_search`).

A candidate is first planned exactly as ``climb plan`` plans a fixed sequence (``plan_sequence``, which is
`planner.strategy.attempts.plan_scenario`: the scenario's ``solver.attempts``, the same verification), so its plan
is the one a user gets by writing that sequence into ``gait.targets``. A failed solve proves nothing, so a
candidate without a plan and without a certificate is not dropped at once: it is retried with the attempts the
scenario did not ask for (`planner.strategy.attempt_order.remaining_attempts`, in their order: so far the
candidate gets the plan ``climb plan`` gets with every attempt), then warm-started from the solution of the
solved candidate that shares the most leading swings with it (`planner.strategy.warm`). A plan that Ipopt did
not converge on ("feasible": verified, but not a local optimum) is restarted from its own iterate; the
converged plan replaces it when it verifies.
"""

import time
from dataclasses import replace

from planner.base.errors import InfeasibleError
from planner.strategy.attempt_order import remaining_attempts, started_attempt
from planner.strategy.warm import neighbour, spliced_guess


def evaluate(candidate, scenario, listener, plan_sequence, solved):
    """Plan ``candidate`` (its scenario ``scenario``; module docstring) with ``plan_sequence(scenario, listener,
    attempts=None)``, filling its status, cost, detail, solves, iterations and time; the `Outcome` when it has a
    plan, else None. ``solved``: ``[(targets, solution)]`` of the candidates planned so far, in order, for the warm
    start."""
    began = time.perf_counter()
    attempts = []
    try:
        outcome = _planned(plan_sequence, scenario, listener, None, attempts)
        if outcome.plan is None:
            _, error = outcome.failure()
            outcome = _retried(plan_sequence, scenario, listener, solved, candidate, attempts)
            if outcome is None:
                candidate.status = "not solved"
                candidate.detail = f"{error}; {_retry_note(scenario, candidate, solved)}"
                _count(candidate, attempts, began)
                return None
    except InfeasibleError as error:       # a certificate: this sequence has no plan
        attempts.extend(getattr(error, "attempts", None) or ())
        candidate.status, candidate.detail = "infeasible", str(error)
        _count(candidate, attempts, began)
        return None
    if outcome.plan.status == "feasible":
        outcome = _polished(plan_sequence, scenario, listener, outcome, attempts, candidate)
    candidate.status, candidate.cost = "planned", outcome.plan.cost
    _count(candidate, attempts, began)
    return outcome


def _planned(plan_sequence, scenario, listener, tries, attempts):
    """``plan_sequence`` with the attempts ``tries`` (None: the scenario's own); every attempt it made is appended to
    ``attempts``, and a verified plan's record of attempts lists every attempt made on the candidate so far."""
    outcome = plan_sequence(scenario, listener, attempts=tries)
    attempts.extend(outcome.attempts)
    if outcome.plan is None:
        return outcome
    return replace(outcome, plan=replace(outcome.plan, solver={**outcome.plan.solver, "attempts": list(attempts)}),
                   attempts=list(attempts))


def _count(candidate, attempts, began):
    candidate.time_s = time.perf_counter() - began
    candidate.solves = len(attempts)
    candidate.iterations = sum(a["iterations"] for a in attempts)


def _retry_note(scenario, candidate, solved):
    others = len(remaining_attempts(scenario))
    near = neighbour(candidate.targets, solved)
    tried = [f"retried with the {others} other attempt(s)"] if others else []
    if near is not None:
        tried.append(f"from the solution of the candidate onto {list(solved[near[0]][0])} ({near[2]} swing(s) shared)")
    if not tried:
        return "no other attempt and no solved neighbour to retry from"
    return " and ".join(tried) + ", none verified"


def _retried(plan_sequence, scenario, listener, solved, candidate, attempts):
    """The verified `Outcome` of the attempts the scenario did not ask for or, when none verifies, of the warm start
    from the neighbour (module docstring); None. The other attempts first: then a candidate that some attempt plans
    gets the plan of ``climb plan`` with every attempt, whatever the search solved before it."""
    tries = remaining_attempts(scenario)
    if tries:
        outcome = _planned(plan_sequence, scenario, listener, tries, attempts)
        if outcome.plan is not None:
            return outcome
    near = neighbour(candidate.targets, solved)
    if near is None:
        return None
    index, solution, shared = near
    warm = started_attempt(f"warm start from the candidate onto {list(solved[index][0])} ({shared} swing(s) shared)",
                           spliced_guess(scenario, solution, shared))
    outcome = _planned(plan_sequence, scenario, listener, [warm], attempts)
    return outcome if outcome.plan is not None else None


def _polished(plan_sequence, scenario, listener, outcome, attempts, candidate):
    """``outcome``, a verified plan on which Ipopt did not converge, or the plan of a restart from its own iterate
    when that one converges and verifies (module docstring); the candidate's detail says which. The restart is
    appended to ``attempts`` (the search's count) either way; a kept plan's own record of attempts ends at the
    attempt that gave it."""
    first = outcome.plan.solver["return_status"]
    restart = started_attempt("restart from the verified iterate", outcome.solution)
    try:
        polished = _planned(plan_sequence, scenario, listener, [restart], attempts)
    except InfeasibleError:      # a certificate after a verified plan would be a bug of the certificates: keep the plan
        polished = None
    if polished is not None and polished.plan is not None and polished.plan.status == "optimal":
        candidate.detail = f"converged on a restart from the verified iterate at which Ipopt stopped ({first})"
        return polished
    candidate.detail = (f"feasible: verified, but Ipopt did not converge ({first}), nor from its own iterate "
                        f"({attempts[-1]['return_status']}); kept because every condition holds")
    return outcome
