"""Goal-directed footholds: the contact-sequence search that chooses the target segments and the number of
swings of a scenario with a ``[goal]`` (`planner.footholds.search`, `planner.footholds.graph`)."""
