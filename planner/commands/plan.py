"""`climb plan SCENARIO [-o plan.json] [--steps N] [--keep-failed] [--rrd FILE | --spawn | --serve] [--figure PNG]`.

Plans a climb with the 3-2-3 gait.

Prints a live progress line (iteration, objective, infeasibility) on stderr
and a summary (status, cost and its terms, iterations, times) on stdout, then
writes the plan file, once `planner.verify` (what `climb verify` runs) has
re-checked it independently of the NLP. Solve attempts run in a fixed order until
one verifies (`planner.strategy`); a verified iterate is a plan whatever Ipopt's
status (marked "feasible" when Ipopt did not converge). When no attempt verifies:
exit 3 with a diagnosis of the first attempt (the phase, knot and constraint
family with the largest violation, or the failed verification) and the list of
attempts, and no plan file unless --keep-failed writes it marked "failed".
"""

import argparse
import sys

from viz.options import add_viewer_arguments, wants_viewer

from ..diagnosis import diagnose
from ..plan import plan_from_solution
from ..scenario import load_scenario
from ..strategy import plan_scenario


def register(subparsers):
    parser = subparsers.add_parser("plan", help="plan a climb from a scenario file", description=__doc__)
    parser.add_argument("scenario", help="scenario file (.toml), e.g. scenarios/zigzag_30.toml")
    parser.add_argument("-o", "--output", default="plan.json", help="plan file to write (default: plan.json)")
    parser.add_argument("--steps", type=_positive, metavar="N", help="number of swings (overrides gait.swings)")
    parser.add_argument("--keep-failed", action="store_true", help="write the plan file, marked failed, "
                                                                   "even when no plan was found")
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


class ProgressLine:
    """The live progress line: overwritten in place on a terminal, every 10th iterate otherwise."""

    def __init__(self, stream=None):
        self.stream = sys.stderr if stream is None else stream
        self.tty, self.last = self.stream.isatty(), None

    def __call__(self, iterate):
        self.last = (f"  iteration {iterate.iteration:4d}   objective {iterate.objective: .6e}   "
                     f"infeasibility {iterate.infeasibility:.2e}")
        if self.tty:
            self.stream.write("\r" + self.last)
            self.stream.flush()
        elif iterate.iteration % 10 == 0:
            print(self.last, file=self.stream, flush=True)

    def close(self):
        if self.tty and self.last is not None:
            self.stream.write("\n")
        elif self.last is not None:
            print(self.last, file=self.stream, flush=True)


def run(args):
    scenario = load_scenario(args.scenario, swings=args.steps)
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
        if plan is None:
            diagnosis = diagnose(solution) if not solution.success else None
            if args.keep_failed:
                plan_from_solution(solution, None if diagnosis is None else diagnosis.to_dict(),
                                   status="failed").write(args.output)
                print(f"failed plan written to {args.output}", file=sys.stderr)
            if recorder is not None:
                # the iterates of a failed solve show why it failed; --serve keeps the viewer up until Ctrl-C
                live, recorder = recorder, None
                live.finish(None, ipopt_history=solution.ipopt_history)
            raise no_plan_error(diagnosis, outcome)
        plan.write(args.output)
        print(summary(plan))
        print(f"plan written to {args.output}")
        if args.figure:
            from viz.plan_figure import write_plan_figure  # matplotlib only when a figure is asked for

            print(f"figure written to {write_plan_figure(plan, args.figure)}")
        if recorder is not None:
            live, recorder = recorder, None   # finish cleans up after itself if it fails
            live.finish(plan, ipopt_history=solution.ipopt_history)
    finally:
        if recorder is not None:
            recorder.abort()   # no half-written recording after an error or Ctrl-C
    return 0


def no_plan_error(diagnosis, outcome):
    """The error of a scenario no attempt could plan: the first attempt's diagnosis (or its failed
    verification), every attempt, and the reminder that failed solves prove nothing."""
    error = outcome.report.error() if diagnosis is None else diagnosis.error()
    tried = "; ".join(f"{a['name']}: {a['return_status']} after {a['iterations']} iterations"
                      for a in outcome.attempts)
    error.args = (f"{error.args[0]}. Attempts ({len(outcome.attempts)}): {tried}. No infeasibility certificate "
                  f"applies, so the problem may still have a plan: try other solver options or a finer "
                  f"scenario",) + error.args[1:]
    return error


def summary(plan):
    """The lines printed after a solve: status, cost and its terms, iterations, times, smallest margins."""
    solver = plan.solver
    terms = ", ".join(f"{name} {t['value']:.6g} x {t['weight']:g}" for name, t in plan.cost_terms.items())
    margins = ", ".join(f"{name} {entry['value']:.3g}" for name, entry in plan.worst_margins().items())
    return "\n".join([
        f"{plan.scenario['name']}: {plan.status}, cost {plan.cost:.10g} = {terms}",
        f"  attempt {len(solver['attempts'])} of {plan.scenario['solver']['attempts']} "
        f"({solver['attempts'][-1]['name']}) verified" if solver["attempts"] else "  not verified",
        f"  {solver['iterations']} Ipopt iterations ({solver['return_status']}), Ipopt {solver['solve_time_s']:.3f} s, "
        f"build {solver['build_time_s']:.3f} s; {sum(len(p.knots) for p in plan.phases)} knots in "
        f"{len(plan.phases)} phases",
        f"  smallest margins (>= 0 holds; see planner.plan.MARGINS): {margins}",
        timing_line(plan),
    ])


def _phase_name(phase):
    return phase["kind"] if phase["swing_leg"] is None else f"swing (leg {phase['swing_leg']})"


def timing_line(plan):
    """The summary line of the plan's timing: total and per-phase durations, or why it is untimed."""
    timing = plan.timing
    if timing is None:
        return "  untimed"
    if timing["total"] is None:
        return f"  untimed: {timing['untimed']}"
    phases = ", ".join(f"{_phase_name(ph)} {ph['duration']:.3g}" for ph in timing["phases"])
    samples = len(plan.trajectory["samples"])
    return (f"  climb time {timing['total']:.4g} s (minimum for the inertial budget and limits, minimum-jerk "
            f"intervals): {phases} s; {samples} trajectory samples at >= {plan.trajectory['rate']:g} Hz")
