"""The planner's errors; the CLI maps each to an exit code (docs/cli.md, "Exit codes").

ClimbError (models.errors)
 +-- ScenarioError    a scenario or stance file is wrong          -> exit 2
 +-- PlanFileError    a plan file is wrong                        -> exit 2
 +-- OutputError      an output file cannot be written            -> exit 2
 +-- UsageError       arguments that cannot be used together      -> exit 2
 +-- MissingExtraError  an optional extra is not installed        -> exit 2
 +-- InfeasibleError  the NLP has no solution (with a diagnosis)  -> exit 3
 +-- SolverError      Ipopt failed for another reason             -> exit 3
 +-- ClusterError     a sweep's Dask cluster failed               -> exit 1
"""

from models.errors import ClimbError

EXIT_FAILED = 1
EXIT_BAD_INPUT = 2
EXIT_NO_PLAN = 3


class ScenarioError(ClimbError):
    """A scenario or stance file cannot be used; the message names file, key and what is allowed."""

    exit_code = EXIT_BAD_INPUT


class PlanFileError(ClimbError):
    """A plan file cannot be read (schema, missing field, bad number)."""

    exit_code = EXIT_BAD_INPUT


class OutputError(ClimbError, OSError):
    """An output file (plan, recording, figure) cannot be written where the user asked; still an OSError."""

    exit_code = EXIT_BAD_INPUT


class UsageError(ClimbError, ValueError):
    """Arguments that cannot be used together (e.g. a per-plan viewer option with several scenarios); still a
    ValueError for API callers."""

    exit_code = EXIT_BAD_INPUT


class MissingExtraError(ClimbError, ImportError):
    """A command needs an optional extra that is not installed (``pip install 'climb[sim]'``); still an
    ImportError for API callers."""

    exit_code = EXIT_BAD_INPUT


class InfeasibleError(ClimbError):
    """The planning problem has no solution: says which phase, knot and constraint family failed."""

    exit_code = EXIT_NO_PLAN

    def __init__(self, message, phase=None, knot=None, family=None, violation=None):
        super().__init__(message)
        self.phase, self.knot, self.family, self.violation = phase, knot, family, violation


class SolverError(ClimbError):
    """Ipopt stopped without a solution for a reason other than infeasibility."""

    exit_code = EXIT_NO_PLAN


class ClusterError(ClimbError):
    """The Dask cluster of a sweep failed: the local cluster did not start, or no worker was alive for too long (the
    points it did not plan have no row; --resume plans them)."""

    exit_code = EXIT_FAILED
