"""The verifier: `planner.verify.knots.verify_plan` is its one entry point; it trusts nothing it can recompute.

Owns the checks at the knots (`knots`), of the stored values against their recomputation (`stored`), of the
motion between knots (`motion`: exact geometry), of strong equilibrium (`strong`), of the time law
(`timing`, with the blended corners of `flythrough`) and of the cost (`cost`).
May import `models`, `planner.base`, `planner.inputs`, `planner.plan` and, for the cost's terms only,
`planner.nlp.cost`; nothing above.
"""
