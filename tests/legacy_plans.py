"""Plan files of the older formats, made from a current one: what climb.plan/1 to /3 files hold."""

import copy
import dataclasses
import math

from planner.plan.reader import NO_TILT
from planner.plan.timing import PROFILE, time_plan
from tests.sample_columns import sample_objects
from tests.stored_margins import with_sliding_margins

OLD_NAMES = {"robust_equilibrium": "force", "strong_equilibrium": "strong", "three_leg_lambda": "lambda",
             "liftoff_curvature": "kappa_G", "bounded_sliding": "sliding", "footprint_on_segment": "footprint",
             "reach": "reach"}      # the climb.plan/1 and /2 margin names; both also stored one "clearance"


def quasi_static(plan, scenario):
    """``plan`` as the planner before climb.plan/4 made it: timed stop-and-go (every knot a rest) and its stored
    bounded-sliding margins those of the quasi-static cone (no inertial tilt)."""
    stop = dataclasses.replace(scenario, timing=dataclasses.replace(scenario.timing, profile="stop-and-go"))
    timing, trajectory = time_plan(plan, stop)
    plan = dataclasses.replace(plan, timing=timing, trajectory=trajectory, scenario=stop.to_dict())
    return with_sliding_margins(plan, stop, NO_TILT)


def as_old_file(data, schema):
    """``data`` (a climb.plan/4 file's JSON of a `quasi_static` plan) as a file of ``schema`` would hold it."""
    old = copy.deepcopy(data)
    old["schema"] = schema
    old["scenario"]["timing"].pop("profile", None)
    if old.get("timing") is not None:              # before the fly-through profile: "profile" described it
        for key in ("description", "blends", "peaks", "reserve"):
            old["timing"].pop(key, None)
        old["timing"]["profile"] = PROFILE
    if old.get("trajectory") is not None:          # climb.plan/2 and /3: one JSON object per sample
        old["trajectory"]["samples"] = sample_objects(data)
    if schema == "climb.plan/3":
        return old
    for phase in old["phases"]:
        for knot in phase["knots"]:
            margins = knot["margins"]
            pad = math.inf if margins["pad_clearance"] is None else margins["pad_clearance"]
            knot["margins"] = {**{OLD_NAMES[name]: margins[name] for name in OLD_NAMES},
                               "clearance": min(margins["base_clearance"], pad)}
    if schema == "climb.plan/1":        # before timing: no timing, no trajectory, no foothold fraction
        for key in ("timing", "trajectory"):
            del old[key]
        for key in ("timing", "external"):
            del old["scenario"][key]
        for attempt in old["solver"]["attempts"]:
            del attempt["foothold_fraction"]
    return old
