"""climb's planner: scenario files, the CasADi/Ipopt transcription of the 3-2-3 gait, plans, the CLI.

Its sub-packages, bottom first, each importing only those before it in this list (docs/DESIGN.md, "Shape of the code";
tests/test_architecture.py reads every import and fails on one against the arrows):

* `planner.base`: errors, interrupts, atomic writes, text and TOML readers (imports nothing of climb);
* `planner.inputs`: scenario, profile and stance files -> validated dataclasses;
* `planner.plan`: the plan's data model and its file (bodies, schedule, motion, timing, reader);
* (`viz`, beside planner, reads plans: it imports `models`, `planner.base`, `planner.inputs`, `planner.plan`);
* `planner.nlp`: one solve (transcription, constraints, cost, guess, Ipopt, certificates);
* `planner.verify`: the verifier (`verify_plan`), which trusts nothing it can recompute;
* `planner.strategy`: attempts and the goal search, until a plan verifies;
* `planner.batch`, `planner.golden`, `planner.sweeps`, `planner.sim`: jobs made of plans;
* `planner.commands` and `planner.cli`: the command line, on top of everything (and of `viz`).

The public names below are imported on first use (`models.lazy`), so `import planner` does not
load casadi. docs/plan-file.md, "Python API", shows them in use.
"""

from models.lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    ".inputs.scenario": ["load_scenario", "Scenario"],
    ".inputs.stance": ["load_stance", "Stance"],
    ".strategy.attempts": ["plan_scenario", "Outcome"],
    ".batch": ["plan_many", "BatchResult"],
    ".plan.document": ["Plan", "MARGINS"],
    ".plan.reader": ["read_plan"],
    ".verify.knots": ["verify_plan", "Report"],
    ".sim.simulation": ["simulate_plan", "Simulation"],
    ".base.errors": ["ClimbError", "ScenarioError", "PlanFileError", "OutputError", "UsageError", "MissingExtraError",
                "InfeasibleError", "SolverError"],
})
