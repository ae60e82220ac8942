"""Plan and verify one point of a sweep in this process, as `climb plan` plans a scenario: one row.

`plan_point` runs `planner.strategy.plan_scenario` and classifies what happens as `planner.batch.plan_one`
does, with the statuses of a sweep table (`STATUSES`): a verified plan is "optimal" or "feasible" (a
verified iterate is a plan), "infeasible" only with a certificate, "not_solved" when no attempt verified
(that proves nothing), "bad_input", "error" (a bug in climb), and "timeout" when the point ran past its
wall-clock budget. The budget is kept at Ipopt's iterates: past the deadline the iterate listener stops
Ipopt (a User_Requested_Stop), and the attempts left stop at their first iterate. "crashed" (the worker
process died) is recorded by `planner.sweeps.run`, which also guards the budget from outside.
"""

import os
import sys
import time
from contextlib import contextmanager

from models.errors import ClimbError, ModelInputError

from ..cost import TERMS
from ..errors import EXIT_BAD_INPUT, InfeasibleError
from ..plan import MARGINS
from ..strategy import plan_scenario

OPTIMAL, FEASIBLE, INFEASIBLE, NOT_SOLVED = "optimal", "feasible", "infeasible", "not_solved"
BAD_INPUT, CRASHED, TIMEOUT, ERROR = "bad_input", "crashed", "timeout", "error"
STATUSES = (OPTIMAL, FEASIBLE, INFEASIBLE, NOT_SOLVED, BAD_INPUT, CRASHED, TIMEOUT, ERROR)
PLANNED = (OPTIMAL, FEASIBLE)
PLANS_DIR = "plans"

# The columns of a sweep table after ``point``, ``point_id`` and one per axis (named by its key), in order,
# with their types: "float", "int" or "str", every one nullable but wall_s and worker.
COLUMNS = (("status", "str"), ("cost", "float"), *((f"cost_{term}", "float") for term in TERMS),
           *((f"margin_{name}", "float") for name in MARGINS), ("iterations", "int"), ("climb_time_s", "float"),
           ("build_time_s", "float"), ("failure_family", "str"), ("failure_phase", "int"), ("failure_knot", "int"),
           ("message", "str"), ("plan_file", "str"), ("wall_s", "float"), ("worker", "str"))


class _Deadline(Exception):
    """Raised by the iterate listener past the point's deadline: Ipopt stops at that iterate."""


class _Budget:
    """The iterate listener that keeps a point's wall-clock budget (module docstring). Past the deadline,
    stderr goes to /dev/null until the point ends (`_stderr_restored`): CasADi prints each stopped solve
    there (through Python's sys.stderr), the listener's exception and every input of the callback, which is
    noise here."""

    def __init__(self, timeout_s):
        self.deadline, self.expired = time.perf_counter() + timeout_s, False

    def __call__(self, iterate):
        if time.perf_counter() > self.deadline:
            if not self.expired:
                sys.stderr.flush()
                sys.stderr = open(os.devnull, "w")
                devnull = os.open(os.devnull, os.O_WRONLY)
                os.dup2(devnull, 2)
                os.close(devnull)
            self.expired = True
            raise _Deadline("the point's time budget is spent")


@contextmanager
def _stderr_restored():
    """Give the process its stderr back at the end, file descriptor 2 and sys.stderr (`_Budget` may have sent
    both to /dev/null)."""
    saved, stream = os.dup(2), sys.stderr
    try:
        yield
    finally:
        if sys.stderr is not stream:
            sys.stderr.close()
            sys.stderr = stream
        os.dup2(saved, 2)
        os.close(saved)


def empty_row(point, axis_keys, worker=""):
    """A row of ``point`` with nothing but its identity (``point``, ``point_id`` and the axis values) filled."""
    row = {"point": point.index, "point_id": point.point_id}
    row.update({key: float(point.values[key]) for key in axis_keys})
    row.update({name: None for name, _ in COLUMNS})
    row.update(wall_s=0.0, worker=worker)
    return row


def bad_input_row(point, axis_keys):
    """The row of a point whose overrides make no valid scenario."""
    return {**empty_row(point, axis_keys, worker="client"), "status": BAD_INPUT, "message": point.error}


def plan_point(point, axis_keys, *, timeout_s, out_dir=None, keep_plans="none", worker="local"):
    """Plan and verify ``point`` (a `planner.sweeps.spec.Point` with a scenario) within ``timeout_s`` seconds of
    wall clock; its row. ``keep_plans``: "planned" writes a verified plan to ``out_dir/plans/<point_id>.plan.json``,
    "all" also the first attempt of a point no attempt planned (marked "failed"), "none" nothing."""
    row, start = empty_row(point, axis_keys, worker), time.perf_counter()
    budget = _Budget(timeout_s)
    try:
        with _stderr_restored():
            _plan_into(row, point, budget, out_dir, keep_plans)
    except InfeasibleError as error:        # every InfeasibleError plan_scenario raises is a certificate
        row.update(status=INFEASIBLE, message=str(error), failure_family=error.family, failure_phase=error.phase,
                   failure_knot=error.knot)
        attempts = getattr(error, "attempts", None)
        row["iterations"] = None if attempts is None else sum(a["iterations"] for a in attempts)
    except ModelInputError as error:
        row.update(status=BAD_INPUT, message=str(error))
    except ClimbError as error:
        bad = getattr(error, "exit_code", None) == EXIT_BAD_INPUT
        row.update(status=BAD_INPUT if bad else NOT_SOLVED, message=str(error))
    except Exception as error:              # a bug in climb: it must not stop the sweep
        row.update(status=ERROR, message=f"unexpected {type(error).__name__}: {error} (a bug in climb)")
    if budget.expired:
        row.update(status=TIMEOUT, message=f"stopped after {timeout_s:g} s (the sweep's timeout_s)", cost=None,
                   failure_family=None, failure_phase=None, failure_knot=None)
    row["wall_s"] = time.perf_counter() - start
    return row


def _plan_into(row, point, budget, out_dir, keep_plans):
    outcome = plan_scenario(point.scenario, budget)
    row["iterations"] = sum(a["iterations"] for a in outcome.attempts)
    if budget.expired:
        return
    plan = outcome.plan
    if plan is not None:
        row.update(status=plan.status, cost=plan.cost, build_time_s=plan.solver["build_time_s"],
                   climb_time_s=None if plan.timing is None else plan.timing.get("total"))
        row.update({f"cost_{name}": term["weighted"] for name, term in plan.cost_terms.items()})
        worst = plan.worst_margins()
        row.update({f"margin_{name}": worst[name]["value"] for name in worst})
    else:
        diagnosis, error = outcome.failure()
        row.update(status=NOT_SOLVED, message=str(error))
        where = diagnosis if diagnosis is not None else (outcome.report.violations or [None])[0]
        if where is not None:
            row.update(failure_family=getattr(where, "family", None) or getattr(where, "condition", None),
                       failure_phase=where.phase, failure_knot=where.knot)
        plan = outcome.failed_plan(diagnosis) if keep_plans == "all" else None
    if plan is not None and out_dir is not None and keep_plans != "none":
        path = os.path.join(out_dir, PLANS_DIR, f"{point.point_id}.plan.json")
        os.makedirs(os.path.dirname(path), exist_ok=True)
        plan.write(path)
        row["plan_file"] = os.path.join(PLANS_DIR, f"{point.point_id}.plan.json")
