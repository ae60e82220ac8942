"""Plans: the result of a solve as plain data, and the plan file (JSON, ``"schema": "climb.plan/4"``).

A `Plan` never holds CasADi objects: `plan_from_solution` evaluates the
transcription's report function once and keeps floats. The file holds the
status, cost and cost terms, the disturbance box, solver statistics, the
validated scenario, the footholds, the motion model between knots (``"motion"``,
`planner.plan.motion`), and every phase with its knots (COM, base, pads, supporting
contacts, forces per box vertex, the two-leg forces at touchdown instants,
frictionless multipliers, margins, the internal force and predicted sliding), and
the timing with the dense trajectory (`planner.plan.timing`). Files are written atomically
(temporary file, then rename), so a reader never sees half a plan.

Units: metres, newtons, radians; ``lambdas`` are weight-relative (M g = 1).
Reading a plan file back, trusting nothing in it, is `planner.plan.reader.read_plan`; the file's JSON Schema
is `schema_path`.
"""

import json
import math
from dataclasses import dataclass, field, fields, is_dataclass, replace
from functools import lru_cache
from pathlib import Path

import numpy as np

from models import Contact
from models.contact import check_contacts

from planner.base.atomic import write_atomically
from planner.plan.body import radius_of_gyration, stance_internal_forces, stance_strong_margins
from planner.plan.motion import MODEL
from planner.plan.schedule import LIFTOFF, STANCE
from planner.plan.timing import encode_samples, time_plan

SCHEMA = "climb.plan/4"
READABLE_SCHEMAS = ("climb.plan/1", "climb.plan/2", "climb.plan/3", SCHEMA)
# /1: plans from before timing (no timing, no trajectory); /1 and /2: margins under their old names
# (`planner.plan.reader.LEGACY_MARGINS`), one combined clearance margin; /1 to /3: trajectory samples as a JSON
# object per sample (/4: encoded columns, `planner.plan.timing.encode_samples`)
MARGINS = ("robust_equilibrium", "strong_equilibrium", "three_leg_lambda", "liftoff_curvature", "bounded_sliding",
           "footprint_on_segment", "reach", "base_clearance", "pad_clearance")
"""Per-knot margins, each named after the `climb verify` condition it measures (`planner.verify.knots.CONDITIONS`),
each positive when its condition holds with room to spare, null where the condition does not apply:

====================  ====  ==========================================================  ======================
margin                unit  value (paper)                                               where (null elsewhere)
====================  ====  ==========================================================  ======================
robust_equilibrium    [-]   the smallest cone-edge multiplier of the knot's forces over every knot
                            the box vertices, weight-relative (M g = 1), the touchdown
                            instant's two-leg forces included; the NLP's sigma bounds
                            it from below (Or & Rimon eq. 1); verify's slack of this
                            condition is the COM's distance into the strips [m]
strong_equilibrium    [-]   the closed-form strong-equilibrium margin over the box      every knot of a strong
                            vertices (`models.contact_modes.strong_margin`, Pang &      plan
                            Trinkle), the touchdown instant included, minus
                            stability.strong_margin
three_leg_lambda      [-]   min_i lambda_i - stability.lambda_margin, the frictionless  stance knots
                            multipliers (Rimon et al. eq. 1, Thm. 1)
liftoff_curvature     [m]   -kappa_G - stability.kappa_margin, kappa_G the relative     liftoff knots
                            curvature of the two-leg stance (Rimon et al. eq. 20)
bounded_sliding       [m]   room left for the COM shift from the liftoff COM in the     swing knots after
                            cone A(theta_max) (Rimon et al. Lemma 6.2)                  liftoff, touchdown
footprint_on_segment  [m]   room left on its segment by each loaded footprint at the    as bounded_sliding
                            far end of the bounded-sliding excursion (Lemmas 6.1-6.2),
                            the worse contact and segment end (the NLP's constraint;
                            verify's condition also bounds the travel in between and
                            between knots, so its slack is at most this)
reach                 [m]   room of every leg's |pad - base| inside robot.reach: the    every knot
                            smaller of min |pad - base| - reach[0] and
                            reach[1] - max |pad - base|
base_clearance        [m]   terrain signed distance of the base - robot.base_clearance  every knot
pad_clearance         [m]   terrain signed distance of the swinging pad -               swing knots after
                            robot.pad_clearance                                         liftoff
====================  ====  ==========================================================  ======================

The value kappa_G itself is the knot field ``kappa_G`` (liftoff knots).
"""


TOL = 1e-6   # [m] / [-] the accuracy of a margin (Ipopt's): `climb verify` fails a condition violated by more


def margin_text(value):
    """A margin as the user reads it (the summary, the viewer): within `TOL` of 0 it is at its bound (the solver's
    accuracy, the tolerance of every condition here), so a -9.9e-09 that holds does not read as a violation;
    otherwise its value."""
    return "0 at its bound" if abs(value) <= TOL else f"{value:.3g}"


def schema_path():
    """The JSON Schema (draft 2020-12) of the plan file `SCHEMA`, installed with the package."""
    return Path(__file__).resolve().parent / "schemas" / f"{SCHEMA.replace('/', '-')}.schema.json"


@dataclass(frozen=True)
class PlanContact:
    leg: int
    point: tuple              # [m]
    normal: tuple             # unit, into the body
    mu: float
    pad_curvature: float | None   # [1/m]; None for a point pad


@dataclass(frozen=True)
class PlanKnot:
    com: tuple                # [m]
    base: tuple               # [m]
    pads: tuple               # [m] one (x, y) per leg, the lifted one included
    liftoff: bool
    touchdown: bool
    contacts: tuple           # PlanContact of the loaded pads
    forces: tuple             # [N] per box vertex (WrenchBox.vertices order), per contact: (f_x, f_y)
    lambdas: tuple            # [-] frictionless multipliers of the loaded contacts
    margins: dict             # name -> float or None (see MARGINS)
    kappa_G: float | None     # [m] eq. 20 at liftoff knots
    predicted_sliding: dict | None   # {"rotation" [rad], "footprint" [m], "excursion" [m] per loaded contact}:
    # delta_theta of eq. 25 and arm_i |delta_theta| (`models.sliding.sliding_lever_arms`), the footprint shift
    # at the new equilibrium; released at rest the stance swings up to twice that (Lemma 6.2), and it is that
    # excursion, 2 arm_i |delta_theta|, that stability.sliding_tolerance bounds; "excursion" is the exact
    # signed travel of each footprint along its segment at the far end of the swing
    # (`models.sliding.exact_excursion`)
    internal_force: float | None = None     # [N] the largest, over box vertices (and the touchdown instant),
    # internal "wedging" force any static solution needs (`models.internal_force.required_internal_force`):
    # what position-controlled legs would have to squeeze; 0 when the minimum-norm forces lie in the cones
    touchdown_forces: tuple | None = None   # [N] touchdown knots: per box vertex, per leg that carried the
    # swing (the loaded contacts without the swung leg, in contact order): (f_x, f_y) at the touchdown instant


@dataclass(frozen=True)
class PlanPhase:
    kind: str                 # "stance" or "swing"
    swing_leg: int | None
    knots: tuple


@dataclass(frozen=True)
class Plan:
    status: str               # "optimal" (Ipopt converged), "feasible" (verified, Ipopt did not converge) or "failed"
    cost: float
    cost_terms: dict          # name -> {"weight", "value", "weighted"}
    disturbance: dict         # {"p": [lo, hi], "q": [lo, hi]}
    solver: dict              # return_status, iterations, solve_time_s, build_time_s, selection_rounds, attempts
    scenario: dict
    footholds: tuple          # [{"segment", "s", "point"}], start footholds first
    phases: tuple
    diagnosis: dict | None = None
    motion: str = MODEL       # how bodies move between knots (`planner.plan.motion`)
    timing: dict | None = None       # `planner.plan.timing`: profile, per-interval durations and what limits them,
    # per-phase durations, total [s] (null with "untimed" naming why); None in failed and climb.plan/1 plans
    trajectory: dict | None = None   # {"rate" [Hz], "samples": `planner.plan.timing.Samples`}
    # (`planner.plan.timing.trajectory`); None when untimed
    search: dict | None = None       # [goal] plans: what the contact-sequence search did (`planner.strategy`)
    schema: str = field(default=SCHEMA)

    @property
    def untimed_reason(self):
        """Why the plan has no trajectory (a climb.plan/1 file, or a box without budget), or None when it has one."""
        if self.trajectory is not None:
            return None
        return (f"it is a {self.schema} plan, from before timing" if self.timing is None
                else f"it is untimed: {self.timing['untimed']}")

    @property
    def knots(self):
        """Every knot in plan order, with its phase index: ``[(phase, index, PlanKnot)]``."""
        return [(p, i, knot) for p, phase in enumerate(self.phases) for i, knot in enumerate(phase.knots)]

    def worst_margins(self):
        """``{margin name: {"value", "phase", "knot"}}``: the smallest value of every margin of `MARGINS`, in that
        order (a margin null at every knot is left out)."""
        worst = {}
        for p, i, knot in self.knots:
            for name, value in knot.margins.items():
                if value is not None and (name not in worst or value < worst[name]["value"]):
                    worst[name] = {"value": value, "phase": p, "knot": i}
        return {name: worst[name] for name in MARGINS if name in worst}

    def worst_margin(self):
        """The single worst margin ``{"name", "value", "phase", "knot"}`` (all margins are >= 0 when feasible)."""
        name, entry = min(self.worst_margins().items(), key=lambda item: item[1]["value"])
        return {"name": name, **entry}

    def to_dict(self):
        """The plan file's JSON data (the trajectory's samples encoded, `planner.plan.timing.encode_samples`)."""
        data = _json_ready(replace(self, trajectory=None))
        if self.trajectory is not None:
            data["trajectory"] = {**self.trajectory, "samples": encode_samples(self.trajectory["samples"])}
        return data

    def write(self, path):
        """Write the plan file atomically."""
        write_atomically(path, json.dumps(self.to_dict(), indent=1) + "\n")


@lru_cache(maxsize=None)
def _field_names(cls):
    return tuple(f.name for f in fields(cls))


def _json_ready(value):
    """``value`` as JSON data: dataclasses as dicts of their fields (as `dataclasses.asdict`), tuples as lists,
    non-finite floats as None, numpy scalars as Python numbers."""
    if isinstance(value, dict):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if is_dataclass(value) and not isinstance(value, type):
        return {name: _json_ready(getattr(value, name)) for name in _field_names(type(value))}
    return value


# --- from a solution ------------------------------------------------------------------------------

def plan_from_solution(solution, diagnosis=None, status=None):
    """The `Plan` of a `planner.nlp.solve.Solution`: ``status`` (default: "optimal" when Ipopt succeeded, else
    "failed"; `planner.strategy.attempts` marks a verified iterate "feasible")."""
    scenario, tr = solution.scenario, solution.transcription
    report = {name: np.array(value) for name, value in tr.report_function(x=solution.x, p=solution.p).items()}
    per_knot = _per_knot(tr, report)
    blocks = tr.x_layout.split(solution.x)
    terrain = scenario.terrain_model
    schedule = tr.schedule
    weight = scenario.robot.total_mass * scenario.gravity
    s_values = [f.s for f in scenario.start] + list(blocks["foothold_s"].ravel())
    footholds = tuple({"segment": seg, "s": float(s), "point": tuple(report["footholds"][:, f])}
                      for f, (seg, s) in enumerate(zip(schedule.segments, s_values)))
    vertices = scenario.disturbance.vertices()
    strong = scenario.stability.equilibrium == "strong"
    distances = _terrain_distances(terrain, schedule, blocks, report)
    drafts = []                  # per knot in plan order: (phase index, PlanKnot values, stances, radius)
    for p, phase in enumerate(schedule.phases):
        for k in phase.knots:
            knot = schedule.knots[k]
            block, column = tr.force_column[k]
            multipliers = (blocks[block][:, column].reshape(2 * len(knot.support), tr.vertices, order="F")
                           + blocks["sigma"][0, k])
            contacts = tuple(_contact(scenario, schedule, report, knot, leg) for leg in knot.support)
            touchdown_forces, smallest = None, float(multipliers.min())
            if knot.touchdown:
                swing_leg = schedule.swings[knot.swing][0]
                multipliers_td = (blocks["forces_td"][:, tr.touchdown_column[k]].reshape(4, tr.vertices, order="F")
                                  + blocks["sigma"][0, k])
                touchdown_forces = _forces([c for c in contacts if c.leg != swing_leg], multipliers_td, weight)
                smallest = min(smallest, float(multipliers_td.min()))
            com, base = tuple(report["com"][:, k]), tuple(blocks["base"][:, k])
            pads = tuple(tuple(p) for p in report["pads"][:, k].reshape(-1, 2))
            stances = _stances(contacts, com, swing_leg if knot.touchdown else None)
            radius = radius_of_gyration(com, base, pads, scenario.robot) if strong else None
            values = dict(
                com=com, base=base, pads=pads,
                liftoff=knot.kind == LIFTOFF, touchdown=knot.touchdown, contacts=contacts,
                forces=_forces(contacts, multipliers, weight),
                lambdas=tuple(float(v) for v in per_knot["lambda"][k]),
                margins=_margins(scenario, knot, k, smallest, blocks, report, per_knot, distances[k]),
                kappa_G=_scalar(per_knot, "kappa_G", k), predicted_sliding=_sliding(per_knot, k),
                touchdown_forces=touchdown_forces)
            drafts.append((p, values, stances, radius))
    # the closed-form strong margins and the internal-force QPs of every knot at once
    internal = stance_internal_forces([stances for _, _, stances, _ in drafts], vertices, weight)
    if strong:
        margins = stance_strong_margins([(stances, radius) for _, _, stances, radius in drafts], vertices)
        for (_, values, _, _), margin in zip(drafts, margins):
            values["margins"]["strong_equilibrium"] = margin - scenario.stability.strong_margin
    knots = [[] for _ in schedule.phases]
    for (p, values, _, _), force in zip(drafts, internal):
        knots[p].append(PlanKnot(**values, internal_force=force))
    phases = [PlanPhase(phase.kind, phase.swing_leg, tuple(group)) for phase, group in zip(schedule.phases, knots)]
    if status is None:
        status = "optimal" if solution.success else "failed"
    cost, cost_terms = _with_swing_cost(scenario, solution.objective, solution.cost_terms)
    plan = Plan(status=status, cost=cost, cost_terms=cost_terms,
                disturbance={"p": list(scenario.disturbance.p), "q": list(scenario.disturbance.q)},
                solver={"return_status": solution.return_status, "iterations": solution.iterations,
                        "solve_time_s": solution.solve_time_s, "build_time_s": solution.build_time_s,
                        "selection_rounds": solution.selection_rounds, "attempts": []},
                scenario=scenario.to_dict(), footholds=footholds, phases=tuple(phases), diagnosis=diagnosis)
    if status == "failed":
        return plan
    timing, trajectory = time_plan(plan, scenario)
    return replace(plan, timing=timing, trajectory=trajectory)


def _with_swing_cost(scenario, objective, terms):
    """(cost, cost terms) of a plan: the NLP's, plus ``goal.swing_cost`` per swing for a goal scenario (a constant
    of each NLP; it prices the number of swings the search chooses, `planner.strategy.goal_search`)."""
    if scenario.goal is None:
        return objective, terms
    swings = scenario.gait.swings
    weighted = scenario.goal.swing_cost * swings
    return objective + weighted, {**terms, "swings": {"weight": scenario.goal.swing_cost, "value": float(swings),
                                                      "weighted": weighted}}


def _per_knot(tr, report):
    """``{family report name: {knot id: column}}`` from the blocked report outputs."""
    out = {}
    for output, ids in tr.report_knots.items():
        name = output.rsplit("_", 1)[0]
        values = report[output]
        for column, k in enumerate(ids):
            out.setdefault(name, {})[k] = values[:, column]
    return out


def _stances(contacts, com, swing_leg):
    """(model contacts, com) of a knot's loaded contacts, and of the legs that carried the swing at a touchdown."""
    def model(plan_contacts):
        return check_contacts([Contact(c.point, c.normal, c.mu) for c in plan_contacts])

    stances = [(model(contacts), com)]
    if swing_leg is not None:
        stances.append((model([c for c in contacts if c.leg != swing_leg]), com))
    return stances


def _contact(scenario, schedule, report, knot, leg):
    foothold = knot.footholds[leg]
    segment = schedule.segments[foothold]
    terrain = scenario.terrain_model
    curvature = scenario.robot.pad_curvature
    return PlanContact(leg=leg, point=tuple(report["footholds"][:, foothold]), normal=terrain.normal(segment),
                       mu=terrain.mu(segment), pad_curvature=None if math.isinf(curvature) else curvature)


def _forces(contacts, multipliers, weight):
    """[N] contact force vectors per box vertex from the cone-edge multipliers (weight-relative)."""
    edges = [tuple(np.array(e) for e in Contact(c.point, c.normal, c.mu).edges) for c in contacts]
    out = []
    for v in range(multipliers.shape[1]):
        vertex = []
        for i, (ccw, cw) in enumerate(edges):
            f = multipliers[2 * i, v] * ccw + multipliers[2 * i + 1, v] * cw
            vertex.append(tuple(weight * f))
        out.append(tuple(vertex))
    return tuple(out)


def _scalar(per_knot, name, k):
    column = per_knot.get(name, {}).get(k)
    return None if column is None else float(column[0])


def _sliding(per_knot, k):
    rotation = per_knot.get("delta_theta", {}).get(k)
    if rotation is None:
        return None
    return {"rotation": float(rotation[0]), "footprint": [float(v) for v in per_knot["footprint"][k]],
            "excursion": [float(v) for v in per_knot["excursion"][k]]}


def _terrain_distances(terrain, schedule, blocks, report):
    """Per knot, the terrain signed distance [m] of its base and of its swinging pad (None on the ground), from
    one `Terrain.signed_distance` evaluation."""
    air = [k for k, knot in enumerate(schedule.knots) if knot.air is not None]
    points = np.vstack([blocks["base"].T] + [report["pads"][:, k].reshape(-1, 2)[schedule.knots[k].lifted_leg][None]
                                             for k in air])
    values = np.atleast_1d(terrain.signed_distance(points))
    pads = dict(zip(air, values[len(schedule.knots):]))
    return [(values[k], pads.get(k)) for k in range(len(schedule.knots))]


def _margins(scenario, knot, k, smallest_multiplier, blocks, report, per_knot, distances):
    """The knot's `MARGINS`; ``distances``: the terrain distances of its base and swinging pad."""
    stability, robot = scenario.stability, scenario.robot
    base = blocks["base"][:, k]
    pads = report["pads"][:, k].reshape(-1, 2)
    distance = np.hypot(*(pads - base).T)
    kappa = _scalar(per_knot, "kappa_G", k)
    sides = per_knot.get("sliding_side", {}).get(k)
    room = per_knot.get("footprint_room", {}).get(k)
    return {
        "robust_equilibrium": smallest_multiplier,
        "strong_equilibrium": None,      # filled by plan_from_solution in strong plans
        "three_leg_lambda": (float(min(per_knot["lambda"][k]) - stability.lambda_margin)
                             if knot.kind == STANCE else None),
        "liftoff_curvature": None if kappa is None else -kappa - stability.kappa_margin,
        "bounded_sliding": None if sides is None else float(min(sides)),
        "footprint_on_segment": None if room is None else float(min(room)),
        "reach": float(min(distance.min() - robot.reach[0], robot.reach[1] - distance.max())),
        "base_clearance": float(distances[0] - robot.base_clearance),
        "pad_clearance": None if knot.air is None else float(distances[1] - robot.pad_clearance),
    }
