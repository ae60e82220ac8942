"""Cost of viewing: live rerun streaming of the default solve (target: <= 10 % of the solve time),
logging a plan to an .rrd file, and the matplotlib figure of a plan.

Solves alternate between variants (no listener, a no-op listener, `viz.live.LiveRecorder` writing an
.rrd) so machine drift hits them alike; each time is the median of `REPEAT` solves with the
solver already built. The streaming time includes sending the last buffered iterates.
"""

import os
import statistics
import tempfile
import time
from pathlib import Path

from bench.harness import Result, at_most, median_seconds

SCENARIO = Path(__file__).resolve().parent.parent / "scenarios" / "zigzag_30.toml"
REPEAT = 15


def _timed(fn):
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def run():
    from planner.plan.document import plan_from_solution
    from planner.inputs.scenario import load_scenario
    from planner.nlp.solve import solve
    from viz.live import LiveRecorder
    from viz.plan_figure import write_plan_figure
    from viz.recording import write_rrd

    scenario = load_scenario(SCENARIO)
    solution = solve(scenario)                       # builds and caches the solver
    plan = plan_from_solution(solution)
    samples = {"none": [], "noop": [], "live": [], "setup": [], "inside": [], "finish": []}
    with tempfile.TemporaryDirectory() as tmp, open(os.devnull, "w") as quiet:
        rrd = os.path.join(tmp, "live.rrd")
        for _ in range(REPEAT):
            samples["none"].append(_timed(lambda: solve(scenario)))
            samples["noop"].append(_timed(lambda: solve(scenario, listener=lambda iterate: None)))
            started = time.perf_counter()
            recorder = LiveRecorder(scenario, rrd=rrd, out=quiet)
            samples["setup"].append(time.perf_counter() - started)

            inside = [0.0]

            def hook(iterate, recorder=recorder, inside=inside):
                start = time.perf_counter()
                recorder(iterate)
                inside[0] += time.perf_counter() - start

            def live(recorder=recorder, inside=inside):
                solve(scenario, listener=hook)
                inside[0] += _timed(recorder.flush)
            samples["live"].append(_timed(live))
            samples["inside"].append(inside[0])
            samples["finish"].append(_timed(lambda recorder=recorder: recorder.finish(None)))
        median = {k: statistics.median(v) for k, v in samples.items()}
        rrd_plan = median_seconds(lambda: write_rrd(plan, os.path.join(tmp, "plan.rrd")), repeat=3, number=1)
        figure = median_seconds(lambda: write_plan_figure(plan, os.path.join(tmp, "plan.png")), repeat=3, number=1)
    iterations = solution.iterations
    over_noop = 100.0 * (median["live"] / median["noop"] - 1.0)
    over_none = 100.0 * (median["live"] / median["none"] - 1.0)
    whole = median["setup"] + median["live"] + median["finish"]
    return [
        Result("solve zigzag_30, no listener", median["none"] * 1e3, "ms", note=f"{iterations} Ipopt iterations"),
        Result("solve zigzag_30, no-op listener", median["noop"] * 1e3, "ms",
               note="the planner's hook converts every iterate to arrays (the CLI progress line pays this too)"),
        Result("solve zigzag_30, live streaming to .rrd", median["live"] * 1e3, "ms",
               note="every iterate on ipopt_iter, buffered, sent as columns"),
        Result("LiveRecorder set-up (.rrd sink, blueprint, terrain)", median["setup"] * 1e3, "ms",
               note="before the solve"),
        at_most("live streaming overhead vs no-op listener", over_noop, "%", 10.0,
                note="end to end, medians; noisy on a loaded machine"),
        at_most("time inside LiveRecorder (hook + last flush) / solve", 100.0 * median["inside"] / median["noop"],
                "%", 10.0, note="the recorder's own cost, measured directly"),
        at_most("live streaming overhead vs no listener", over_none, "%", 10.0,
                note="includes the planner's per-iterate conversion"),
        Result("recording end to end (set-up + solve + finish) vs no listener",
               100.0 * (whole / median["none"] - 1.0), "%",
               note="what `climb plan --rrd` pays over a plain solve, set-up and closing the file included"),
        Result("write_rrd(plan) zigzag_30", rrd_plan * 1e3, "ms", note="22 knots, regions recomputed with models"),
        Result("write_plan_figure(plan) zigzag_30", figure * 1e3, "ms"),
    ]
