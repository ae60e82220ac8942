"""One solve of the 3-2-3 gait: the CasADi multiphase transcription and Ipopt.

Owns the transcription (`transcription`, `layout`, `assembly`, `derivative_cache`, `recent`), the constraint
families (`constraints`, one per module), the cost (`cost`), the initial guess (`initial_guess`), the stance
selection of strong equilibrium (`strong_selection`), the solve with its pre-checks (`solve`), the
infeasibility certificates (`certificates`) and the diagnosis of a failed solve (`diagnosis`).
May import `models`, `planner.base`, `planner.inputs` and `planner.plan`; it never verifies (`planner.verify`)
and never chooses what to solve (`planner.strategy`).
"""
