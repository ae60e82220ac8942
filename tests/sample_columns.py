"""The trajectory samples of plan-file JSON as numpy columns, and back: what tests edit in a climb.plan/4 file."""

import base64

import numpy as np

from planner.plan.timing.trajectory import COLUMNS


def sample_columns(data):
    """``{column: array}`` of the samples of plan-file JSON ``data`` (phase and loaded as floats, as stored)."""
    samples = data["trajectory"]["samples"]
    count, legs = samples["count"], samples["legs"]
    return {name: np.frombuffer(base64.b64decode(samples[name]), dtype="<f8").reshape(
        count, *(legs if n == "legs" else n for n in shape)).copy() for name, shape in COLUMNS.items()}


def set_sample_columns(data, columns):
    """Store ``columns`` (every column of `sample_columns`, edited) as the samples of ``data``."""
    samples = data["trajectory"]["samples"]
    samples["count"] = len(columns["t"])
    for name in COLUMNS:
        samples[name] = base64.b64encode(np.ascontiguousarray(columns[name], dtype="<f8").tobytes()).decode("ascii")


def sample_objects(data):
    """The samples of ``data`` as the JSON objects of climb.plan/2 and /3 files."""
    c = sample_columns(data)
    return [{"t": float(c["t"][i]), "phase": int(c["phase"][i]), "base": c["base"][i].tolist(),
             "com": c["com"][i].tolist(), "pads": c["pads"][i].tolist(),
             "loaded": np.flatnonzero(c["loaded"][i]).tolist(), "inertial": c["inertial"][i].tolist()}
            for i in range(len(c["t"]))]
