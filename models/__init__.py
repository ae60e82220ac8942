"""climb's physics: frictional equilibrium regions (Or & Rimon) and stance stability (Rimon et al.).

Numbers in, numbers out, plus CasADi symbolic twins for the planner. Nothing here
imports `planner` or `viz`. The names below are imported on first use (`models.lazy`);
strong equilibrium is `models.strong_equilibrium.strong_equilibrium` (the function has
its module's name, so the package cannot export it).
"""

from .lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    ".contact": ["Contact", "Wrench", "WrenchBox"],
    ".errors": ["ClimbError", "ModelInputError"],
    ".terrain": ["Terrain"],
    ".equilibrium": ["feasible_region", "robust_region", "pairwise_region", "in_equilibrium",
                     "equilibrium_multipliers", "Strip", "RobustRegion"],
    ".stability": ["equilibrium_region", "stable_region", "frictionless_multipliers", "relative_curvature",
                   "Region"],
    ".sliding": ["sliding_cone", "exact_excursion", "SlidingCone"],
    ".internal_force": ["required_internal_force"],
    ".necessary": ["necessary_condition_holds", "zigzag_two_contact_force_closure_mu",
                   "zigzag_first_liftoff_robust_mu"],
})
