"""Plan one candidate sequence of the contact-sequence search (`planner.footholds.search`).

A candidate is first planned exactly as ``climb plan`` plans a fixed sequence (`planner.strategy.plan_scenario`:
the scenario's ``solver.attempts``, the same verification), so its plan is the one a user gets by writing
that sequence into ``gait.targets``. A failed solve proves nothing, so a candidate without a plan and without
a certificate is not dropped at once: it is warm-started from the solution of the solved candidate that
shares the most leading swings with it (`planner.footholds.warm`) or, when no solved candidate shares one,
retried with the attempts the scenario did not ask for (up to all of `planner.strategy.ATTEMPTS`). A plan
that Ipopt did not converge on ("feasible": verified, but not a local optimum) that would be the best so
far is restarted from its own iterate; the converged plan replaces it when it verifies.
"""

import time
from dataclasses import replace

from ..errors import InfeasibleError
from ..solve import solution_guess
from .warm import neighbour, spliced_guess


def evaluate(candidate, scenario, listener, solved, best_cost=None):
    """Plan ``candidate`` (its scenario ``scenario``; module docstring), filling its status, cost, detail, solves,
    iterations and time; the `planner.strategy.Outcome` when it has a plan, else None. ``solved``: ``[(targets,
    solution)]`` of the candidates planned so far, in order, for the warm start; ``best_cost``: the least cost
    planned so far (a feasible plan is restarted only when it costs less: only then would it be chosen)."""
    from ..strategy import ATTEMPTS, plan_scenario

    began = time.perf_counter()
    try:
        outcome = plan_scenario(scenario, listener)
    except InfeasibleError as error:       # a certificate: this sequence has no plan
        candidate.status, candidate.detail = "infeasible", str(error)
        _count(candidate, getattr(error, "attempts", None) or (), began)
        return None
    attempts = list(outcome.attempts)
    if outcome.plan is None:
        _, error = outcome.failure()
        outcome = _retry(scenario, listener, solved, candidate, attempts, ATTEMPTS[scenario.solver.attempts:])
        if outcome is None:
            candidate.status, candidate.detail = "not solved", f"{error}; {_retry_note(candidate.targets, solved)}"
            _count(candidate, attempts, began)
            return None
    if outcome.plan.status == "feasible" and (best_cost is None or outcome.plan.cost < best_cost):
        outcome = _polished(scenario, listener, outcome, attempts, candidate)
    candidate.status, candidate.cost = "planned", outcome.plan.cost
    _count(candidate, attempts, began)
    return outcome


def _count(candidate, attempts, began):
    candidate.time_s = time.perf_counter() - began
    candidate.solves = len(attempts)
    candidate.iterations = sum(a["iterations"] for a in attempts)


def _retry_note(targets, solved):
    near = neighbour(targets, solved)
    return ("retried with every other attempt, none verified" if near is None else
            f"retried from the solution of the candidate onto {list(solved[near[0]][0])} ({near[2]} swing(s) "
            f"shared), which did not verify either")


def _retry(scenario, listener, solved, candidate, attempts, others):
    """The verified `Outcome` of the warm start from the neighbour or, without one, the first of the attempts
    ``others``; None. Every attempt tried is appended to ``attempts``. One warm start rather than every other
    attempt: on rocky_climb a failed attempt runs to the iteration limit, the other attempts are cold starts
    like those that failed, and the neighbour's solution already meets the shared knots."""
    from ..strategy import ATTEMPTS

    near = neighbour(candidate.targets, solved)
    if near is None:
        starts = [(attempt, None) for attempt in others]
    else:
        index, solution, shared = near
        name = f"warm start from the candidate onto {list(solved[index][0])} ({shared} swing(s) shared)"
        starts = [(replace(ATTEMPTS[0], name=name), spliced_guess(scenario, solution, shared))]
    for attempt, start in starts:
        outcome = _attempt(scenario, listener, attempt, start, attempts)
        if outcome is not None:
            return outcome
    return None


def _polished(scenario, listener, outcome, attempts, candidate):
    """``outcome``, a verified plan on which Ipopt did not converge, or the plan of a restart from its own
    iterate when that one converges and verifies (module docstring); the candidate's detail says which. The
    restart is appended to ``attempts`` (the search's count) either way; a kept plan's own record of attempts
    ends at the attempt that gave it."""
    from ..strategy import ATTEMPTS

    first = outcome.plan.solver["return_status"]
    attempt = replace(ATTEMPTS[0], name="restart from the verified iterate")
    polished = _attempt(scenario, listener, attempt, solution_guess(outcome.solution), attempts)
    if polished is not None and polished.plan.status == "optimal":
        candidate.detail = f"converged on a restart from the verified iterate at which Ipopt stopped ({first})"
        return polished
    candidate.detail = (f"feasible: verified, but Ipopt did not converge ({first}), nor from its own iterate "
                        f"({attempts[-1]['return_status']}); kept because every condition holds")
    return outcome


def _attempt(scenario, listener, attempt, start, attempts):
    """One solve (`planner.strategy.run_attempt`), its record appended to ``attempts``; its `Outcome` when it
    verifies, else None."""
    from ..strategy import Outcome, run_attempt

    solution, plan, report, record = run_attempt(scenario, attempt, listener, start=start)
    attempts.append(record)
    if not report.ok:
        return None
    return Outcome(replace(plan, solver={**plan.solver, "attempts": list(attempts)}), solution, report, list(attempts))
