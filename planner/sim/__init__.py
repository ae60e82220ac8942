"""A plan executed by a simulated robot (docs/simulate.md): `climb simulate`, in MuJoCo.

The robot is a multibody: a free planar base, three legs of actuated joints with position servos, pads with
the scenario's sole curvature on the scenario's terrain with its friction. It follows a plan's timed motion;
what it does is measured and judged against stated thresholds. The modules, in the order of a run:

* `planner.sim.robot`: the simulated robot's numbers (masses, inertias, servo gains and limits, soles);
* `planner.sim.mjcf`: its MuJoCo model as MJCF text;
* `planner.sim.reference`: the plan's timed motion as servo references;
* `planner.sim.engine`: the MuJoCo run, the only module importing MuJoCo (the optional extra climb[sim]);
* `planner.sim.measure`: the measured quantities; `planner.sim.verdict`: the thresholds and the verdict;
* `planner.sim.simulation`: `simulate_plan`, all of the above; `planner.sim.report`: summary, JSON, CSV;
* `planner.sim.recording`: the run as a rerun recording, over the plan's (drawn by `viz`).

It reads plans through `planner.plan` and draws with `viz`; it never imports the NLP or the verifier.

Nothing else of climb imports this package but `climb simulate`, so `models`, the planner and its other
commands never load MuJoCo.
"""

from models.lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {".simulation": ["simulate_plan", "Simulation"]})
