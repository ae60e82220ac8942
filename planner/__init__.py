"""climb's planner: scenario files, the CasADi/Ipopt transcription of the 3-2-3 gait, plans, the CLI.

The public names below are imported on first use (`models.lazy`), so `import planner` does not
load casadi. docs/plan-file.md, "Python API", shows them in use.
"""

from models.lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    ".scenario": ["load_scenario", "Scenario"],
    ".stance": ["load_stance", "Stance"],
    ".strategy": ["plan_scenario", "Outcome"],
    ".batch": ["plan_many", "BatchResult"],
    ".plan": ["Plan", "MARGINS"],
    ".plan_reader": ["read_plan"],
    ".verify": ["verify_plan", "Report"],
    ".sim.simulation": ["simulate_plan", "Simulation"],
    ".errors": ["ClimbError", "ScenarioError", "PlanFileError", "OutputError", "UsageError", "MissingExtraError",
                "InfeasibleError", "SolverError"],
})
