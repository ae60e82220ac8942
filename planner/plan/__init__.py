"""The plan's data model and its file: what a plan is, whoever made it.

Owns the `Plan` (`document`: knots, phases, margins, the JSON it writes, `plan_from_solution`), the plan
file's reader (`reader`: every schema from climb.plan/1, checked field by field), the bodies' mass model
(`body`), the gait's phases and knots (`schedule`), the motion between knots (`motion`) and the time law
(`timing`). Its schema lives in `schemas/`.
May import `models`, `planner.base` and `planner.inputs`; never the NLP, the verifier or the commands, so
`viz` and `planner.sim` can read plans without them.
"""
