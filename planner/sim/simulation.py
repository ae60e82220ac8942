"""`simulate_plan`: a timed plan executed by the simulated robot, measured and judged.

Reads nothing but the `planner.plan.document.Plan` (its embedded scenario, its timed motion); builds the robot
(`planner.sim.robot`) and its MuJoCo model (`planner.sim.mjcf`), runs it (`planner.sim.engine`), measures the
run (`planner.sim.measure`) and judges it (`planner.sim.verdict`). The plan should have passed `climb verify`
(the command checks it first); an untimed plan has no motion to run.
"""

import math
import time
from dataclasses import dataclass

from planner.base.errors import PlanFileError, UsageError
from planner.plan.reader import scenario_from_dict
from planner.sim.measure import measure
from planner.sim.reference import reference
from planner.sim.robot import sim_robot
from planner.sim.verdict import verdict


@dataclass(frozen=True)
class Simulation:
    """One run of a plan: what was simulated, what was measured, the verdict."""

    plan: object              # the `planner.plan.document.Plan`
    scenario: object          # its `planner.inputs.scenario.Scenario`
    robot: object             # the `planner.sim.robot.SimRobot`
    speed: float              # the plan played this many times faster
    mu_scale: float           # every segment's friction times this
    feedforward: bool         # the servos press with the plan's contact forces (`planner.sim.engine.contact_feedforward`)
    reference: object         # `planner.sim.reference.Reference`
    record: object            # `planner.sim.engine.Record`
    measures: object          # `planner.sim.measure.Measures`
    verdict: object           # `planner.sim.verdict.Verdict`
    wall_time: float          # [s] the MuJoCo run's wall-clock time

    @property
    def climb_time(self):
        """[s] the simulated duration of the plan (its climb time over ``speed``)."""
        return self.reference.duration / self.speed

    @property
    def real_time_factor(self):
        """Simulated seconds per wall-clock second of the run."""
        return self.climb_time / self.wall_time


def check_factor(value, option, minimum, strict):
    """``value`` as a float, or `UsageError` naming ``option`` unless it is finite and > (``strict``) or >=
    ``minimum``."""
    ok = math.isfinite(value) and (value > minimum if strict else value >= minimum)
    if not ok:
        relation = ">" if strict else ">="
        raise UsageError(f"{option} {value!r}: must be a finite number {relation} {minimum:g}")
    return float(value)


def check_simulable(plan, source="the plan"):
    """Raise `PlanFileError` naming ``source`` unless the simulator can run ``plan``: it has a timed motion with its
    time law (`planner.plan.timing.law`) and pads with mass (MuJoCo wants a mass in every moving body)."""
    if plan.untimed_reason is not None:
        raise PlanFileError(f"{source}: has no timed trajectory to simulate ({plan.untimed_reason}); plan the "
                            f"scenario again with climb plan")
    if plan.trajectory["samples"].s is None:
        raise PlanFileError(f"{source}: its trajectory samples carry no path parameter s, the time law the simulator "
                            f"follows (a file from before the fly-through timing); plan the scenario again with "
                            f"climb plan")
    pad_mass = plan.scenario["robot"]["pad_mass"]
    if pad_mass <= 0.0:
        raise PlanFileError(f"{source}: robot.pad_mass = {pad_mass:g} kg: the simulator needs pads with mass "
                            f"(MuJoCo wants a mass in every moving body); plan with robot.pad_mass > 0")


def simulate_plan(plan, speed=1.0, mu_scale=1.0, feedforward=True):
    """Run the timed ``plan`` on the simulated robot, ``speed`` times faster, with every friction coefficient
    times ``mu_scale``, the servos pressing with the plan's contact forces unless ``feedforward`` is False
    (position servos only); returns a `Simulation`. Raises `PlanFileError` for a plan without a trajectory or whose
    robot the simulator cannot build, `UsageError` for a bad ``speed`` or ``mu_scale``, and
    `planner.base.errors.MissingExtraError` (naming climb[sim]) when MuJoCo is not installed."""
    speed = check_factor(speed, "--speed", 0.0, strict=True)
    mu_scale = check_factor(mu_scale, "--mu-scale", 0.0, strict=False)
    check_simulable(plan)
    scenario = scenario_from_dict(plan.scenario)
    from planner.sim import engine      # MuJoCo, the optional extra, only now

    robot = sim_robot(scenario.robot, scenario.gravity)
    ref = reference(plan, scenario.terrain_model)
    start = time.perf_counter()
    record = engine.run(scenario, robot, ref, speed, mu_scale, feedforward)
    wall = time.perf_counter() - start
    measures = measure(record, ref, scenario, robot, speed)
    return Simulation(plan=plan, scenario=scenario, robot=robot, speed=speed, mu_scale=mu_scale,
                      feedforward=feedforward, reference=ref,
                      record=record, measures=measures, verdict=verdict(measures, scenario), wall_time=wall)
