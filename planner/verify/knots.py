"""Independent verification of a plan (`climb verify`): every knot re-checked with the numeric `models` code.

No condition is decided from the NLP's multipliers, forces, margins or reported
values, and nothing calls CasADi expressions of the transcription: the plan's
footholds are put back on the scenario's terrain (`models.Terrain`), each knot's
loaded contacts are rebuilt from them (point on the segment, the segment's normal
and ``mu``, the robot's pad curvature), and each condition is decided again from
the knot's COM, base and pads. The values the file stores for its users (forces,
multipliers, margins, predicted sliding) are then recomputed and compared
(`planner.verify.stored`), and the motion between knots is checked
(`planner.verify.motion`, its conditions `MOTION_CONDITIONS` after these), and so is
a timed plan's trajectory (`planner.verify.timing`, `TIMING_CONDITIONS` last).

The scenario is the plan's embedded copy, or the user's scenario file
(``climb verify --scenario``): then every check runs against the file, and the
report lists every difference between the two (`planner.inputs.scenario_diff`).

=====================  =========================================================  ======================
condition              test (paper)                                               where
=====================  =========================================================  ======================
status                 the plan is marked "optimal" or "feasible" (`planner.strategy.attempts`)  plan
schedule               phases, knots and footholds follow the scenario's gait     plan
disturbance            the plan's box is its scenario's box                       plan
foothold_on_segment    foothold point on its segment's line, at its arc           every foothold
                       parameter ``s``
foothold_margin        ``s`` in [foothold_margin, length - foothold_margin]       every foothold
goal                   every leg's last foothold at x >= goal.x ([goal] only)     last footholds
contact                each loaded pad on its foothold; the file's contact        every knot
                       point, normal, mu and pad curvature match the terrain
com                    COM = (m_base base + m_pad sum pads) / M                   every knot
robust_equilibrium     COM in the strip of every box vertex (Or & Rimon           every knot
                       Thm. 1-2): the LPs (4) of every contact set and
                       horizontal force, one block-diagonal LP for the plan
                       (`feasible_regions`)
strong_equilibrium     no contact mode but the static one can start from rest, per   every knot, touchdown
                       box vertex (Pang & Trinkle; `verify_strong`); strong plans   instants
three_leg_lambda       frictionless lambda_i >= lambda_margin (Rimon et al.       stance knots
                       Thm. 1, `frictionless_multipliers`)
two_leg_lambda         both two-leg lambda_i > 0 (eq. 21: normals span e)         liftoff, swing knots
equilibrium_line       COM on the vertical through p (eqs. 20-22)                 liftoff knots
liftoff_curvature      kappa_G <= -kappa_margin (eq. 20, `relative_curvature`)    liftoff knots
bounded_sliding        COM shift from the liftoff COM inside A(theta_max) tilted  swing knots after
                       by every wrench of the inertial budget (Lemma 6.2,         liftoff, touchdown
                       `robust_sliding_margin`; theta_max from the tolerance)     knots
reach                  reach[0] <= |pad - base| <= reach[1], every leg            every knot
base_clearance         terrain signed distance of the base >= base_clearance      every knot
pad_clearance          signed distance of the swinging pad >= pad_clearance       swing knots after
                                                                                  liftoff
stored_values          the stored forces balance every box vertex inside the      every knot
                       friction cones; lambdas, kappa_G, margins and predicted
                       sliding equal their recomputation (`verify_stored`;
                       margins a climb.plan/1 or /2 file does not store: none)
cost                   the stored cost and cost_terms equal their recomputation    plan
                       from the knots (`verify_cost`: sliding and smoothness
                       exactly, robustness from the smallest stored multipliers)
evaluation             the knot's numbers can be evaluated at all (finite)        every knot
=====================  =========================================================  ======================

Tolerances. Ipopt meets its constraints to about 1e-8 (``solver.tol``) but
active ones (footholds at ``foothold_margin``, the COM on the two-leg line,
clearances) land within ~1e-8 of their bound on either side, so a condition
fails only when it is violated by more than `TOL` = 1e-6 (metres for
positions, weight-relative units for ``lambda``). A file's copies of derived
numbers (foothold points, contact normals, the COM) must match their recomputed
values to `MATCH_TOL` = 1e-6; the tolerances of the stored values are in
`planner.verify.stored`. Every check records its smallest slack (positive:
room to spare) or its largest residual, reported in ``worst``.
"""

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from models import Contact
from models.contact import check_contacts
from models.errors import ModelInputError
from models.sliding import robust_sliding_margin
from models.stability import frictionless_multipliers, normal_intersection, relative_curvature

from planner.base.errors import PlanFileError, ScenarioError, SolverError
from planner.inputs.scenario_diff import differences, format_difference
from planner.plan.document import TOL, margin_text   # TOL: a condition fails when violated by more
from planner.plan.reader import margins_not_stored, scenario_from_dict, sliding_budget
from planner.verify.cost import check_cost
from planner.verify.motion import MOTION_CONDITIONS, check_equilibrium, check_motion, equilibrium_ranges
from planner.verify.stored import check_stored, knot_clearances, stored_knots, strong_stances
from planner.verify.strong import StrongDecisions, check_strong
from planner.verify.timing import TIMING_CONDITIONS, check_timing, with_planned_budget

MATCH_TOL = 1e-6  # [m] / [-] a stored copy of a derived number must match its recomputed value to this

CONDITIONS = ("status", "schedule", "disturbance", "foothold_on_segment", "foothold_margin", "goal", "contact", "com",
              "robust_equilibrium", "strong_equilibrium", "three_leg_lambda", "two_leg_lambda", "equilibrium_line",
              "liftoff_curvature", "bounded_sliding", "reach", "base_clearance", "pad_clearance", "stored_values",
              "cost", "evaluation",
              *MOTION_CONDITIONS, *TIMING_CONDITIONS)


@dataclass(frozen=True)
class Violation:
    """One failed condition: where, which, by how much (units of the condition), and in words."""

    phase: int | None         # phase index (None: the whole plan)
    phase_kind: str | None    # "stance" / "swing"
    knot: int | None          # knot index inside the phase
    condition: str            # one of CONDITIONS
    amount: float | None      # how far past the bound [m] or [-]; None when not a number (e.g. a wrong count)
    detail: str

    def line(self):
        where = "plan" if self.phase is None else f"phase {self.phase} ({self.phase_kind})"
        if self.knot is not None:
            where += f", knot {self.knot}"
        amount = "" if self.amount is None else f" by {self.amount:.3g}"
        return f"{where}: {self.condition}{amount}: {self.detail}"


@dataclass
class Report:
    """The outcome of `verify_plan`: violations, and the smallest slack of every condition checked."""

    name: str
    knots: int
    checks: int = 0
    violations: list = field(default_factory=list)
    worst: dict = field(default_factory=dict)   # condition -> {"slack" or "residual", "phase", "knot"}
    scenario_source: str = "embedded"           # "embedded": the plan's copy was trusted; "file": a scenario file
    differences: list = field(default_factory=list)   # [{"key", "plan", "file"}]: embedded copy vs the file
    timing: str = ""                            # what was timed: "19.08 s, 1919 samples", or why nothing was
    schema: str = ""                            # the plan file's format
    margins_not_stored: tuple = ()              # the MARGINS its format does not store (not compared)

    @property
    def ok(self):
        return not self.violations

    def to_dict(self):
        return {"plan": self.name, "ok": self.ok, "knots": self.knots, "checks": self.checks,
                "tolerance": TOL, "scenario_source": self.scenario_source, "differences": self.differences,
                "timing": self.timing, "margins_not_stored": list(self.margins_not_stored),
                "violations": [_finite(asdict(v)) for v in self.violations],
                "worst": {k: _finite(v) for k, v in self.worst.items()}}

    def format(self, label=None):
        """The text report; ``label`` (default: the scenario name) starts its first line, the scenario used ends it."""
        label = label or self.name
        if self.ok:
            slacks = [(name, entry) for name, entry in self.worst.items() if "slack" in entry]
            tight = min(slacks, key=lambda item: item[1]["slack"], default=None)
            text = f"{label}: all {self.checks} checks hold at {self.knots} knots (tolerance {TOL:g})"
            if tight is not None:
                name, entry = tight
                where = ("the footholds" if entry["phase"] is None
                         else f"phase {entry['phase']}, knot {entry['knot']}")
                text += f"; tightest: {name} slack {margin_text(entry['slack'])} at {where}"
            lines = [text]
        else:
            lines = [f"{label}: {len(self.violations)} violation(s) in {self.checks} checks at {self.knots} knots "
                     f"(tolerance {TOL:g}):"]
            lines += [f"  {v.line()}" for v in self.violations]
        return "\n".join(lines + [f"timing: {self.timing}"] + self._stored_lines() + self._scenario_lines())

    def _stored_lines(self):
        if not self.margins_not_stored:
            return []
        return [f"stored margins: {' and '.join(self.margins_not_stored)} are not in this {self.schema} file (it "
                f"stores one combined clearance margin, which is not compared); their conditions were checked at "
                f"every knot"]

    def _scenario_lines(self):
        if self.scenario_source == "embedded":
            return ["scenario: trusted the embedded scenario (the plan's own copy); pass --scenario FILE to check "
                    "the plan against your scenario file"]
        if not self.differences:
            return ["scenario: checked against the scenario file, identical to the plan's embedded copy"]
        return ([f"scenario: checked against the scenario file; {len(self.differences)} difference(s) from the "
                 f"plan's embedded copy:"] + [f"  {format_difference(d)}" for d in self.differences])

    def error(self):
        """The exit-3 error `climb plan` raises instead of writing a plan that fails verification."""
        first = "; ".join(v.line() for v in self.violations[:3])
        more = f" (and {len(self.violations) - 3} more)" if len(self.violations) > 3 else ""
        return VerificationError(f"no plan written: the solution fails independent verification: {first}{more}")


class VerificationError(SolverError):
    """Ipopt reported success but the plan fails `verify_plan` (exit 3, like any other failed solve)."""


def _finite(entry):
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in entry.items()}


class _Checker:
    def __init__(self, report, tol):
        self.report, self.tol = report, tol
        self.where = (None, None, None)

    def at(self, phase, kind, knot):
        self.where = (phase, kind, knot)

    def slack(self, condition, value, detail):
        """An inequality: ``value`` >= 0 holds (slack), < -tol fails; ``detail()`` is called only on failure."""
        self._record(condition, "slack", float(value), lambda old: not value >= old)
        if not value >= -self.tol:       # NaN fails too
            self.fail(condition, -value if math.isfinite(value) else None, detail())

    def match(self, condition, residual, detail, limit=MATCH_TOL):
        """An equality: ``residual`` >= 0 is how far a value is from where it must be; > limit fails."""
        self._record(condition, "residual", float(residual), lambda old: not residual <= old)
        if not residual <= limit:
            self.fail(condition, residual if math.isfinite(residual) else None, detail())

    def _record(self, condition, kind, value, worse):
        self.report.checks += 1
        phase, _, knot = self.where
        entry = self.report.worst.get(condition)
        if entry is None or worse(entry[kind]):
            self.report.worst[condition] = {kind: value, "phase": phase, "knot": knot}

    def fail(self, condition, amount, detail):
        phase, kind, knot = self.where
        self.report.violations.append(Violation(phase, kind, knot, condition, amount, detail))


def verify_plan(plan, tol=TOL, scenario=None):
    """Re-check every knot of ``plan`` (a `planner.plan.document.Plan`) with the numeric models; returns a `Report`.

    ``scenario``: a validated `planner.inputs.scenario.Scenario` (the user's file) to check
    against instead of the plan's embedded copy; the report then lists every
    difference between the two (`planner.inputs.scenario_diff`). Never raises for a bad
    plan (a condition that cannot even be evaluated is a violation), except
    `PlanFileError` when the embedded scenario is invalid.
    """
    embedded = scenario_from_dict(plan.scenario)
    report = Report(name=(embedded if scenario is None else scenario).name,
                    knots=sum(len(phase.knots) for phase in plan.phases), schema=plan.schema,
                    margins_not_stored=margins_not_stored(plan.schema))
    if scenario is None:
        scenario = embedded
    else:
        if scenario.needs_search:     # the file names the goal; the plan, the sequence the search chose for it
            scenario = _with_chosen_sequence(scenario, embedded)
        report.scenario_source, report.differences = "file", differences(embedded, scenario)
    check = _Checker(report, tol)
    scenario = with_planned_budget(plan, scenario, check)
    if plan.status not in ("optimal", "feasible"):
        check.fail("status", None, f"the plan is marked {plan.status!r}, not 'optimal' or 'feasible'")
    box = scenario.disturbance
    if (tuple(plan.disturbance["p"]), tuple(plan.disturbance["q"])) != (box.p, box.q):
        check.fail("disturbance", None, f"the plan's box p {plan.disturbance['p']}, q {plan.disturbance['q']} is not "
                                        f"its scenario's p {list(box.p)}, q {list(box.q)}")
    points = _check_footholds(plan, scenario, check)
    if not _check_schedule(plan, scenario, check):
        return report
    _check_goal(scenario, points, check)
    # the stances of every knot, and their strong-equilibrium decisions in one batch, for the checks below
    knots = stored_knots(plan, scenario, points)
    decisions = (StrongDecisions(scenario, strong_stances(knots, scenario), tol)
                 if scenario.stability.equilibrium == "strong" else None)
    # the equilibrium strips of every contact set, knots and touchdowns, from one LP
    strips = equilibrium_ranges([contacts for _, state in knots for contacts, _ in state.stances],
                                scenario.disturbance.vertices())
    _check_knots(plan, scenario, points, check, decisions, strips)
    check_stored(plan, scenario, points, check, knots, decisions)
    check_cost(plan, scenario, check, knots)
    check_motion(plan, scenario, points, check, decisions, strips)
    check_timing(plan, scenario, check)
    report.timing = _timing_note(plan)
    return report


def _timing_note(plan):
    if plan.timing is None:
        return f"none to check (a {plan.schema} plan without timing)"
    if plan.trajectory is None:
        return f"untimed: {plan.timing['untimed']}"
    samples = plan.trajectory["samples"]
    return (f"{samples.t[-1]:.4g} s, {len(samples)} samples checked (inertial budget and limits recomputed "
            f"from their times and positions)")


def _check_footholds(plan, scenario, check):
    """The foothold points recomputed from (segment, s), each checked against the file and the segment."""
    terrain, margin = scenario.terrain_model, scenario.robot.foothold_margin
    points = []
    for f, foothold in enumerate(plan.footholds):
        segment, s, stored = foothold["segment"], foothold["s"], np.array(foothold["point"], dtype=float)
        length = terrain.length(segment)
        start, direction, normal = (terrain.vertices[segment], np.array(terrain.direction(segment)),
                                    np.array(terrain.normal(segment)))
        along, off = float((stored - start) @ direction), float((stored - start) @ normal)
        check.match("foothold_on_segment", abs(off), lambda: (
            f"foothold {f} point {_pt(stored)} is {off:+.3g} m off segment {segment} (along its normal)"))
        check.slack("foothold_margin", min(s - margin, length - margin - s), lambda: (
            f"foothold {f} at s = {s:.6g} m on segment {segment} must be in [{margin:g}, {length - margin:.6g}] m "
            f"(robot.foothold_margin from both ends of the {length:.6g} m segment)"))
        check.match("foothold_on_segment", abs(along - s), lambda: (
            f"foothold {f} point {_pt(stored)} is at s = {along:.6g} m along segment {segment}, "
            f"but the file says s = {s:.6g} m"))
        points.append(start + min(max(s, 0.0), length) * direction)
    return points


def _with_chosen_sequence(scenario, embedded):
    """The user's goal scenario with the plan's swings (their targets: what the search chose); refused when the
    plan has no sequence or one the goal scenario cannot have."""
    targets = embedded.gait.targets or ()
    try:
        return scenario.with_sequence(targets)
    except ScenarioError as error:
        raise PlanFileError(f"the plan's swing targets {list(targets)} do not fit the scenario file's goal: "
                            f"{error}") from None


def _check_goal(scenario, points, check):
    """[goal]: every leg's last foothold (recomputed from its segment and s) at x >= goal.x."""
    if scenario.goal is None:
        return
    last = {leg: leg for leg in range(scenario.robot.legs)}   # start footholds 0-2, until the leg swings
    for swing, (leg, _) in enumerate(scenario.swing_targets()):
        last[leg] = scenario.robot.legs + swing
    for leg, foothold in sorted(last.items()):
        x = float(points[foothold][0])
        check.slack("goal", x - scenario.goal.x, lambda: (
            f"leg {leg} ends at foothold {foothold}, x = {x:.6g} m, before the goal x = {scenario.goal.x:g} m"))


def _check_schedule(plan, scenario, check):
    """Phases alternate stance / swing as the gait says; returns False when the knots cannot be checked."""
    legs, targets = scenario.robot.legs, scenario.swing_targets()
    expected = ["stance"] + ["swing", "stance"] * len(targets)
    kinds = [phase.kind for phase in plan.phases]
    ok = True
    if kinds != expected:
        check.fail("schedule", None, f"phases are {kinds}, the scenario's gait ({len(targets)} swings) needs {expected}")
        return False
    if len(plan.footholds) != legs + len(targets):
        check.fail("schedule", None, f"{len(plan.footholds)} footholds, the gait needs {legs + len(targets)}")
        return False
    for f, start in enumerate(scenario.start):
        held = plan.footholds[f]
        if held["segment"] != start.segment or abs(held["s"] - start.s) > MATCH_TOL:
            check.fail("schedule", None, f"foothold {f} is segment {held['segment']}, s = {held['s']:.6g}; the "
                                         f"scenario starts it at segment {start.segment}, s = {start.s:g}")
            ok = False
    for j, (leg, target) in enumerate(targets):
        phase = plan.phases[2 * j + 1]
        if phase.swing_leg != leg or plan.footholds[legs + j]["segment"] != target:
            check.fail("schedule", None, f"swing {j} (phase {2 * j + 1}) moves leg {phase.swing_leg} to segment "
                                         f"{plan.footholds[legs + j]['segment']}; the gait moves leg {leg} to "
                                         f"segment {target}")
            ok = False
    for p, phase in enumerate(plan.phases):
        count = scenario.knots.stance if phase.kind == "stance" else scenario.knots.swing
        if len(phase.knots) != count:
            check.fail("schedule", None, f"phase {p} ({phase.kind}) has {len(phase.knots)} knots, the scenario's "
                                         f"knots.{phase.kind} is {count}")
            ok = False
        for i, knot in enumerate(phase.knots):
            liftoff, touchdown = phase.kind == "swing" and i == 0, phase.kind == "stance" and i == 0 and p > 0
            if knot.liftoff != liftoff or knot.touchdown != touchdown:
                check.fail("schedule", None, f"phase {p} knot {i} is marked liftoff={knot.liftoff}, "
                                             f"touchdown={knot.touchdown}; expected {liftoff}, {touchdown}")
                ok = False
    return ok


def _check_knots(plan, scenario, points, check, decisions=None, strips=None):
    segments = [foothold["segment"] for foothold in plan.footholds]
    legs = scenario.robot.legs
    vertices = scenario.disturbance.vertices()
    current = list(range(legs))           # foothold of every leg
    strips = {} if strips is None else strips   # one LP pair per contact set and horizontal force (check_equilibrium)
    liftoff = None                        # (contacts, com0) of the running swing
    swings = 0
    budget = sliding_budget(plan.schema, scenario)
    # the terrain distances of every base and swinging pad at once (None: each knot computes its own)
    moments = [(knot, phase.swing_leg if phase.kind == "swing" and i > 0 else None)
               for phase in plan.phases for i, knot in enumerate(phase.knots)]
    clearances = iter(knot_clearances(scenario.terrain_model, moments) or [None] * len(moments))
    for p, phase in enumerate(plan.phases):
        for i, knot in enumerate(phase.knots):
            check.at(p, phase.kind, i)
            lifted = phase.swing_leg if phase.kind == "swing" else None
            support = [leg for leg in range(legs) if leg != lifted]
            try:
                liftoff = _check_knot(phase, i, knot, support, lifted, current, points, segments, scenario,
                                      vertices, strips, liftoff, check, decisions, next(clearances), budget)
            except ModelInputError as error:      # e.g. non-finite numbers in an in-memory plan
                check.fail("evaluation", None, f"cannot evaluate this knot: {error}")
        if phase.kind == "swing":
            current[phase.swing_leg] = legs + swings
            swings += 1


def _check_knot(phase, i, knot, support, lifted, current, points, segments, scenario, vertices, strips,
                liftoff, check, decisions=None, clearances=None, budget=None):
    """Every condition at one knot (``budget``: the inertial wrenches tilting the sliding cone); returns the (contacts, com0) of the running swing's liftoff."""
    terrain, robot, stability = scenario.terrain_model, scenario.robot, scenario.stability
    contacts = _check_contacts(knot, support, current, points, segments, scenario, check)
    com = np.array(knot.com, dtype=float)
    _check_com(knot, robot, com, check)
    check_equilibrium(contacts, vertices, com, check, "robust_equilibrium", "the loaded contacts", strips)
    check_strong(contacts, knot, scenario, check, "the loaded contacts", decisions)
    if phase.kind == "stance":
        _check_lambdas(contacts, com, stability.lambda_margin, check, "three_leg_lambda",
                       f"below stability.lambda_margin (Rimon et al. Thm. 1), the COM {_pt(com)} is outside "
                       f"the three-leg strip")
    else:
        _check_lambdas(contacts, com, 0.0, check, "two_leg_lambda",
                       "the two loaded normals do not positively span the vertical (eq. 21)")
    if knot.liftoff:
        liftoff = _check_liftoff(contacts, com, stability, check)
    if (phase.kind == "swing" and i > 0) or knot.touchdown:
        _check_sliding(liftoff, com, scenario, budget, check)
    _check_kinematics(knot, robot, terrain, lifted if phase.kind == "swing" and i > 0 else None, check, clearances)
    # at liftoff the lifted pad still rests on its old foothold
    if lifted is not None and i == 0:
        _check_pad_on(knot, lifted, points[current[lifted]], "lifted pad", check)
    return liftoff


def _check_contacts(knot, support, current, points, plan_segments, scenario, check):
    """The loaded contacts rebuilt from the footholds and the terrain; the file's copies checked against them."""
    terrain, robot = scenario.terrain_model, scenario.robot
    legs = [c.leg for c in knot.contacts]
    if sorted(legs) != support:
        check.fail("contact", None, f"loaded legs {legs}, but this knot loads legs {support}")
    plan_pad = None if math.isinf(robot.pad_curvature) else robot.pad_curvature
    rebuilt = []
    for leg in support:
        foothold = current[leg]
        point, segment = points[foothold], plan_segments[foothold]
        normal, mu = terrain.normal(segment), terrain.mu(segment)
        contact = Contact(tuple(point), normal, mu, pad_curvature=robot.pad_curvature)
        rebuilt.append(contact)
        _check_pad_on(knot, leg, point, "loaded pad", check)
        stored = next((c for c in knot.contacts if c.leg == leg), None)
        if stored is None:
            continue
        gap = math.dist(stored.point, point)
        check.match("contact", gap, lambda: (
            f"leg {leg}'s contact point {_pt(stored.point)} is {gap:.3g} m from its foothold {foothold} "
            f"{_pt(point)} on segment {segment}"))
        turn = math.dist(stored.normal, normal)
        check.match("contact", turn, lambda: (
            f"leg {leg}'s contact normal {_pt(stored.normal)} is not segment {segment}'s normal {_pt(normal)}"))
        check.match("contact", abs(stored.mu - mu), lambda: (
            f"leg {leg}'s contact mu = {stored.mu:g} is not segment {segment}'s mu = {mu:g}"))
        same_pad = (stored.pad_curvature is None and plan_pad is None) or (
            stored.pad_curvature is not None and plan_pad is not None and abs(stored.pad_curvature - plan_pad) <= MATCH_TOL)
        if not same_pad:
            check.fail("contact", None, f"leg {leg}'s pad curvature {stored.pad_curvature} is not the robot's "
                                        f"{plan_pad} (1 / robot.pad_radius)")
    return check_contacts(rebuilt) if rebuilt else rebuilt


def _pt(v):
    return "(" + ", ".join(f"{float(x):.6g}" for x in v) + ")"


def _check_pad_on(knot, leg, point, what, check):
    gap = math.dist(knot.pads[leg], point)
    check.match("contact", gap, lambda: (
        f"{what} {leg} at {_pt(knot.pads[leg])} is {gap:.3g} m from its foothold {_pt(point)}"))


def _check_com(knot, robot, com, check):
    pads = np.array(knot.pads, dtype=float)
    expected = (robot.base_mass * np.array(knot.base) + robot.pad_mass * pads.sum(axis=0)) / robot.total_mass
    gap = float(np.hypot(*(com - expected)))
    check.match("com", gap, lambda: (
        f"COM {_pt(com)} is {gap:.3g} m from (m_base base + m_pad sum pads) / M = {_pt(expected)}"))


def _check_lambdas(contacts, com, margin, check, condition, why):
    """Every frictionless multiplier (eq. 1) at least ``margin``; ``why`` says what a violation means."""
    try:
        lam = frictionless_multipliers(contacts, com)
    except ModelInputError as error:
        check.fail(condition, None, f"no frictionless multipliers: {error}")
        return
    for i, value in enumerate(lam):
        check.slack(condition, value - margin, lambda: f"lambda_{i} = {value:.6g} < {margin:g}: {why}")


def _check_liftoff(contacts, com, stability, check):
    """Equilibrium line and kappa_G at liftoff; returns (contacts, com0) for the swing's sliding checks."""
    try:
        p, _ = normal_intersection(contacts)
    except ModelInputError as error:
        check.fail("equilibrium_line", None, f"no two-leg equilibrium line: {error}")
        return None
    off = float(com[0] - p[0])
    check.match("equilibrium_line", abs(off), lambda: (
        f"COM x = {com[0]:.6g} m is {off:+.3g} m off the two-leg equilibrium line x = {p[0]:.6g} m (eqs. 20-22)"))
    kappa = relative_curvature(contacts, com)
    check.slack("liftoff_curvature", -kappa - stability.kappa_margin, lambda: (
        f"kappa_G = {kappa:.6g} m > -stability.kappa_margin = {-stability.kappa_margin:g} m (eq. 20): "
        f"the two-leg stance is not stable enough"))
    return contacts, com


def _check_sliding(liftoff, com, scenario, budget, check):
    if liftoff is None:
        check.fail("bounded_sliding", None, "no valid liftoff knot before this swing knot")
        return
    contacts, com0 = liftoff
    tolerance = scenario.stability.sliding_tolerance
    try:
        margin, (theta_max, p, q) = robust_sliding_margin(contacts, com0, com, tolerance, budget)
    except ModelInputError as error:
        check.fail("bounded_sliding", None, f"no bounded-sliding cone at the liftoff COM: {error}")
        return
    if margin is None:
        return
    check.slack("bounded_sliding", margin, lambda: (
        f"COM shift {_pt(com - com0)} m from liftoff is {-margin:.3g} m outside the sliding cone A(theta_max = "
        f"{theta_max:.4g} rad) of Lemma 6.2 tilted by the inertial wrench (p, q) = ({p:g}, {q:g} m) of the budget "
        f"(stability.sliding_tolerance = {tolerance:g} m)"))


def _check_kinematics(knot, robot, terrain, swinging, check, clearances=None):
    """Reach, base and swinging-pad clearance; ``clearances``: their terrain distances, if computed already."""
    base = np.array(knot.base, dtype=float)
    lo, hi = robot.reach
    for leg, pad in enumerate(knot.pads):
        distance = math.dist(pad, base)
        check.slack("reach", min(distance - lo, hi - distance), lambda: (
            f"leg {leg}'s pad is {distance:.6g} m from the base, outside robot.reach [{lo:g}, {hi:g}] m"))
    clearance = terrain.signed_distance(base) if clearances is None else clearances[0]
    check.slack("base_clearance", clearance - robot.base_clearance, lambda: (
        f"base {_pt(base)} is {clearance:.6g} m from the terrain, less than robot.base_clearance = "
        f"{robot.base_clearance:g} m"))
    if swinging is not None:
        pad = knot.pads[swinging]
        clearance = terrain.signed_distance(pad) if clearances is None else clearances[1]
        check.slack("pad_clearance", clearance - robot.pad_clearance, lambda: (
            f"swinging pad {swinging} at {_pt(pad)} is {clearance:.6g} m from the terrain, less than "
            f"robot.pad_clearance = {robot.pad_clearance:g} m"))
