"""Constraint families of the NLP, one per module; each docstring says where it is enforced.

Every module exposes ``constrain(problem) -> list[Rows]`` and may record named
per-knot expressions in ``problem.report`` as ``name -> (knot ids, SX matrix with
one column per knot)`` for the plan and the cost. A family maps its `models`
twin over the knots where it applies (`casadi.Function.map`), so the twin's
graph is built once per family, not once per knot.
"""

from planner.nlp.constraints import (clearance, equilibrium, footprint, legs, liftoff, reach, sliding, strong,
                                     three_leg, touchdown)

FAMILIES = (equilibrium, touchdown, strong, three_leg, liftoff, sliding, footprint, reach, clearance, legs)
