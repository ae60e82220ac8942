"""Reading plan files (``"schema": "climb.plan/4"``, written by `planner.plan.document.Plan.write`) for `climb verify`
and `climb replay`, trusting nothing in them. Older files are read too: ``climb.plan/1`` (before timing) has no
timing and no trajectory; ``/2`` and ``/3`` store the trajectory's samples as one JSON object each (``/4``: encoded
columns, `planner.plan.timing.encode_samples`); ``climb.plan/1`` and ``/2`` store the margins under their old names
(`LEGACY_MARGINS`), read as their `planner.plan.document.MARGINS` names, and one combined clearance margin, the smaller
of base_clearance and pad_clearance: which one it was is not in the file, so it is checked for its shape and
dropped, and those two margins read as not stored (`margins_not_stored`; `climb verify` recomputes them and
says so).

`read_plan` turns a file into the `planner.plan.document` dataclasses; `plan_from_dict`
does the same for already parsed JSON. Every problem is one `PlanFileError`
naming the file and the field as a path into the JSON document, e.g.
``plan.json: field 'phases[1].knots[2].com': must be a list of 2 finite numbers, got [1.0, 'x']``.
The embedded scenario is rebuilt and re-validated as a `planner.inputs.scenario.Scenario`
(`scenario_from_dict`), so a tampered robot or terrain is caught too.

What is checked here is the *shape* of the file (types, finiteness, lengths,
counts consistent with the robot and the phases); whether the numbers describe
a sound plan is `planner.verify.knots`'s job.
"""

import base64
import binascii
import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from models import WrenchBox
from models.errors import ModelInputError

from planner.base.errors import PlanFileError, ScenarioError
from planner.base.textfile import read_user_text
from planner.inputs.scenario import (EQUILIBRIA, MU_STRATEGIES, TIMING_PROFILES, CostWeights, Foothold, Gait, Goal,
                                     Knots, Robot, Scenario, SolverOptions, Stability, TerrainSpec, TimingOptions)
from planner.inputs.terrain_profile import TerrainProfile
from planner.plan.document import MARGINS, READABLE_SCHEMAS, SCHEMA, Plan, PlanContact, PlanKnot, PlanPhase
from planner.plan.motion import MODEL
from planner.plan.timing.trajectory import COLUMNS, ENCODING, Samples

STATUSES = ("optimal", "feasible", "failed")
LEGACY_MARGINS = {          # the margin names of climb.plan/1 and /2 files -> their MARGINS name (None: dropped)
    "force": "robust_equilibrium", "strong": "strong_equilibrium", "lambda": "three_leg_lambda",
    "kappa_G": "liftoff_curvature", "sliding": "bounded_sliding", "footprint": "footprint_on_segment",
    "reach": "reach", "clearance": None}
LEGACY_SCHEMAS = ("climb.plan/1", "climb.plan/2")
UNTIMED_SCHEMA = "climb.plan/1"   # before timing: no timing, no trajectory, no foothold_fraction in attempts
QUASI_STATIC_SLIDING = ("climb.plan/1", "climb.plan/2", "climb.plan/3")   # planned before the inertial tilt
NO_TILT = WrenchBox(p=(0.0, 0.0), q=(0.0, 0.0))
PHASE_KINDS = ("stance", "swing")
BOX_VERTICES = 4     # WrenchBox.vertices()


def _describe(value):
    text = json.dumps(value, allow_nan=True) if _jsonable(value) else repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _jsonable(value):
    try:
        json.dumps(value, allow_nan=True)
    except (TypeError, ValueError):
        return False
    return True


class _Node:
    """One JSON value at a dotted path; typed accessors raise `PlanFileError` naming file and path."""

    def __init__(self, value, source, path):
        self.value, self.source, self.path = value, source, path

    def error(self, message, path=None):
        return PlanFileError(f"{self.source}: field '{path or self.path or '<top level>'}': {message}")

    def _child_path(self, key):
        if isinstance(key, int):
            return f"{self.path}[{key}]"
        return f"{self.path}.{key}" if self.path else key

    # --- containers

    def obj(self):
        if not isinstance(self.value, dict):
            raise self.error(f"must be an object, got {_describe(self.value)}")
        return self

    def __getitem__(self, key):
        self.obj()
        if key not in self.value:
            raise self.error("is missing", self._child_path(key))
        return _Node(self.value[key], self.source, self._child_path(key))

    def get(self, key):
        """The child ``key``, or None when it is absent or null."""
        self.obj()
        if self.value.get(key) is None:
            return None
        return self[key]

    def items(self, length=None, minimum=0):
        """The list's elements as nodes; exactly ``length`` of them, or at least ``minimum``."""
        if not isinstance(self.value, list):
            raise self.error(f"must be a list, got {_describe(self.value)}")
        if length is not None and len(self.value) != length:
            raise self.error(f"must have {length} items, got {len(self.value)}")
        if len(self.value) < minimum:
            raise self.error(f"must have at least {minimum} item(s), got {len(self.value)}")
        return [_Node(v, self.source, self._child_path(i)) for i, v in enumerate(self.value)]

    # --- scalars

    def number(self, allow_null=False, minimum=None):
        """A finite float (JSON ``NaN``/``Infinity`` rejected); ``None`` for null when ``allow_null``."""
        v = self.value
        if v is None and allow_null:
            return None
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            allowed = "a finite number or null" if allow_null else "a finite number"
            raise self.error(f"must be {allowed}, got {_describe(v)}")
        if not math.isfinite(v):
            raise self.error(f"must be a finite number, got {v}")
        if minimum is not None and v < minimum:
            raise self.error(f"must be a number >= {minimum:g}, got {v:g}")
        return float(v)

    def integer(self, lo=None, hi=None, allow_null=False):
        v = self.value
        if v is None and allow_null:
            return None
        bounds = f" in [{lo}, {hi}]" if lo is not None and hi is not None else f" >= {lo}" if lo is not None else ""
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.error(f"must be an integer{bounds}{' or null' if allow_null else ''}, got {_describe(v)}")
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            raise self.error(f"must be an integer{bounds}, got {v}")
        return v

    def boolean(self):
        if not isinstance(self.value, bool):
            raise self.error(f"must be true or false, got {_describe(self.value)}")
        return self.value

    def string(self, choices=None):
        v = self.value
        if not isinstance(v, str) or (choices and v not in choices):
            allowed = f"one of {', '.join(repr(c) for c in choices)}" if choices else "a string"
            raise self.error(f"must be {allowed}, got {_describe(v)}")
        return v

    def vector(self, length=2):
        """A tuple of ``length`` finite floats."""
        v = self.value
        if (not isinstance(v, list) or len(v) != length
                or any(isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) for x in v)):
            raise self.error(f"must be a list of {length} finite numbers, got {_describe(v)}")
        return tuple(float(x) for x in v)

    def interval(self):
        lo, hi = self.vector(2)
        if lo > hi:
            raise self.error(f"must be [lo, hi] with lo <= hi, got [{lo:g}, {hi:g}]")
        return lo, hi


# --- files ------------------------------------------------------------------------------------------

def read_plan(path):
    """Read and validate the plan file at ``path``; every problem is one `PlanFileError` naming file and field."""
    path = Path(path)
    text = read_user_text(path, PlanFileError, "a plan file (.json)")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise PlanFileError(f"{path}: is not valid JSON ({error.msg} at line {error.lineno}, column {error.colno}); "
                            f"a truncated file?") from None
    except RecursionError:
        raise PlanFileError(f"{path}: is not a plan file (JSON nested too deeply)") from None
    return plan_from_dict(data, source=path)


def plan_from_dict(data, source="<plan>"):
    """The `Plan` of parsed plan-file JSON ``data``; ``source`` names the file in error messages."""
    root = _Node(data, source, "")
    if not isinstance(data, dict):
        raise root.error(f"a plan file must be a JSON object with \"schema\": {SCHEMA!r}, got {_describe(data)}")
    schema = root.get("schema")
    if schema is None or schema.value not in READABLE_SCHEMAS:
        found = None if schema is None else schema.value
        raise root.error(f"must be one of {', '.join(map(repr, READABLE_SCHEMAS))} (the plan formats this climb "
                         f"reads), got {_describe(found)}", "schema")
    scenario = scenario_from_dict(root["scenario"])
    legs = scenario.robot.legs
    status = root["status"].string(STATUSES)
    cost = root["cost"].number(allow_null=status == "failed")
    cost_terms = {}
    for name in root["cost_terms"].obj().value:
        node = root["cost_terms"][name]
        cost_terms[name] = {key: node[key].number(allow_null=status == "failed")
                            for key in ("weight", "value", "weighted")}
    disturbance = root["disturbance"]
    disturbance = {"p": list(disturbance["p"].interval()), "q": list(disturbance["q"].interval())}
    solver = root["solver"]
    solver_info = {"return_status": solver["return_status"].string(),
                   "iterations": solver["iterations"].integer(lo=0),
                   "solve_time_s": solver["solve_time_s"].number(allow_null=True),
                   "build_time_s": solver["build_time_s"].number(allow_null=True),
                   "selection_rounds": solver["selection_rounds"].integer(lo=1),
                   "attempts": [_attempt(a, old=schema.value == UNTIMED_SCHEMA) for a in solver["attempts"].items()]}
    phases_node = root["phases"]
    phase_nodes = phases_node.items(minimum=1)
    swings = sum(1 for node in phase_nodes if node["kind"].string(PHASE_KINDS) == "swing")
    footholds = _footholds(root["footholds"], scenario, legs + swings)
    margin_names = _margin_names(schema.value)
    phases = tuple(_phase(node, legs, margin_names) for node in phase_nodes)
    diagnosis = root.get("diagnosis")
    root["motion"].string((MODEL,))
    timed = schema.value != UNTIMED_SCHEMA and root.get("timing") is not None
    timing = _timing(root["timing"], len(phases)) if timed else None
    trajectory = root.get("trajectory") if timed else None
    if timed and (trajectory is None) != (timing["total"] is None):
        raise root.error("must be the samples of a timed plan and null in an untimed one"
                         if trajectory is None else "must be null in an untimed plan", "trajectory")
    if trajectory is not None:
        trajectory = _trajectory(trajectory, legs, len(phases), schema.value)
    search = root.get("search")        # [goal] plans only; absent before issue 15
    if (search is None) != (scenario.goal is None) and status != "failed":
        raise root.error("must be the search record of a plan with a [goal], and null without one", "search")
    if search is not None:
        chosen = search["chosen"].integer(lo=0)
        candidates = search["candidates"].items(minimum=chosen + 1)
        if candidates[chosen]["status"].string(("planned",)) and (scenario.gait.targets is None or list(
                scenario.gait.targets) != [t.integer(lo=0) for t in candidates[chosen]["targets"].items()]):
            raise search.error("the chosen candidate's targets must be the gait.targets of the plan's scenario",
                               f"{search.path}.candidates[{chosen}].targets")
    return Plan(status=status, cost=math.nan if cost is None else cost, cost_terms=cost_terms,
                disturbance=disturbance, solver=solver_info, scenario=data["scenario"], footholds=footholds,
                phases=phases, diagnosis=None if diagnosis is None else diagnosis.obj().value,
                timing=timing, trajectory=trajectory, search=None if search is None else search.obj().value,
                schema=schema.value)


def _margin_names(schema):
    """``{name in the file: name in MARGINS or None}`` of the margins a file of ``schema`` stores."""
    return LEGACY_MARGINS if schema in LEGACY_SCHEMAS else {name: name for name in MARGINS}


def sliding_budget(schema, scenario):
    """The inertial wrenches whose tilt the bounded-sliding cones of a plan of ``schema`` hold for: the scenario's
    inertial budget (`planner.inputs.scenario.Scenario.inertial_budget`), or none for files planned before the tilt
    (climb.plan/1 to /3 stored the quasi-static cone's margins; their timing is checked for sliding under its
    sampled wrench by `planner.verify.timing`, ``dynamic_sliding``)."""
    return NO_TILT if schema in QUASI_STATIC_SLIDING else scenario.inertial_budget


def margins_not_stored(schema):
    """The `MARGINS` a plan file of ``schema`` does not store (read as null): climb.plan/1 and /2 files store
    one combined clearance margin instead of base_clearance and pad_clearance."""
    stored = set(_margin_names(schema).values())
    return tuple(name for name in MARGINS if name not in stored)


def _timing(node, phases):
    intervals = [{"start": list(i["start"].vector(2)), "end": list(i["end"].vector(2)),
                  "duration": _unlimited(i["duration"].number(allow_null=True, minimum=0.0)),
                  "limited_by": i["limited_by"].string()} for i in node["intervals"].items(minimum=1)]
    for interval in intervals:
        interval["start"], interval["end"] = [int(v) for v in interval["start"]], [int(v) for v in interval["end"]]
    total = node["total"].number(allow_null=True, minimum=0.0)
    untimed = node.get("untimed")
    if (total is None) == (untimed is None):
        raise node.error("must have either a total or an 'untimed' reason", node._child_path("total"))
    blends = node.get("blends")           # absent before the fly-through profile: every knot a rest
    description = node.get("description")
    summary = {name: None if node.get(name) is None else {key: value.number() for key, value in
                                                          ((k, node[name][k]) for k in node[name].obj().value)}
               for name in ("peaks", "reserve")}   # absent from untimed plans and before the fly-through profile
    if description is None:        # before the fly-through profile, "profile" described the one profile there was
        profile, text = "stop-and-go", node["profile"].string()
    else:
        profile, text = node["profile"].string(TIMING_PROFILES), description.string()
    return {"profile": profile, "description": text,
            "blends": [0.0] * (len(intervals) + 1) if blends is None else [
                b.number(minimum=0.0) for b in blends.items(length=len(intervals) + 1)],
            "intervals": intervals,
            "phases": [{"kind": ph["kind"].string(PHASE_KINDS), "swing_leg": ph["swing_leg"].integer(allow_null=True),
                        "duration": _unlimited(ph["duration"].number(allow_null=True, minimum=0.0))}
                       for ph in node["phases"].items(length=phases)],
            "total": total, "untimed": None if untimed is None else untimed.string(), **summary,
            **({} if node.get("inertial_budget") is None else {"inertial_budget": {
                side: list(node["inertial_budget"][side].vector(2)) for side in ("p", "q")}})}


def _trajectory(node, legs, phases, schema):
    """``{"rate", "samples": Samples}``: encoded columns in climb.plan/4 files, a JSON object per sample before."""
    rate = node["rate"].number(minimum=0.0)
    columns = _sample_columns(node["samples"], legs) if schema == SCHEMA else _sample_objects(node["samples"], legs)
    return {"rate": rate, "samples": _samples(node["samples"], columns, legs, phases)}


def _sample_objects(node, legs):
    """The columns of a list of sample objects (climb.plan/2 and /3)."""
    t, phase, base, com, pads, loaded, inertial = [], [], [], [], [], [], []
    for sample in node.items(minimum=2):
        t.append(sample["t"].number())
        phase.append(sample["phase"].integer(lo=0))
        base.append(sample["base"].vector(2))
        com.append(sample["com"].vector(2))
        pads.append([pad.vector(2) for pad in sample["pads"].items(length=legs)])
        mask = [0.0] * legs
        for leg in sample["loaded"].items():
            mask[leg.integer(0, legs - 1)] = 1.0
        loaded.append(mask)
        inertial.append(sample["inertial"].vector(2))
    return {name: np.array(values, dtype=float) for name, values in
            (("t", t), ("phase", phase), ("base", base), ("com", com), ("pads", pads), ("loaded", loaded),
             ("inertial", inertial))}


def _sample_columns(node, legs):
    """The decoded columns of climb.plan/4 samples (`planner.plan.timing.encode_samples`), each of its stated shape."""
    node["encoding"].string((ENCODING,))
    count = node["count"].integer(lo=2)
    node["legs"].integer(legs, legs)
    out = {}
    for name, shape in COLUMNS.items():
        shape = (count, *(legs if n == "legs" else n for n in shape))
        column = node[name]
        try:
            raw = base64.b64decode(column.string(), validate=True)
        except binascii.Error as error:
            raise column.error(f"must be base64 text ({error})") from None
        if len(raw) != 8 * math.prod(shape):
            raise column.error(f"must hold {math.prod(shape)} float64 values (shape {shape}), got {len(raw) / 8:g}")
        values = np.frombuffer(raw, dtype="<f8").reshape(shape).astype(float)
        bad = np.flatnonzero(~np.isfinite(values.ravel()))
        if len(bad):
            raise column.error(f"must hold finite numbers, got {values.ravel()[bad[0]]} at value {bad[0]}")
        out[name] = values
    return out


def _samples(node, columns, legs, phases):
    """`Samples` of decoded ``columns``: phases integers in range, loaded legs 0 or 1, times from 0 (their order
    and everything else is `climb verify`'s)."""
    phase, loaded = columns["phase"], columns["loaded"]
    bad = np.flatnonzero((phase != np.round(phase)) | (phase < 0) | (phase > phases - 1))
    if len(bad):
        raise node.error(f"sample {bad[0]}: phase must be an integer in [0, {phases - 1}], got {phase[bad[0]]:g}")
    bad = np.flatnonzero(~np.isin(loaded, (0.0, 1.0)).all(axis=1))
    if len(bad):
        raise node.error(f"sample {bad[0]}: loaded must be 0 or 1 per leg, got {loaded[bad[0]].tolist()}")
    return Samples(t=columns["t"], phase=phase.astype(int), base=columns["base"], com=columns["com"],
                   pads=columns["pads"], loaded=loaded.astype(bool), inertial=columns["inertial"],
                   s=columns.get("s"), s_dot=columns.get("s_dot"), s_ddot=columns.get("s_ddot"))


def _attempt(node, old):
    """One solve attempt; ``old`` (climb.plan/1) files have no foothold_fraction: theirs was 0.5."""
    return {"name": node["name"].string(), "mu_strategy": node["mu_strategy"].string(MU_STRATEGIES),
            "guess_height": node["guess_height"].number(),
            "foothold_fraction": 0.5 if old else node["foothold_fraction"].number(),
            "return_status": node["return_status"].string(),
            "iterations": node["iterations"].integer(lo=0), "verified": node["verified"].boolean()}


def _footholds(node, scenario, count):
    out = []
    segments = scenario.terrain.segment_count
    for item in node.items(length=count):
        out.append({"segment": item["segment"].integer(0, segments - 1), "s": item["s"].number(),
                    "point": item["point"].vector(2)})
    return tuple(out)


def _phase(node, legs, margin_names):
    kind = node["kind"].string(PHASE_KINDS)
    if kind == "swing":
        swing_leg = node["swing_leg"].integer(0, legs - 1)
    else:
        swing_leg = node["swing_leg"].integer(allow_null=True)
        if swing_leg is not None:
            raise node["swing_leg"].error(f"must be null in a stance phase, got {swing_leg}")
    loaded = legs if kind == "stance" else legs - 1
    knots = tuple(_knot(k, legs, loaded, margin_names) for k in node["knots"].items(minimum=1))
    for k, knot in zip(node["knots"].items(), knots):
        if (knot.touchdown_forces is None) == knot.touchdown:
            raise k.error("must be a list of per-vertex forces at a touchdown knot and null elsewhere",
                          k._child_path("touchdown_forces"))
    return PlanPhase(kind, swing_leg, knots)


def _knot(node, legs, loaded, margin_names):
    contacts = tuple(_contact(c, legs) for c in node["contacts"].items(length=loaded))
    forces = []
    for vertex in node["forces"].items(length=BOX_VERTICES):
        forces.append(tuple(f.vector(2) for f in vertex.items(length=loaded)))
    margins_node = node["margins"].obj()
    margins = dict.fromkeys(MARGINS)          # in MARGINS order; a margin the file does not store is null
    for stored, name in margin_names.items():
        value = margins_node[stored].number(allow_null=True)
        if name is not None:
            margins[name] = value
    sliding = node.get("predicted_sliding")
    predicted = None
    if sliding is not None:
        predicted = {"rotation": sliding["rotation"].number(),
                     "footprint": [f.number() for f in sliding["footprint"].items(length=legs - 1)],
                     "excursion": [f.number() for f in sliding["excursion"].items(length=legs - 1)]}
    touchdown = node.get("touchdown_forces")
    touchdown_forces = None if touchdown is None else tuple(
        tuple(f.vector(2) for f in vertex.items(length=legs - 1)) for vertex in touchdown.items(length=BOX_VERTICES))
    return PlanKnot(
        com=node["com"].vector(2), base=node["base"].vector(2),
        pads=tuple(p.vector(2) for p in node["pads"].items(length=legs)),
        liftoff=node["liftoff"].boolean(), touchdown=node["touchdown"].boolean(), contacts=contacts,
        forces=tuple(forces), lambdas=tuple(v.number() for v in node["lambdas"].items(length=loaded)),
        margins=margins, kappa_G=node["kappa_G"].number(allow_null=True), predicted_sliding=predicted,
        internal_force=node["internal_force"].number(allow_null=True, minimum=0.0), touchdown_forces=touchdown_forces)


def _contact(node, legs):
    curvature = node["pad_curvature"].number(allow_null=True, minimum=0.0)
    return PlanContact(leg=node["leg"].integer(0, legs - 1), point=node["point"].vector(2),
                       normal=node["normal"].vector(2), mu=node["mu"].number(minimum=0.0), pad_curvature=curvature)


# --- the embedded scenario --------------------------------------------------------------------------

def _unlimited(value):
    """A limit written as null (JSON has no infinity) is no limit."""
    return math.inf if value is None else value


def _terrain(node):
    """The `TerrainSpec` of a plan's ``scenario.terrain``; a profile's simplification is recomputed, and a terrain
    that differs from it is refused (by `TerrainSpec`)."""
    vertices = tuple(v.vector(2) for v in node["vertices"].items(minimum=2))
    mu = tuple(m.number(minimum=0.0) for m in node["mu"].items(minimum=1))
    profile_node = node.get("profile")          # absent before terrain profiles, null without one
    return TerrainSpec(vertices=vertices, mu=mu, profile=None if profile_node is None else _profile(profile_node))


def _profile(node):
    """The `TerrainProfile` of the embedded raw points, its ``kept`` and ``error`` recomputed and compared."""
    point_mu = node.get("mu")
    try:
        profile = TerrainProfile(path=node["path"].string(), tolerance=node["tolerance"].number(),
                                 points=tuple(p.vector(2) for p in node["points"].items(minimum=2)),
                                 mu=None if point_mu is None else tuple(m.number() for m in point_mu.items()))
    except ScenarioError as error:
        raise node.error(str(error)) from None
    kept = tuple(k.integer(lo=0) for k in node["kept"].items(minimum=2))
    if kept != profile.kept:
        raise node["kept"].error(f"must be the {len(profile.kept)} indices Douglas-Peucker keeps from the points "
                                 f"at tolerance {profile.tolerance:g} m, got {len(kept)} other ones")
    error = node["error"].number(minimum=0.0)
    if not math.isclose(error, profile.error, rel_tol=1e-9, abs_tol=1e-12):
        raise node["error"].error(f"must be the largest distance of the points to the simplified polyline, "
                                  f"{profile.error:.6g} m, got {error:.6g} m")
    return profile


def scenario_from_dict(node_or_data, source="<plan>"):
    """Rebuild the validated `Scenario` embedded in a plan (``Scenario.to_dict`` inverted).

    Accepts a raw dict (e.g. ``plan.scenario``) or a node of `plan_from_dict`.
    """
    node = node_or_data if isinstance(node_or_data, _Node) else _Node(node_or_data, source, "scenario")
    node.obj()
    try:
        terrain = _terrain(node["terrain"])
        r = node["robot"]
        robot = Robot(base_mass=r["base_mass"].number(), pad_mass=r["pad_mass"].number(),
                      pad_radius=r["pad_radius"].number(), reach=r["reach"].vector(2),
                      base_clearance=r["base_clearance"].number(), pad_clearance=r["pad_clearance"].number(),
                      foothold_margin=r["foothold_margin"].number(), base_inertia=r["base_inertia"].number(),
                      legs=r["legs"].integer())
        start = tuple(Foothold(segment=f["segment"].integer(0, terrain.segment_count - 1), s=f["s"].number())
                      for f in node["start"].items(minimum=1))
        g = node["gait"]
        targets = g.get("targets")
        gait = Gait(swings=g["swings"].integer(lo=1), order=tuple(o.integer() for o in g["order"].items(minimum=1)),
                    targets=None if targets is None else tuple(t.integer() for t in targets.items()))
        d = node["disturbance"]
        disturbance = WrenchBox(p=d["p"].interval(), q=d["q"].interval())
        s = node["stability"]
        stability = Stability(sliding_tolerance=s["sliding_tolerance"].number(),
                              lambda_margin=s["lambda_margin"].number(), kappa_margin=s["kappa_margin"].number(),
                              equilibrium=s["equilibrium"].string(EQUILIBRIA),
                              strong_margin=s["strong_margin"].number())
        k = node["knots"]
        knots = Knots(stance=k["stance"].integer(lo=2), swing=k["swing"].integer(lo=2))
        c = node["cost"]
        cost = CostWeights(**{name: c[name].number() for name in ("robustness", "sliding", "smoothness")})
        sv = node["solver"]
        solver = SolverOptions(max_iter=sv["max_iter"].integer(lo=1), tol=sv["tol"].number(),
                               mu_strategy=sv["mu_strategy"].string(MU_STRATEGIES),
                               attempts=sv["attempts"].integer(lo=1))
        e = node.get("external")           # absent from climb.plan/1 files: no external part
        external = WrenchBox() if e is None else WrenchBox(p=e["p"].interval(), q=e["q"].interval())
        t = node.get("timing")
        # a plan timed before the fly-through profile has none: it stopped at every knot
        timing = TimingOptions() if t is None else TimingOptions(
            profile=t["profile"].string(TIMING_PROFILES) if t.get("profile") is not None else "stop-and-go",
            **{f.name: _unlimited(t[f.name].number(allow_null=True)) for f in dataclasses.fields(TimingOptions)
               if f.name != "profile"})
        goal_node = node.get("goal")        # absent before issue 15, null without a goal
        goal = None if goal_node is None else Goal(
            x=goal_node["x"].number(), swing_cost=goal_node["swing_cost"].number(),
            max_swings=goal_node["max_swings"].integer(lo=1), evaluations=goal_node["evaluations"].integer(lo=1))
        return Scenario(name=node["name"].string(), description=node["description"].string(),
                        gravity=node["gravity"].number(), terrain=terrain, robot=robot, start=start, gait=gait,
                        disturbance=disturbance, stability=stability, knots=knots, cost=cost, solver=solver,
                        external=external, timing=timing, goal=goal)
    except ScenarioError as error:      # a FieldError of the scenario dataclasses: "key 'robot.reach': ..."
        key = getattr(error, "key", None)
        detail = getattr(error, "detail", str(error))
        raise node.error(detail, f"{node.path}.{key}" if key else node.path) from None
    except ModelInputError as error:
        raise node.error(str(error)) from None
