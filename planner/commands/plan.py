"""climb plan SCENARIO... [-o FILE|DIR] [--steps N] [--keep-failed] [--explain] [--rrd FILE | --spawn | --serve]
[--figure PNG]

Plans a climb with the 3-2-3 gait. A scenario with a [goal] has its target segments
and number of swings chosen by a search over contact sequences, each candidate
planned like a fixed one; the summary says which sequence won and why the search
stopped, and --explain lists why every other segment was skipped.

One scenario: shows a live progress line (iteration, objective, infeasibility) on
stderr, prints a summary (status, cost and its terms, iterations, times, smallest
margins) on stdout and writes the plan file, but only after the plan passed the
same independent re-check as climb verify. Several solve attempts (different
initial guesses) run in a fixed order until one passes; a plan that passes is kept
whatever Ipopt reported (marked "feasible" when Ipopt did not converge). When no
attempt passes: exit 3 with a diagnosis of the first attempt (the phase, knot and
constraint family with the largest violation, or the failed check) and the list of
attempts, and no plan file unless --keep-failed writes it marked "failed".

Output files: -o FILE, --rrd FILE and --figure PNG must name a file in an existing
directory you can write in (climb never creates folders for them); they are checked
before solving, and each is written atomically (no half-written file, ever).

Several scenarios (batch mode; also one scenario when -o names an existing directory
or ends with "/"): plans them one after the other in this one process, reusing the
solver of scenarios with the same problem structure, each into its own file
DIR/<scenario file stem>.plan.json. DIR is created if missing, but only inside an
existing directory; two scenarios with one stem are refused. A failing scenario
never stops the others. --steps and --keep-failed apply to every scenario; --rrd,
--spawn, --serve and --figure are refused: show a plan of the batch afterwards with
climb replay. At the end, a summary table on stdout: per scenario its status
(planned, infeasible, not solved, bad input, not written, error), cost, Ipopt
iterations over all attempts and wall time, and a total line.
"""

import argparse

from viz.options import add_viewer_arguments, wants_viewer

from planner.base.atomic import all_or_none
from planner.base.errors import UsageError
from planner.commands.outputs import JSON_SUFFIX, PNG_SUFFIX, RRD_SUFFIX, check_output_file, open_hint, written
from planner.commands.plan_batch import is_batch, run_batch
from planner.commands.progress import ProgressLine
from planner.inputs.scenario import load_scenario
from planner.inputs.shipped import scenario_argument
from planner.inputs.terrain_profile import profile_summary
from planner.plan.timing.summary import motion_text
from planner.strategy.attempts import plan_scenario
from planner.strategy.explain import explain, search_line
from planner.verify.knots import TOL, margin_text

DEFAULT_OUTPUT = "plan.json"   # the plan file of a single scenario without -o
EXIT_STATUS = """exit status, one scenario: 0 planned; 2 bad input (the scenario file, the options, or an output path
that is not a file in an existing directory you can write in); 3 no plan (certified infeasible, or no
attempt found one); 130 interrupted (Ctrl-C, in any phase: no new file), 143 terminated (SIGTERM).
exit status, batch mode: 0 every scenario planned; 2 some scenario file was bad input (or, before any
planning: options refused in batch mode, two scenarios with one stem, DIR neither a writable directory
nor a new one inside an existing directory); 1 otherwise (some scenario infeasible, not solved, not
written or an error); 130 interrupted (the plans of the scenarios done are kept), 143 terminated."""


def register(subparsers):
    parser = subparsers.add_parser("plan", help="plan a climb from one or more scenario files", description=__doc__,
                                   epilog=EXIT_STATUS, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scenario", nargs="+", metavar="SCENARIO", type=scenario_argument,
                        help="scenario file (.toml), e.g. scenarios/zigzag_30.toml, or the name of a shipped one "
                             "(climb scenarios lists them), e.g. zigzag_30; several: batch mode")
    parser.add_argument("-o", "--output", metavar="FILE|DIR",
                        help=f"plan file to write (.json, in an existing directory; default: {DEFAULT_OUTPUT}); in "
                             f"batch mode the directory of the plan files DIR/<stem>.plan.json (required; created "
                             f"if missing, inside an existing directory)")
    parser.add_argument("--steps", type=_positive, metavar="N",
                        help="number of swings (overrides gait.swings; of every scenario in batch mode)")
    parser.add_argument("--keep-failed", action="store_true", help="write the plan file, marked failed, "
                                                                   "even when no plan was found")
    parser.add_argument("--explain", action="store_true",
                        help="for a scenario with a [goal]: after the summary, print why each segment was skipped "
                             "and every candidate sequence the search solved")
    add_viewer_arguments(parser)
    parser.set_defaults(run=run)


def _positive(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {value}")
    return value


def run(args):
    if is_batch(args):
        return run_batch(args)
    output = args.output or DEFAULT_OUTPUT
    scenario = load_scenario(args.scenario[0], swings=args.steps)
    if args.explain and scenario.goal is None:
        raise UsageError(f"--explain: {args.scenario[0]} has no [goal], so no search chooses its footholds; "
                         f"add a [goal] table or drop --explain")
    check_plan_outputs(args, output)
    recorder = None
    if wants_viewer(args):
        from viz.live import LiveRecorder  # rerun only when a recording is asked for

        recorder = LiveRecorder.from_args(args, scenario)
    try:
        progress = ProgressLine()
        try:
            outcome = plan_scenario(scenario, listener=progress if recorder is None else recorder.listener(progress))
        finally:
            progress.close()
        solution, plan = outcome.solution, outcome.plan
        failure = outcome.failure() if plan is None else None
        # the plan file, the figure and the recording: all of them or none (an error or Ctrl-C before the last
        # leaves every file as it was)
        with all_or_none() as outputs:
            if plan is None and args.keep_failed:
                outcome.failed_plan(failure[0]).write(outputs.protect(output))
            elif plan is not None:
                plan.write(outputs.protect(output))
                if args.figure:
                    from viz.plan_figure import write_plan_figure  # matplotlib only when a figure is asked for

                    write_plan_figure(plan, outputs.protect(args.figure))
            if recorder is not None:
                # a failed solve's iterates show why it failed; --serve keeps the viewer up until Ctrl-C
                live, recorder = recorder, None   # finish cleans up after itself if it fails
                if args.rrd:
                    outputs.protect(args.rrd)
                live.finish(plan, ipopt_history=solution.ipopt_history)
        if plan is None:
            if args.keep_failed:
                written("failed plan", output)
            raise failure[1]
        print(summary(plan), flush=True)
        terrain_line = profile_summary(scenario.terrain)
        if terrain_line is not None:
            print(terrain_line, flush=True)
        if args.explain:
            print(explain(plan.search, scenario.terrain_model), flush=True)
        written("plan", output)
        if args.figure:
            written("figure", args.figure)
        if not (args.spawn or args.serve):    # a viewer was shown already
            open_hint(args.rrd, output)
    finally:
        if recorder is not None:
            recorder.abort()   # no half-written recording after an error or Ctrl-C
    return 0


def check_plan_outputs(args, output):
    """Every file one plan will write, checked before the solve (planner/commands/outputs.py)."""
    check_output_file(output, "-o", JSON_SUFFIX, otherwise=f", or {output}/ to plan into that directory (batch mode)")
    if args.rrd:
        check_output_file(args.rrd, "--rrd", RRD_SUFFIX)
    if args.figure:
        check_output_file(args.figure, "--figure", PNG_SUFFIX)


def _attempt_line(attempts, allowed):
    """Which attempt verified, of those the scenario allows; a goal plan's candidate may have needed the
    search's retries beyond them (`planner.strategy.evaluate`)."""
    if not attempts:
        return "  not verified"
    count, name = len(attempts), attempts[-1]["name"]
    if count <= allowed:
        return f"  attempt {count} of {allowed} ({name}) verified"
    return f"  attempt {count} ({name}) verified, after the scenario's {allowed} and the search's retries"


def summary(plan):
    """The lines printed after a solve: status, cost and its terms, iterations, times, smallest margins."""
    solver = plan.solver
    terms = ", ".join(f"{name} {t['value']:.6g} x {t['weight']:g}" for name, t in plan.cost_terms.items())
    margins = ", ".join(f"{name} {margin_text(entry['value'])}" for name, entry in plan.worst_margins().items())
    return "\n".join([
        f"{plan.scenario['name']}: {plan.status}, cost {plan.cost:.10g} = {terms}",
        _attempt_line(solver["attempts"], plan.scenario["solver"]["attempts"]),
        f"  {solver['iterations']} Ipopt iterations ({_status_words(plan.status, solver['return_status'])}), Ipopt "
        f"{solver['solve_time_s']:.3f} s, "
        f"build {solver['build_time_s']:.3f} s; {sum(len(p.knots) for p in plan.phases)} knots in "
        f"{len(plan.phases)} phases",
        f"  smallest margins (a margin >= 0 means its condition holds; \"0 at its bound\" means within {TOL:g} of 0, "
        f"the tolerance of climb verify): {margins}",
        timing_line(plan),
        *([] if plan.search is None else [search_line(plan.search)]),
    ])


def _status_words(status, return_status):
    """Ipopt's return status as the plan's user reads it: a "feasible" plan is one whose solve did not converge but
    whose last iterate passed the verification, whatever Ipopt said of it."""
    if status == "feasible":
        return f"did not converge: Ipopt stopped with {return_status}; its last iterate verifies"
    return return_status


def _phase_name(phase):
    return phase["kind"] if phase["swing_leg"] is None else f"swing (leg {phase['swing_leg']})"


SUMMARY_PHASES = 9   # phases listed by the timing line; the rest are in the plan file


def timing_line(plan):
    """The summary lines of the plan's timing: total and per-phase durations, peaks and reserve, or why it is
    untimed."""
    timing = plan.timing
    if timing is None:
        return "  untimed"
    if timing["total"] is None:
        return f"  untimed: {timing['untimed']}"
    listed = timing["phases"]
    if len(listed) > SUMMARY_PHASES:     # a long climb: the first phases and the last, not a screenful
        listed = [*listed[:SUMMARY_PHASES - 2], None, listed[-1]]
    phases = ", ".join(f"... ({len(timing['phases']) - SUMMARY_PHASES + 1} more phases)" if ph is None
                       else f"{_phase_name(ph)} {ph['duration']:.3g}" for ph in listed)
    samples = len(plan.trajectory["samples"])
    how = {"fly-through": "fly-through: at rest at liftoff and touchdown only, corners blended",
           "stop-and-go": "stop-and-go: at rest at every knot, minimum-jerk intervals"}.get(timing["profile"],
                                                                                           timing["profile"])
    lines = [f"  climb time {timing['total']:.4g} s ({how}; the fastest the inertial budget and limits allow): "
             f"{phases} s; {samples} trajectory samples at >= {plan.trajectory['rate']:g} Hz"]
    motion = motion_text(timing)
    if motion is not None:
        lines.append(f"  {motion}")
    return "\n".join(lines)
