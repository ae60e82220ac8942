"""The cost a plan stores, recomputed from its own motion (condition ``cost`` of `climb verify`).

Users run regression tests on optimal costs, so the stored ``cost`` and every entry of ``cost_terms``
({weight, value, weighted}) are recomputed with numpy from the plan's knots, never from the NLP's cost
bodies (`planner.nlp.cost`, CasADi), and compared:

==========  ==========================================================================  ==================
term        recomputed from the file                                                    compared
==========  ==========================================================================  ==================
robustness  ``-mean_k sigma_k``, which cannot be recomputed exactly: sigma_k, the      every plan: the
            NLP's force margin of knot k, is not stored. Every cone-edge multiplier     bounds; optimal
            of the knot (its touchdown instant's too) is >= sigma_k >= 0, and the       plans with a
            file stores their smallest, m_k (``margins.robust_equilibrium``, itself     positive weight:
            recomputed from the stored forces by `planner.verify.stored`), so           = -mean_k m_k to
            -mean m_k <= value <= 0. At an optimum the cost pushes each sigma_k up      the complementarity
            to m_k, up to the complementarity Ipopt leaves (``solver.tol`` per knot,   of solver.tol
            in cost units, whatever the weight). A "feasible" plan, stopped before
            convergence, may keep sigma_k below m_k: only the bounds apply.
sliding     ``sum delta_theta^2`` over the swing knots after liftoff and the touchdown  value
            knots, delta_theta of eq. 25 from the knot's COM and its swing's liftoff
            stance (`planner.verify.stored.predicted_rotation`)
smoothness  ``sum_k |base_{k+1} - base_k|^2 + sum_legs |pad_{k+1} - pad_k|^2`` from     value
            the stored base and pads (a pad at rest adds 0, as in the NLP)
swings      [goal] plans: the number of swing phases, at ``goal.swing_cost`` each        value
==========  ==========================================================================  ==================

Each term must be stored (and no other), with the scenario's weight (``[cost]``, ``goal.swing_cost``),
``weighted = weight x value``, and ``cost`` is the sum of the weighted terms. Tolerance (measured on the
shipped plans): a stored number fails when it is off by more than `COST_TOL` = 1e-6 (cost units, like
the other stored values of `planner.verify.stored`). The recomputed sliding and smoothness agree to
rounding (4e-18 and 1e-14), the weighted sum with the stored cost to 2e-16. The robustness of an optimal
plan matches -mean m_k to 9e-9 on the shipped plans (ledge) and 3.9e-8 on the 580 knots of
``bench/long_climb.toml --steps 64``, far inside the allowance max(`COST_TOL`, knots x solver.tol) =
5.8e-6 there (Ipopt's bound relaxation of 1e-8 also lets a multiplier dip that much below sigma_k, hence
the bounds' tolerance).
"""

import math

import numpy as np

from models.errors import ModelInputError

from planner.nlp.cost import TERMS
from planner.verify.stored import predicted_rotation

CONDITION = "cost"
COST_TOL = 1e-6    # [cost units] a stored cost number must match its recomputation to this
SWINGS = "swings"  # the term `planner.plan.document` adds to a [goal] plan's cost


def check_cost(plan, scenario, check, knots):
    """Record ``cost`` for the stored cost and every stored cost term of ``plan`` on ``check`` (`planner.verify.knots`'s
    checker), against ``scenario`` (the `planner.inputs.scenario.Scenario` checked against). ``knots``: the plan's
    `planner.verify.stored.stored_knots`, after `planner.verify.stored.check_stored` set their multipliers."""
    check.at(None, None, None)
    stored = plan.cost_terms if isinstance(plan.cost_terms, dict) else {}
    expected = _weights(scenario)
    if set(stored) != set(expected):
        check.fail(CONDITION, None, f"cost_terms names {sorted(stored)}; this plan's cost has the terms "
                                    f"{sorted(expected)} (planner/nlp/cost.py)")
    values = {"sliding": lambda: _sliding(knots), "smoothness": lambda: _smoothness(plan),
              "swings": lambda: float(sum(phase.kind == "swing" for phase in plan.phases))}
    total = 0.0
    for name in sorted(set(stored) & set(expected)):
        term = stored[name]
        weight, value, weighted = (_number(term.get(key)) if isinstance(term, dict) else None
                                   for key in ("weight", "value", "weighted"))
        if None in (weight, value, weighted):
            check.fail(CONDITION, None, f"cost_terms.{name} must hold finite numbers weight, value and weighted")
            continue
        total += weighted
        _match(check, f"cost_terms.{name}.weight", weight, expected[name], "the scenario gives")
        _match(check, f"cost_terms.{name}.weighted", weighted, weight * value, "its weight x value is")
        if name == "robustness":
            _check_robustness(plan, scenario, check, knots, value, weight)
            continue
        try:
            recomputed = values[name]()
        except ModelInputError as error:      # e.g. a liftoff off its equilibrium line: no eq. 25 there
            check.fail(CONDITION, None, f"cost_terms.{name}.value cannot be recomputed: {error}")
            continue
        _match(check, f"cost_terms.{name}.value", value, recomputed, "the plan's knots give")
    cost = _number(plan.cost)
    if cost is None:
        check.fail(CONDITION, None, f"cost = {plan.cost!r} is not a finite number")
    else:
        _match(check, "cost", cost, total, "the sum of the weighted cost_terms is")


def _weights(scenario):
    """``{term name: its weight}`` of the scenario's cost (`planner.nlp.cost.TERMS`, and swings for a [goal])."""
    weights = {name: float(getattr(scenario.cost, name)) for name in TERMS}
    if scenario.goal is not None:
        weights[SWINGS] = float(scenario.goal.swing_cost)
    return weights


def _sliding(knots):
    """``sum delta_theta^2`` [rad^2] over the knots where the sliding cone applies (module docstring)."""
    rotations = [predicted_rotation(state) for _, state in knots]
    return float(sum(r * r for r in rotations if r is not None))


def _smoothness(plan):
    """``sum |base_{k+1} - base_k|^2 + sum |pad_{k+1} - pad_k|^2`` [m^2] over consecutive knots of the plan."""
    knots = [knot for _, _, knot in plan.knots]
    bases = np.array([knot.base for knot in knots], dtype=float)
    pads = np.array([knot.pads for knot in knots], dtype=float)
    return float(np.sum(np.diff(bases, axis=0) ** 2) + np.sum(np.diff(pads, axis=0) ** 2))


def _check_robustness(plan, scenario, check, knots, value, weight):
    """The robustness value against the smallest multipliers m_k of every knot (module docstring)."""
    smallest = [None if state.multipliers is None else float(np.min(state.multipliers)) for _, state in knots]
    count = sum(len(phase.knots) for phase in plan.phases)
    if len(smallest) != count or None in smallest:
        check.fail(CONDITION, None, "cost_terms.robustness.value cannot be recomputed: some knot has no forces "
                                    "of its contacts (stored_values says which)")
        return
    bound = -float(np.mean(smallest))     # -mean m_k: the value's lower bound, and its value at an optimum
    outside = max(bound - value, value, 0.0)
    if outside > COST_TOL or not (plan.status == "optimal" and weight > 0):
        check.match(CONDITION, outside, lambda: (
            f"stored cost_terms.robustness.value = {value:.10g} must lie in [{bound:.10g}, 0]: minus the mean force "
            f"margin, each knot's margin between 0 and its smallest stored cone-edge multiplier"), COST_TOL)
        return
    # at an optimum each margin sits on its smallest multiplier, to the complementarity Ipopt's tol allows
    allowed = max(COST_TOL, count * scenario.solver.tol)
    gap = weight * abs(value - bound)
    check.match(CONDITION, gap, lambda: (
        f"stored cost_terms.robustness.value = {value:.10g} but minus the mean over the knots of their smallest "
        f"stored cone-edge multiplier is {bound:.10g}: {gap:.3g} in cost units, more than an optimum leaves "
        f"({allowed:.3g}: solver.tol over {count} knots)"), allowed)


def _match(check, path, stored, expected, source):
    gap = abs(stored - expected)
    check.match(CONDITION, gap, lambda: f"stored {path} = {stored:.10g} but {source} {expected:.10g}", COST_TOL)


def _number(value):
    """A finite float, or None (null, not a number, not finite)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    value = float(value)
    return value if math.isfinite(value) else None
