"""Plan many scenarios in one process: `plan_many` (`climb plan A.toml B.toml ... -o DIR`).

Each scenario is planned exactly as `climb plan` plans it alone (`planner.strategy.attempts.plan_scenario`), one
after the other. Scenarios with the same problem structure reuse the transcription and the Ipopt solver
that `planner.nlp.solve` built and cached for the first one. That saves the build time and nothing else:
a solve starts from the scenario's own guess and parameters, never from a previous solve, so each plan
is the one a fresh process would make (only ``solver.solve_time_s`` and ``build_time_s`` differ;
tests/cli/test_batch.py). Each plan goes to ``DIR/<stem>.plan.json``, written atomically, ``<stem>`` being
the scenario file's name without its suffix; two scenarios with one stem are refused before any work.

A scenario that cannot be planned never stops the others. Bad input, a certified infeasibility, no
attempt finding a plan, an unwritable plan file, even an unexpected exception: each is recorded in that
scenario's `BatchResult` and the batch goes on. Only KeyboardInterrupt (Ctrl-C) stops it; the plan files
written until then are complete, and the one being written is not left half-written.
"""

import os
import time
from dataclasses import dataclass
from pathlib import Path

from models.errors import ClimbError, ModelInputError

from planner.base import interrupts
from planner.base.errors import EXIT_BAD_INPUT, InfeasibleError, OutputError, ScenarioError, UsageError
from planner.inputs.scenario import FieldError, Scenario, load_scenario
from planner.strategy.attempts import plan_scenario

PLANNED = "planned"            # a verified plan (written when there is an output directory)
INFEASIBLE = "infeasible"      # certified: no plan exists (planner.nlp.certificates)
NOT_SOLVED = "not solved"      # no attempt found a plan; that proves nothing
BAD_INPUT = "bad input"        # the scenario file is missing, unreadable or invalid
NOT_WRITTEN = "not written"    # planned, but its plan file could not be written
ERROR = "error"                # an unexpected exception: a bug in climb
STATUSES = (PLANNED, INFEASIBLE, NOT_SOLVED, BAD_INPUT, NOT_WRITTEN, ERROR)
PLAN_SUFFIX = ".plan.json"


@dataclass
class BatchResult:
    """What became of one scenario of `plan_many`."""

    source: str                 # the scenario file as given, or the name of a `Scenario` given directly
    stem: str                   # its plan file is ``<out_dir>/<stem>.plan.json``
    status: str = ERROR         # one of STATUSES
    wall_time_s: float = 0.0    # reading, planning and writing this scenario
    plan: object = None         # the verified `Plan` (keep_failed: the failed one); None unless keep_plans
    plan_path: Path | None = None   # the file written (also a failed plan with keep_failed)
    cost: float | None = None   # of the verified plan
    iterations: int | None = None   # Ipopt iterations over every attempt; None when no solve ran
    error: str | None = None    # why, for every status but PLANNED (one line, no traceback)
    # where it failed (INFEASIBLE, NOT_SOLVED): the constraint family of the certificate or the diagnosis (or the
    # failed verification's condition), and its phase and knot when it names them
    failure_family: str | None = None
    failure_phase: int | None = None
    failure_knot: int | None = None

    @property
    def planned(self):
        return self.status == PLANNED


def plan_many(sources, out_dir=None, *, swings=None, keep_failed=False, keep_plans=True, on_start=None,
              on_done=None):
    """Plan every scenario of ``sources`` (scenario file paths or `Scenario` objects) in order; a list of
    `BatchResult`, one per source (see the module docstring).

    ``out_dir``: the directory of the plan files, created if missing; None writes nothing (the results
    hold the plans). ``swings`` overrides ``gait.swings`` of every scenario (``--steps``). ``keep_failed``
    also writes the first attempt of a scenario no attempt could plan, marked "failed" (``--keep-failed``).
    ``keep_plans`` keeps every `Plan` in its result; False drops it once written (a default-size plan holds
    about 2.5 MB, so a long batch that keeps them grows by that much per scenario).
    ``on_start(index, source)`` is called before each scenario and returns its Ipopt iterate listener (or
    None); ``on_done(index, result)`` after it.

    Raises before planning anything: `UsageError` when two sources share a stem (or a `Scenario`'s name
    cannot name a file), `OutputError` when ``out_dir`` cannot be a writable directory.
    """
    sources = list(sources)
    stems = output_stems(sources)
    directory = None if out_dir is None else output_directory(out_dir)
    results = []
    for index, (source, stem) in enumerate(zip(sources, stems)):
        interrupts.check()      # no scenario starts after an interrupt, even one CasADi swallowed
        listener = on_start(index, source) if on_start is not None else None
        path = None if directory is None else directory / f"{stem}{PLAN_SUFFIX}"
        results.append(plan_one(source, stem, path, swings=swings, keep_failed=keep_failed, listener=listener))
        if not keep_plans:
            results[-1].plan = None
        if on_done is not None:
            on_done(index, results[-1])
    return results


def _name(source):
    return source.name if isinstance(source, Scenario) else str(source)


def stem_of(source):
    """The plan file stem of ``source``: a file's name without its suffix, or a `Scenario`'s name."""
    if not isinstance(source, Scenario):
        return Path(source).stem
    name = source.name
    if not name or name in (".", "..") or "/" in name or os.sep in name or "\0" in name:
        raise UsageError(f"scenario {name!r}: its name cannot name a plan file (it must be a file name without "
                         f"'/'); plan it from its scenario file or give it another name")
    return name


def output_stems(sources):
    """The stem of every source; `UsageError` naming both when two share one (their plans would collide)."""
    seen, stems = {}, []
    for source in sources:
        stem = stem_of(source)
        if stem in seen:
            first = seen[stem]
            if isinstance(source, Scenario) or Path(_name(first)).resolve() != Path(_name(source)).resolve():
                clash = f"{_name(first)} and {_name(source)} would both be planned into {stem}{PLAN_SUFFIX}"
                advice = "rename one of them, or plan them in separate batches"
            else:
                clash, advice = f"{_name(source)} is given twice", "give each scenario once"
            raise UsageError(f"{clash}: each plan file is named after its scenario file, so the stems of a "
                             f"batch must differ; {advice}")
        seen[stem] = source
        stems.append(stem)
    return stems


def output_directory(path):
    """``path`` as a writable directory, created with its parents if missing; `OutputError` otherwise."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise OutputError(f"{path}: exists and is not a directory; the plans of several scenarios go to "
                          f"DIR/<stem>{PLAN_SUFFIX}, so name a directory") from None
    except OSError as error:
        raise OutputError(f"{path}: cannot be created as a directory ({error.strerror or error}); "
                          f"choose a writable location") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise OutputError(f"{path}: is a directory you cannot write in; choose a writable location")
    return path


def plan_one(source, stem, path=None, *, swings=None, keep_failed=False, listener=None):
    """Plan one scenario (a file path or a `Scenario`) into ``path`` (None: write nothing); its `BatchResult`,
    whatever happens but KeyboardInterrupt."""
    result, start = BatchResult(_name(source), stem), time.perf_counter()
    try:
        _plan_into(result, _scenario(source, swings), path, keep_failed, listener)
    except InfeasibleError as error:           # every InfeasibleError plan_scenario raises is a certificate
        result.status, result.error = INFEASIBLE, str(error)
        result.failure_family, result.failure_phase, result.failure_knot = error.family, error.phase, error.knot
        attempts = getattr(error, "attempts", None)
        result.iterations = None if attempts is None else sum(a["iterations"] for a in attempts)
    except ModelInputError as error:
        result.status, result.error = BAD_INPUT, str(error)
    except ClimbError as error:                # ScenarioError; any other is a failed solve
        bad = getattr(error, "exit_code", None) == EXIT_BAD_INPUT
        result.status, result.error = (BAD_INPUT if bad else NOT_SOLVED), str(error)
    except Exception as error:                 # a bug in climb: it must not stop the other scenarios
        alone = "plan_scenario of it" if isinstance(source, Scenario) else f"`climb plan {source}`"
        result.status = ERROR
        result.error = f"unexpected {type(error).__name__}: {error} (a bug in climb; {alone} alone shows the traceback)"
    result.wall_time_s = time.perf_counter() - start
    return result


def _scenario(source, swings):
    if not isinstance(source, Scenario):
        return load_scenario(source, swings=swings)
    if swings is None:
        return source
    try:
        return source.with_swings(swings)
    except FieldError as error:
        raise ScenarioError(f"scenario {source.name!r}: {error} (with swings = {swings})") from None


def _plan_into(result, scenario, path, keep_failed, listener):
    """Plan ``scenario`` and fill ``result``; write the plan (or, with ``keep_failed``, the failed one) to ``path``."""
    outcome = plan_scenario(scenario, listener)
    result.iterations = sum(a["iterations"] for a in outcome.attempts)
    if outcome.plan is not None:
        result.status, result.plan, result.cost = PLANNED, outcome.plan, outcome.plan.cost
    else:
        diagnosis, error = outcome.failure()
        result.status, result.error = NOT_SOLVED, str(error)
        where = diagnosis if diagnosis is not None else (outcome.report.violations or [None])[0]
        if where is not None:
            result.failure_family = getattr(where, "family", None) or getattr(where, "condition", None)
            result.failure_phase, result.failure_knot = where.phase, where.knot
        if keep_failed:
            result.plan = outcome.failed_plan(diagnosis)
    if path is None or result.plan is None:
        return
    try:
        result.plan.write(path)
    except OutputError as error:
        if result.planned:
            result.status, result.error = NOT_WRITTEN, str(error)
        else:
            result.error += f"; the failed plan was not written: {error}"
        return
    result.plan_path = path
