"""Plan and verify one point of a sweep in this process, as `climb plan` plans a scenario: one row.

`plan_point` plans with `planner.batch.plan_one`, the classification of batch planning, and names what
happens with the statuses of a sweep table (`STATUSES`): a verified plan is "optimal" or "feasible" (a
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
from pathlib import Path

from planner import batch
from planner.batch import PLAN_SUFFIX, plan_one
from planner.nlp.cost import TERMS
from planner.plan.document import MARGINS

OPTIMAL, FEASIBLE, INFEASIBLE, NOT_SOLVED = "optimal", "feasible", "infeasible", "not_solved"
BAD_INPUT, CRASHED, TIMEOUT, ERROR = "bad_input", "crashed", "timeout", "error"
STATUSES = (OPTIMAL, FEASIBLE, INFEASIBLE, NOT_SOLVED, BAD_INPUT, CRASHED, TIMEOUT, ERROR)
PLANNED = (OPTIMAL, FEASIBLE)
# the sweep's name of each status of `planner.batch.plan_one` but PLANNED and NOT_WRITTEN (the plan's own status)
_STATUS_OF_BATCH = {batch.INFEASIBLE: INFEASIBLE, batch.NOT_SOLVED: NOT_SOLVED, batch.BAD_INPUT: BAD_INPUT,
                    batch.ERROR: ERROR}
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
    wall clock, with `planner.batch.plan_one`; its row. ``keep_plans``: "planned" writes a verified plan to
    ``out_dir/plans/<point_id>.plan.json``, "all" also the first attempt of a point no attempt planned (marked
    "failed"), "none" nothing. A verified plan whose file could not be written keeps its plan status, the
    message says why and ``plan_file`` stays empty."""
    row, budget = empty_row(point, axis_keys, worker), _Budget(timeout_s)
    name = f"{point.point_id}{PLAN_SUFFIX}"
    path = None if out_dir is None or keep_plans == "none" else Path(out_dir) / PLANS_DIR / name
    with _stderr_restored():
        result = plan_one(point.scenario, point.point_id, path, keep_failed=keep_plans == "all", listener=budget)
    row.update(status=_STATUS_OF_BATCH.get(result.status), message=result.error, iterations=result.iterations,
               failure_family=result.failure_family, failure_phase=result.failure_phase,
               failure_knot=result.failure_knot, wall_s=result.wall_time_s)
    if result.status in (batch.PLANNED, batch.NOT_WRITTEN):
        plan = result.plan
        row.update(status=plan.status, cost=plan.cost, build_time_s=plan.solver["build_time_s"],
                   climb_time_s=None if plan.timing is None else plan.timing.get("total"))
        row.update({f"cost_{name}": term["weighted"] for name, term in plan.cost_terms.items()})
        worst = plan.worst_margins()
        row.update({f"margin_{name}": worst[name]["value"] for name in worst})
    if result.plan_path is not None:
        row["plan_file"] = f"{PLANS_DIR}/{name}"
    if budget.expired:
        row.update(status=TIMEOUT, message=f"stopped after {timeout_s:g} s (the sweep's timeout_s)", cost=None,
                   failure_family=None, failure_phase=None, failure_knot=None)
    return row
