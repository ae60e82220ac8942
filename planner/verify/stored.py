"""The values a plan file stores for its users, recomputed (condition ``stored_values`` of `climb verify`).

A plan stores, at every knot, numbers derived from its configuration that the
viewer and the figures show: contact forces, frictionless multipliers, kappa_G,
the margins of `planner.plan.document.MARGINS` and the predicted sliding. `check_stored`
recomputes each one with the numeric `models` code only (never CasADi, never the
transcription), from the contacts rebuilt from the terrain and the knot's COM,
base and pads (which `planner.verify.knots` checks), and fails ``stored_values`` where
a stored value disagrees, or is null where a number is expected or vice versa:

=============================  ============================================================  =====================
stored field                   recomputed as (paper)                                         where (null elsewhere)
=============================  ============================================================  =====================
forces                         not recomputed (eq. 1 has many solutions) but checked: per    every knot
                               box vertex they balance the wrench M g (p, -1) and the
                               torque M g q about the COM (Or & Rimon eq. 1), and each is
                               in its friction cone (both `Contact.edges` multipliers >= 0)
lambdas                        `frictionless_multipliers` (Rimon et al. eq. 1, eq. 21)       every knot
kappa_G                        `relative_curvature` (eq. 20)                                 liftoff knots
margins.robust_equilibrium     sigma: the smallest cone-edge multiplier of the stored        every knot
                               forces over box vertices and contacts, / (M g)
margins.strong_equilibrium     the closed-form strong margin over the box vertices, the      every knot (strong
                               touchdown instant included, minus stability.strong_margin     plans)
margins.three_leg_lambda       min_i lambda_i - stability.lambda_margin                      stance knots
margins.liftoff_curvature      -kappa_G - stability.kappa_margin (eq. 20)                    liftoff knots
margins.bounded_sliding        `SlidingCone.margin` of the COM shift from the liftoff COM    swing knots after
                               (Lemma 6.2, theta_max from the sliding tolerance)             liftoff, touchdown
margins.footprint_on_segment   room left on the segment at the far end of the exact          as bounded_sliding
                               excursion (`exact_excursion`), worse contact and end
margins.reach                  min over pads of the distance to the ends of robot.reach      every knot
margins.base_clearance         terrain signed distance of the base - robot.base_clearance    every knot
margins.pad_clearance          that of the swinging pad - robot.pad_clearance                swing knots after
                                                                                             liftoff
predicted_sliding.rotation     delta_theta of eq. 25 for the shift from the liftoff COM      swing knots after
                               (`equilibrium_shift`)                                         liftoff, touchdown
predicted_sliding.footprint    arm_i |delta_theta| per liftoff contact                       as rotation
                               (`sliding_lever_arms`)
predicted_sliding.excursion    the exact signed travel of each footprint along its segment   as rotation
                               at the far end of the excursion (`exact_excursion`)
=============================  ============================================================  =====================

Per-contact values follow the order of the knot's ``contacts`` (the footprints:
that of the swing's liftoff knot), as the viewer reads them. The table is
`VALUES`, one row and one small function per stored number; a new stored field
is a new row. The margins a file's schema does not store (climb.plan/1 and /2:
base_clearance and pad_clearance, `planner.plan.reader.margins_not_stored`) are
not compared; their conditions are checked from the knots all the same.

Tolerances (measured on the shipped plans). The
planner writes these numbers from the same solution, so the recomputed ones agree
to rounding (4e-15); a stored number fails when it is off by more than
`VALUE_TOL` = 1e-6 (metres, radians or weight-relative units). Stored forces
balance their vertex wrench to 1e-9 M g: they fail past `BALANCE_TOL` = 1e-6 M g
(N, and N m per m), or when a cone-edge multiplier is below -tol
(`planner.verify.knots.TOL`, weight-relative). ``margins.robust_equilibrium`` is the smallest cone-edge
multiplier; the NLP's sigma bounds it from below and the robustness cost pushes
sigma up to it, but Ipopt's interior point leaves every excess over sigma
slightly positive, up to 1.8e-6 on long_zigzag (the gap grows as the cost per
knot shrinks), so the plan stores the smallest multiplier itself (touchdown forces
included) and it is compared to `VALUE_TOL` like the rest.
"""

import math
from dataclasses import dataclass

import numpy as np

from models import Contact
from models.contact import check_contacts
from models.errors import ModelInputError
from models.sliding import equilibrium_shift, exact_excursion, robust_sliding_margin, sliding_lever_arms
from models.stability import frictionless_multipliers, relative_curvature

from planner.plan.body import stance_internal_forces
from planner.plan.reader import margins_not_stored, sliding_budget
from planner.verify.strong import StrongDecisions, knot_radius

CONDITION = "stored_values"
VALUE_TOL = 1e-6     # [m] / [rad] / [-] a stored number must match its recomputed value to this
INTERNAL_FORCE_TOL = 1e-5   # [N] a QP optimum from HiGHS (its tolerances are 1e-7 relative, forces ~100 N)
BALANCE_TOL = 1e-6   # [-] / [m] net force and torque / (M g) the stored forces may leave at a box vertex


@dataclass
class StoredKnot:
    """What the stored values of one knot are recomputed from.

    contacts : the loaded contacts rebuilt from the terrain, in the order of ``knot.contacts``
    swing : (liftoff contacts, liftoff COM) where the swing's sliding cone applies, else None
    multipliers : (vertex, contact, edge) cone-edge multipliers / (M g) of the stored forces
    """

    knot: object             # planner.plan.document.PlanKnot
    scenario: object         # planner.inputs.scenario.Scenario
    contacts: tuple
    com: np.ndarray
    stance: bool             # three legs loaded
    liftoff: bool
    swinging: int | None     # the leg whose pad is in the air (swing knots after liftoff)
    cone: bool               # the sliding cone of the running swing applies (swing knots after liftoff, touchdown)
    swing: tuple | None
    swing_footholds: tuple = ()   # (s [m], segment length [m]) of the liftoff contacts, in their order
    carried: tuple | None = None  # touchdown knots: the contacts of the legs that carried the swing
    multipliers: np.ndarray | None = None
    strong_margin: object = None   # the closed-form strong margin over stances x vertices (or the input error)
    internal_force: object = None  # [N] the least-internal-force QPs' largest (or the input error)
    clearances: tuple | None = None   # [m] terrain signed distance of the base and of the swinging pad (or None)
    sliding_budget: object = None     # the WrenchBox tilting the sliding cone (`planner.plan.reader.sliding_budget`)

    @property
    def stances(self):
        """(contacts, com) of the loaded contacts, and of the touchdown instant at a touchdown knot."""
        return [(self.contacts, self.com)] + ([] if self.carried is None else [(self.carried, self.com)])


def check_stored(plan, scenario, points, check, knots=None, decisions=None):
    """Record ``stored_values`` for every stored number of every knot of ``plan`` on ``check``.

    ``scenario``: the `planner.inputs.scenario.Scenario` checked against; ``points``: the
    foothold points recomputed from the terrain; ``check``: `planner.verify.knots`'s checker;
    ``knots``: `stored_knots` of the plan (None: built here); ``decisions``: the plan's
    `planner.verify.strong.StrongDecisions` (None: built here, in strong plans).
    """
    vertices = scenario.disturbance.vertices()
    weight = scenario.robot.total_mass * scenario.gravity
    knots = stored_knots(plan, scenario, points) if knots is None else knots
    _recompute_all(knots, scenario, decisions, check.tol)
    not_stored = {f"margins.{name}" for name in margins_not_stored(plan.schema)}
    rows = [row for row in VALUES if row[0] not in not_stored]
    for where, state in knots:
        check.at(*where)
        state.multipliers = check_forces(check, "forces", state.knot.forces, state.contacts, state.com,
                                         vertices, weight)
        if state.knot.touchdown_forces is not None and where[0] > 0:
            # the touchdown instant's two-leg forces share the knot's robust_equilibrium margin
            # (constraints/touchdown.py)
            swing_leg = plan.phases[where[0] - 1].swing_leg
            carried = tuple(c for c, stored in zip(state.contacts, state.knot.contacts) if stored.leg != swing_leg)
            touchdown = check_forces(check, "touchdown_forces", state.knot.touchdown_forces, carried, state.com,
                                     vertices, weight)
            state.multipliers = (None if state.multipliers is None or touchdown is None
                                 else np.concatenate([state.multipliers.ravel(), touchdown.ravel()]))
        for path, recompute, limit, source in rows:
            try:
                expected = recompute(state)
            except ModelInputError as error:
                check.fail(CONDITION, None, f"cannot recompute stored {path}: {error}")
                continue
            _compare(check, path, _stored(state.knot, path), expected, limit, source)


def stored_knots(plan, scenario, points):
    """``[((phase, kind, index), StoredKnot)]`` of every knot whose contacts can be rebuilt (`_knots`)."""
    return list(_knots(plan, scenario, points))


def strong_stances(knots, scenario):
    """(contacts, com, radius of gyration) of every stance of ``knots`` (`stored_knots`) whose body is finite:
    what `planner.verify.strong.StrongDecisions` decides in one batch."""
    out = []
    for _, state in knots:
        try:
            radius = knot_radius(state.knot, scenario)
        except (ModelInputError, ValueError):
            continue
        out += [(contacts, state.knot.com, radius) for contacts, _ in state.stances]
    return out


def knot_clearances(terrain, knots):
    """``[(signed distance of the base, of the swinging pad or None)]`` [m] of every ``(PlanKnot, swinging leg or
    None)`` of ``knots``, from one `Terrain.signed_distance` evaluation; None when a point is not finite (the
    knots then compute their own, and fail alone)."""
    points = [knot.base for knot, _ in knots] + [knot.pads[leg] for knot, leg in knots if leg is not None]
    try:
        distances = iter(np.atleast_1d(terrain.signed_distance(np.array(points, dtype=float).reshape(-1, 2))).tolist())
    except (ModelInputError, ValueError, TypeError):
        return None
    bases = [next(distances) for _ in knots]
    return [(base, None if leg is None else next(distances)) for base, (_, leg) in zip(bases, knots)]


def _recompute_all(knots, scenario, decisions, tol):
    """The strong margin, the internal force and the clearances of every knot, in batches (`StoredKnot` fields):
    one QP enumeration for all knots; the strong margins from ``decisions`` (built here when None)."""
    states = [state for _, state in knots]
    for state, clearances in zip(states, knot_clearances(scenario.terrain_model,
                                                         [(s.knot, s.swinging) for s in states]) or ()):
        state.clearances = clearances
    weight = scenario.robot.total_mass * scenario.gravity
    vertices = scenario.disturbance.vertices()
    forces = _each(states, lambda group: stance_internal_forces([s.stances for s in group], vertices, weight))
    for state, force in zip(states, forces):
        state.internal_force = force
    if scenario.stability.equilibrium != "strong":
        return
    if decisions is None:
        decisions = StrongDecisions(scenario, strong_stances(knots, scenario), tol)

    def margins(group):
        return [min(result.margin for contacts, com in s.stances
                    for result, _ in decisions(contacts, s.knot.com, knot_radius(s.knot, scenario))) for s in group]

    for state, margin in zip(states, _each(states, margins)):
        state.strong_margin = margin


def _each(states, compute):
    """``compute(states)``, a list of one value per state; when an input error stops it, each state alone, with
    its error as its value (so a broken knot fails only its own stored numbers)."""
    try:
        return compute(states)
    except ModelInputError:
        out = []
        for state in states:
            try:
                out.append(compute([state])[0])
            except ModelInputError as error:
                out.append(error)
        return out


def _computed(value):
    """A value of `_recompute_all`, raising the input error that stopped it."""
    if isinstance(value, ModelInputError):
        raise value
    return value


def _knots(plan, scenario, points):
    """``((phase, kind, index), StoredKnot)`` of every knot whose contacts can be rebuilt."""
    terrain, robot = scenario.terrain_model, scenario.robot
    legs = robot.legs
    segments = [foothold["segment"] for foothold in plan.footholds]
    current = list(range(legs))            # foothold of every leg
    swing, swing_footholds, swings = None, (), 0
    for p, phase in enumerate(plan.phases):
        for i, knot in enumerate(phase.knots):
            lifted = phase.swing_leg if phase.kind == "swing" else None
            loaded = [leg for leg in range(legs) if leg != lifted]
            order = [c.leg for c in knot.contacts]
            if sorted(order) != loaded:     # the `contact` condition reports it; recompute in leg order
                order = loaded
            liftoff = phase.kind == "swing" and i == 0
            if liftoff:
                swing = None
            try:
                contacts = check_contacts([
                    Contact(tuple(points[current[leg]]), terrain.normal(segments[current[leg]]),
                            terrain.mu(segments[current[leg]]), pad_curvature=robot.pad_curvature) for leg in order])
            except ModelInputError:         # a non-finite foothold: the `evaluation` condition reports it
                continue
            com = np.array(knot.com, dtype=float)
            if liftoff:
                swing = (contacts, com)
                swing_footholds = [(plan.footholds[current[leg]]["s"], terrain.length(segments[current[leg]]))
                                   for leg in order]
            air = phase.kind == "swing" and i > 0
            touchdown = phase.kind == "stance" and i == 0 and p > 0
            carried = None
            if touchdown:
                swung = plan.phases[p - 1].swing_leg
                carried = tuple(c for c, leg in zip(contacts, order) if leg != swung)
            yield (p, phase.kind, i), StoredKnot(
                knot=knot, scenario=scenario, contacts=contacts, com=com, stance=phase.kind == "stance",
                liftoff=liftoff, swinging=lifted if air else None,
                cone=air or touchdown, swing=swing, swing_footholds=swing_footholds, carried=carried,
                sliding_budget=sliding_budget(plan.schema, scenario))
        if phase.kind == "swing":
            current[phase.swing_leg] = legs + swings
            swings += 1


# --- forces: checked, not recomputed -----------------------------------------------------------------------

def check_forces(check, path, forces, contacts, com, vertices, weight):
    """Stored ``forces`` [N] (per box vertex, per contact) hold every vertex wrench inside the friction cones.

    Per vertex ``(p, q)`` the forces balance the wrench M g (p, -1) and the torque
    M g q acting at ``com`` (Or & Rimon eq. 1) to `BALANCE_TOL` M g; each force
    decomposes into its contact's two cone edges (`Contact.edges`, independent
    when mu > 0; a frictionless contact's normal is split evenly) with both
    multipliers >= -tol. Returns the multipliers / (M g), shape (vertex, contact,
    edge), or None when ``forces`` is not one (f_x, f_y) per vertex and contact.
    """
    count = len(contacts)
    if len(forces) != len(vertices) or any(len(vertex) != count for vertex in forces):
        check.fail(CONDITION, None, f"stored {path} must hold one (f_x, f_y) per loaded contact ({count}) for each "
                                    f"of the {len(vertices)} box vertices")
        return None
    relative = np.array(forces, dtype=float).reshape(len(vertices), count, 2) / weight
    arms = np.array([c.point for c in contacts], dtype=float) - com
    # every vertex and contact at once: the nets, and the cone-edge multipliers by the edges' pseudo-inverse
    # (least squares: exact for independent edges, the even split of a frictionless normal)
    net_forces = relative.sum(axis=1) + np.array([vertex.force for vertex in vertices])
    net_torques = np.sum(arms[:, 0] * relative[:, :, 1] - arms[:, 1] * relative[:, :, 0], axis=1) + np.array(
        [vertex.torque for vertex in vertices])
    edges = np.array([c.edges for c in contacts], dtype=float).swapaxes(1, 2)       # (contact, xy, edge)
    multipliers = np.einsum("jex,vjx->vje", np.linalg.pinv(edges), relative)
    offs = np.hypot(*(np.einsum("jxe,vje->vjx", edges, multipliers) - relative).transpose(2, 0, 1))
    outsides = np.maximum(np.maximum(0.0, -multipliers.min(axis=2)), offs)
    for v, vertex in enumerate(vertices):
        f, net_force, net_torque = relative[v], net_forces[v], float(net_torques[v])
        residual = max(float(np.hypot(*net_force)), abs(net_torque))
        check.match(CONDITION, residual, lambda: (
            f"stored {path}[{v}] (box vertex p = {vertex.force[0]:g}, q = {vertex.torque:g}) leave the net force "
            f"{_show(net_force * weight)} N and torque {net_torque * weight:.6g} N m about the COM unbalanced "
            f"({residual:.3g} M g; Or & Rimon eq. 1)"), BALANCE_TOL)
        for j, contact in enumerate(contacts):
            m, off, outside = multipliers[v, j], float(offs[v, j]), float(outsides[v, j])
            check.match(CONDITION, outside, lambda: (
                f"stored {path}[{v}][{j}] = {_show(f[j] * weight)} N is outside the friction cone of its contact "
                f"(mu = {contact.mu:g}): cone-edge multipliers {_show(m)} M g"
                + (f", {off:.3g} M g off both edges" if off > check.tol else "") + ", all must be >= 0"), check.tol)
    return multipliers


# --- the stored numbers: one row per field ------------------------------------------------------------------

def _lambdas(k):
    return tuple(float(v) for v in frictionless_multipliers(k.contacts, k.com))


def _kappa_G(k):
    return relative_curvature(k.contacts, k.com) if k.liftoff else None


def _robust_equilibrium_margin(k):
    if k.multipliers is None:
        raise ModelInputError("the stored forces do not have one (f_x, f_y) per box vertex and loaded contact")
    return float(k.multipliers.min())


def _three_leg_lambda_margin(k):
    return min(_lambdas(k)) - k.scenario.stability.lambda_margin if k.stance else None


def _liftoff_curvature_margin(k):
    return -relative_curvature(k.contacts, k.com) - k.scenario.stability.kappa_margin if k.liftoff else None


def _liftoff(k):
    if k.swing is None:
        raise ModelInputError("no liftoff knot with rebuilt contacts before this knot")
    return k.swing


def _bounded_sliding_margin(k):
    if not k.cone:
        return None
    contacts, com0 = _liftoff(k)
    margin, _ = robust_sliding_margin(contacts, com0, k.com, k.scenario.stability.sliding_tolerance,
                                      k.sliding_budget)
    return margin          # None without a lever arm: nothing can slide (stored as null)


def _reach_margin(k):
    lo, hi = k.scenario.robot.reach
    distance = np.hypot(*(np.array(k.knot.pads, dtype=float) - np.array(k.knot.base, dtype=float)).T)
    return float(min(distance.min() - lo, hi - distance.max()))


def _base_clearance_margin(k):
    base = k.clearances[0] if k.clearances else k.scenario.terrain_model.signed_distance(k.knot.base)
    return base - k.scenario.robot.base_clearance


def _pad_clearance_margin(k):
    if k.swinging is None:
        return None
    pad = k.clearances[1] if k.clearances else None
    pad = k.scenario.terrain_model.signed_distance(k.knot.pads[k.swinging]) if pad is None else pad
    return pad - k.scenario.robot.pad_clearance


def predicted_rotation(k):
    """delta_theta [rad] of eq. 25 at the `StoredKnot` ``k``: the two-leg stance's turn for the COM shift from its
    swing's liftoff COM (`models.sliding.equilibrium_shift`); None where no sliding cone applies."""
    if not k.cone:
        return None
    contacts, com0 = _liftoff(k)
    return equilibrium_shift(contacts, com0, k.com - com0)[0]


def _footprint(k):
    if not k.cone:
        return None
    contacts, _ = _liftoff(k)
    rotation = abs(predicted_rotation(k))
    return tuple(arm * rotation for arm in sliding_lever_arms(contacts))


def _excursion(k):
    if not k.cone:
        return None
    contacts, _ = _liftoff(k)
    return exact_excursion(contacts, k.com).travel


def _footprint_room(k):
    """Room left on its segment by the footprint at the far end of the exact excursion
    (`planner.plan.document.MARGINS`)."""
    if not k.cone:
        return None
    ends = [(s + travel, length) for (s, length), travel in zip(k.swing_footholds, _excursion(k))]
    return min(min(far, length - far) for far, length in ends)


def _strong_margin(k):
    stability = k.scenario.stability
    if stability.equilibrium != "strong":
        return None
    return _computed(k.strong_margin) - stability.strong_margin


def _internal_force(k):
    return _computed(k.internal_force)


VALUES = (
    # (stored field, its recomputation from a StoredKnot (None: null here), tolerance, where the number comes from)
    ("lambdas", _lambdas, VALUE_TOL, "the contacts give (Rimon et al. eq. 1)"),
    ("kappa_G", _kappa_G, VALUE_TOL, "the contacts and the COM give (eq. 20)"),
    ("margins.robust_equilibrium", _robust_equilibrium_margin, VALUE_TOL,
     "the stored forces' smallest cone-edge multiplier is"),
    ("margins.strong_equilibrium", _strong_margin, VALUE_TOL, "the closed-form contact modes give (Pang & Trinkle)"),
    ("internal_force", _internal_force, INTERNAL_FORCE_TOL, "the least-internal-force QP gives"),
    ("margins.three_leg_lambda", _three_leg_lambda_margin, VALUE_TOL, "the contacts give"),
    ("margins.liftoff_curvature", _liftoff_curvature_margin, VALUE_TOL, "the contacts and the COM give (eq. 20)"),
    ("margins.bounded_sliding", _bounded_sliding_margin, VALUE_TOL, "the Lemma 6.2 cone of the swing's liftoff gives"),
    ("margins.reach", _reach_margin, VALUE_TOL, "the base and the pads give"),
    ("margins.base_clearance", _base_clearance_margin, VALUE_TOL, "the terrain gives"),
    ("margins.pad_clearance", _pad_clearance_margin, VALUE_TOL, "the terrain gives"),
    ("predicted_sliding.rotation", predicted_rotation, VALUE_TOL, "eq. 25 from the swing's liftoff COM gives"),
    ("predicted_sliding.footprint", _footprint, VALUE_TOL, "the lever arms and eq. 25 give"),
    ("predicted_sliding.excursion", _excursion, VALUE_TOL, "the exact rolling excursion gives"),
    ("margins.footprint_on_segment", _footprint_room, VALUE_TOL,
     "the exact rolling excursion and the footholds give"),
)


def _stored(knot, path):
    """The stored value at ``path`` ("field" or "field.key"); None when absent or null."""
    name, _, key = path.partition(".")
    value = getattr(knot, name)
    return value if not key or value is None else value.get(key)


def _compare(check, path, stored, expected, limit, source):
    """One stored value against its recomputation; sequences item by item (``path[i]``)."""
    if _is_sequence(stored) and _is_sequence(expected) and len(stored) == len(expected):
        for i, (s, e) in enumerate(zip(stored, expected)):
            _compare(check, f"{path}[{i}]", s, e, limit, source)
        return
    stored, expected = _number(stored), _number(expected)
    if stored is None and expected is None:
        return
    if expected is None:
        check.fail(CONDITION, None, f"stored {path} = {_show(stored)} but it does not apply at this knot (null)")
    elif stored is None:
        check.fail(CONDITION, None, f"stored {path} is null but {source} {_show(expected)}")
    elif _is_sequence(stored) or _is_sequence(expected):
        check.fail(CONDITION, None, f"stored {path} = {_show(stored)} but {source} {_show(expected)}")
    else:
        gap = abs(stored - expected)
        check.match(CONDITION, gap, lambda: f"stored {path} = {stored:.6g} but {source} {expected:.6g}", limit)


def _is_sequence(value):
    return isinstance(value, (list, tuple, np.ndarray))


def _number(value):
    """A float, a sequence unchanged, or None for null and non-finite numbers (written as null)."""
    if value is None or _is_sequence(value):
        return value
    value = float(value)
    return value if math.isfinite(value) else None


def _show(value):
    if value is None:
        return "null"
    if _is_sequence(value):
        return "(" + ", ".join(_show(v) for v in value) + ")"
    return f"{float(value):.6g}"
