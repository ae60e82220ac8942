"""Plan a scenario: solve attempts in a fixed order until one passes verification (`climb plan`, golden costs).

Ipopt is a local method. From one initial guess and one barrier update it can stop
at its iteration limit, or report local infeasibility, on a problem that has a
plan. So `plan_scenario` tries `planner.strategy.attempt_order.ATTEMPTS` in order, up to ``solver.attempts`` of
them, and returns the first plan that `planner.verify.knots` accepts, whatever Ipopt's
return status says: a verified iterate is a plan. Its status is "optimal" when
Ipopt converged and "feasible" when it did not (every condition holds, but the
cost may not be a local optimum). The plan file records Ipopt's status and every
attempt (``solver.attempts``). The order and the guesses are fixed, so the same
scenario gives the same plan. When no attempt verifies, the outcome carries them
all for the diagnosis; a failed solve is not a proof of infeasibility. Only
`planner.nlp.certificates` gives those: before solving (`planner.nlp.solve`) and, once every
attempt failed, for the later liftoffs (`check_later_liftoffs`).
"""

from dataclasses import dataclass, replace

from planner.base import interrupts
from planner.base.errors import InfeasibleError
from planner.inputs.scenario import MU_STRATEGIES
from planner.nlp.certificates import check_later_liftoffs
from planner.nlp.diagnosis import diagnose
from planner.nlp.solve import report_stage, solve
from planner.plan.document import plan_from_solution
from planner.strategy.attempt_order import applicable_attempts
from planner.strategy.goal_search import plan_to_goal
from planner.verify.knots import verify_plan


@dataclass
class Outcome:
    """The result of `plan_scenario`."""

    plan: object              # the verified `Plan`, or None
    solution: object          # its `Solution`; without a plan, the first attempt's (the diagnosis reads it)
    report: object            # the verification report of ``solution``'s plan
    attempts: list            # per attempt tried: {"name", "return_status", "iterations", "verified"}

    def failure(self):
        """``(diagnosis, error)`` of an outcome without a plan: the `Diagnosis` of the first attempt (None when
        Ipopt converged and only the verification failed) and the error to report, which names that diagnosis
        (or the failed verification), lists every attempt and says that failed solves prove nothing."""
        diagnosis = diagnose(self.solution) if not self.solution.success else None
        error = self.report.error() if diagnosis is None else diagnosis.error()
        tried = "; ".join(f"{a['name']}: {a['return_status']} after {a['iterations']} iterations"
                          for a in self.attempts)
        error.args = (f"{error.args[0]}. Attempts ({len(self.attempts)}): {tried}. No infeasibility certificate "
                      f"applies, so the problem may still have a plan: try other solver options or a finer "
                      f"scenario",) + error.args[1:]
        return diagnosis, error

    def failed_plan(self, diagnosis):
        """The plan file of an outcome without a plan (``--keep-failed``): the first attempt, marked "failed"."""
        return plan_from_solution(self.solution, None if diagnosis is None else diagnosis.to_dict(), status="failed")


def plan_scenario(scenario, listener=None, attempts=None):
    """Try the attempts of ``scenario.solver.attempts`` in order (or the `Attempt` s ``attempts``: the goal search's
    retries of a candidate, `planner.strategy.evaluate`); return the `Outcome` (see the module docstring).

    Raises what `planner.nlp.solve.solve` raises before solving (`InfeasibleError` from its pre-checks), and the
    `InfeasibleError` of `check_later_liftoffs` when no attempt verified and a later liftoff is certified
    infeasible (its ``attempts`` attribute lists the attempts).
    """
    if scenario.needs_search:      # a [goal]: the search chooses the sequence and plans its candidates here
        return plan_to_goal(scenario, listener, plan_sequence=plan_scenario)
    tried, first = [], None
    for attempt in applicable_attempts(scenario) if attempts is None else attempts:
        interrupts.check()      # an interrupt ends the attempts, even one CasADi swallowed (planner.base.interrupts)
        barrier = scenario.solver.mu_strategy
        if attempt.other_barrier:
            barrier = next(m for m in MU_STRATEGIES if m != barrier)
        solution = _solve_attempt(scenario, attempt, listener, barrier)
        # seconds on a long climb, outside Ipopt: say so (and a test can interrupt it there)
        report_stage(listener, f"timing and verifying the plan of attempt {len(tried) + 1} ({attempt.name})")
        plan = plan_from_solution(solution, status="optimal" if solution.success else "feasible")
        report = verify_plan(plan)
        interrupts.check()
        tried.append({"name": attempt.name, "mu_strategy": barrier, "guess_height": attempt.guess_height,
                      "foothold_fraction": attempt.foothold_fraction,
                      "return_status": solution.return_status, "iterations": solution.iterations,
                      "verified": report.ok})
        if report.ok:
            return Outcome(replace(plan, solver={**plan.solver, "attempts": tried}), solution, report, tried)
        if first is None:
            first = (solution, report)
    try:
        check_later_liftoffs(scenario, first[0].transcription.schedule)
    except InfeasibleError as error:
        error.args = (f"{error.args[0]} (certified once {len(tried)} solve attempt(s) had found no plan)",)
        error.attempts = tried
        raise
    return Outcome(None, first[0], first[1], tried)


def weak_problem(scenario):
    """``scenario`` in weak equilibrium: the same NLP without its strong-equilibrium rows, and the same checks
    without strong equilibrium."""
    return replace(scenario, stability=replace(scenario.stability, equilibrium="weak"))


def _solve_attempt(scenario, attempt, listener, barrier):
    """The `Solution` of one attempt: Ipopt from the attempt's guess, or (weak first) the strong problem from
    the solution of the weak one, which is easier to reach from a guess and often near a strong plan (the
    Ipopt iterations and times of both solves are counted)."""
    guess = {"guess_height": attempt.guess_height, "foothold_fraction": attempt.foothold_fraction,
             "start": attempt.start}
    scenario = attempt.scenario_of(scenario)
    if not attempt.weak_first:
        return solve(scenario, listener, mu_strategy=barrier, **guess)
    weak = solve(weak_problem(scenario), listener, mu_strategy=barrier, **guess)
    strong = solve(scenario, listener, mu_strategy=barrier, start=weak)
    strong.iterations += weak.iterations
    strong.solve_time_s += weak.solve_time_s
    strong.build_time_s += weak.build_time_s
    return strong
