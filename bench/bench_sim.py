"""climb simulate (planner/sim): the MuJoCo run of the default plan against its climb time.

The default plan (zigzag_30) is planned once, then simulated `RUNS` times: the median wall time of the MuJoCo
run alone (`Simulation.wall_time`: the servo loop and the records, the model built) gives the real-time factor,
simulated climb time over wall time; measuring and judging the run, and the rerun recording, are timed apart.
The machines are shared: medians, the spread in the note, and the same factor on the process's CPU time, which
other load on the machine disturbs less.
"""

import statistics
import tempfile
import time
from pathlib import Path

from bench.harness import Result, at_least
from planner.inputs.scenario import load_scenario
from planner.nlp.solve import solve
from planner.plan.document import plan_from_solution
from planner.sim import simulate_plan
from planner.sim.engine import RECORD_EVERY
from planner.sim.measure import measure
from planner.sim.mjcf import TIMESTEP
from planner.sim.verdict import verdict

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = ROOT / "scenarios" / "zigzag_30.toml"
RUNS = 5


def run():
    plan = plan_from_solution(solve(load_scenario(DEFAULT)))
    sims, cpus = [], []
    for _ in range(RUNS):
        start = time.process_time()
        sims.append(simulate_plan(plan))
        cpus.append(time.process_time() - start)
    sim = sims[0]
    walls = [s.wall_time for s in sims]
    wall = statistics.median(walls)
    steps = (sim.climb_time + sim.record.settle) / TIMESTEP     # the settle before the clock included
    start = time.perf_counter()
    for _ in range(3):
        verdict(measure(sim.record, sim.reference, sim.scenario, sim.robot, sim.speed), sim.scenario)
    judged = (time.perf_counter() - start) / 3
    from planner.sim.recording import write_simulation_rrd

    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        write_simulation_rrd(sim, Path(folder) / "sim.rrd")
        recorded = time.perf_counter() - start
    spread = f"median of {RUNS}: min {min(walls):.2f} s, max {max(walls):.2f} s"
    return [
        Result("MuJoCo run of zigzag_30", wall, "s", note=f"{sim.climb_time:.2f} s of climb plus a "
               f"{sim.record.settle:g} s settle, {steps:.0f} steps of {TIMESTEP * 1e6:g} us; {spread}; "
               f"executed: {sim.verdict.executed}"),
        at_least("real-time factor (climb time / wall time)", sim.climb_time / wall, "x", 1.0,
                 note="simulated seconds per second of the run"),
        Result("real-time factor on CPU time (climb time / CPU time of simulate_plan)",
               sim.climb_time / statistics.median(cpus), "x", note=f"median of {RUNS}; the run, measuring and "
               f"judging it; min {min(cpus):.2f} s, max {max(cpus):.2f} s of CPU"),
        Result("wall time per MuJoCo step, servo loop included", wall / steps * 1e6, "us",
               note=f"a record of the state every {RECORD_EVERY} steps"),
        Result("measuring and judging the run", judged * 1e3, "ms", note=f"{len(sim.measures.time)} records"),
        Result("rerun recording of the run (plan and simulated robot)", recorded, "s"),
    ]
