"""Plan files of the older formats, made from a current one: what climb.plan/1 and /2 files hold."""

import copy
import math

from sample_columns import sample_objects

OLD_NAMES = {"robust_equilibrium": "force", "strong_equilibrium": "strong", "three_leg_lambda": "lambda",
             "liftoff_curvature": "kappa_G", "bounded_sliding": "sliding", "footprint_on_segment": "footprint",
             "reach": "reach"}      # the climb.plan/1 and /2 margin names; both also stored one "clearance"


def as_old_file(data, schema):
    """``data`` (a climb.plan/4 file's JSON) as a file of ``schema`` would hold it."""
    old = copy.deepcopy(data)
    old["schema"] = schema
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
