"""What to solve, in which order, until a plan verifies.

Owns the attempts for one contact sequence (`attempts`: `plan_scenario`, the fixed order of initial guesses
and barrier strategies), and for a scenario with a ``[goal]`` the search of contact sequences
(`goal_search` over the graph of `graph`, explained by `explain`), which plans its candidates with the
attempts it is given.
May import everything below it: `models`, `planner.base`, `planner.inputs`, `planner.plan`, `planner.nlp`,
`planner.verify`.
"""
