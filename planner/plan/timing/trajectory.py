"""The dense trajectory of a timed plan: samples of every body, the COM, the loaded legs and the inertial wrench.

Each interval of duration T is sampled at ``max(MIN_STEPS, ceil(T * rate))`` equal steps (so at least
``timing.rate`` samples per second), from its start knot included to its end knot excluded; the last knot closes the
list. Intervals without motion (duration 0) add no sample. The samples are columns (`Samples`), one row per sample:

    t        [s] from the first knot, increasing
    phase    the phase of the interval's end knot (`planner.plan.timing.durations.phase_durations`)
    base, com, pads   [m] on the straight motion of the interval (`planner.plan.motion`) at the profile's
             path parameter (`planner.plan.timing.profile`)
    loaded   per leg, whether its pad rests on a foothold over the interval
    inertial (p, q) [-], [m]: the homogeneous coordinates of gravity plus the inertial wrench of the moving
             masses, without the external part (`models.inertial.homogeneous_coordinates`)
    s, s_dot, s_ddot   the path parameter (the plan's knot index, fractional between knots) and its first two
             time derivatives [1/s], [1/s^2] (absent from climb.plan/2 and /3 files)

This module samples the stop-and-go profile (minimum jerk on every interval, at rest at every knot);
`planner.plan.timing.optimal` samples the time-optimal ones into the same columns.

Columns, not a dict per sample: a 256-swing climb has a quarter of a million samples, and dicts of tuples of them
cost most of a plan's memory and of the time to write and read its file (`planner.plan.document`,
`planner.plan.reader`).
"""

import base64
import math
from dataclasses import dataclass, fields

import numpy as np

from models.inertial import homogeneous_coordinates

from planner.plan.timing import profile
from planner.plan.timing.durations import displacement, masses_of

MIN_STEPS = 8    # samples per moving interval, at least: the differences of `climb verify` need a few


@dataclass(frozen=True, eq=False)
class Samples:
    """The trajectory's samples as columns (module docstring); ``n`` samples of ``legs`` legs."""

    t: np.ndarray          # (n,) [s]
    phase: np.ndarray      # (n,) int
    base: np.ndarray       # (n, 2) [m]
    com: np.ndarray        # (n, 2) [m]
    pads: np.ndarray       # (n, legs, 2) [m]
    loaded: np.ndarray     # (n, legs) bool
    inertial: np.ndarray   # (n, 2) [-], [m]
    s: np.ndarray | None = None        # (n,) the path parameter; None in climb.plan/2 and /3 files
    s_dot: np.ndarray | None = None    # (n,) [1/s]
    s_ddot: np.ndarray | None = None   # (n,) [1/s^2]

    def __len__(self):
        return len(self.t)

    def __eq__(self, other):
        return isinstance(other, Samples) and all(_same(getattr(self, f.name), getattr(other, f.name))
                                                  for f in fields(self))

    __hash__ = None

    @property
    def positions(self):
        """(n, legs + 1, 2) [m]: the base, then every pad (the masses of `planner.plan.timing.durations.masses_of`)."""
        return np.concatenate([self.base[:, None, :], self.pads], axis=1)


def _same(a, b):
    return a is b if a is None or b is None else np.array_equal(a, b)


def trajectory_samples(motions, timings, scenario):
    """``(Samples, velocity, acceleration)``: the samples of the module docstring, for intervals ``motions`` timed
    by ``timings``, and every body's exact velocity and acceleration at them (n, bodies, 2)."""
    masses = masses_of(scenario.robot)
    blocks, t0, last, last_index = [], 0.0, motions[-1], len(motions) - 1
    for index, (interval, timing) in enumerate(zip(motions, timings)):
        if timing.duration == 0.0:
            continue
        last, last_index = interval, index
        start, delta = displacement(interval)
        steps = max(MIN_STEPS, math.ceil(timing.duration * scenario.timing.rate))
        tau = np.arange(steps) / steps
        path = profile.position(tau)
        positions = start + path[:, None, None] * delta
        accelerations = (profile.acceleration(tau) / timing.duration ** 2)[:, None, None] * delta
        velocities = (profile.speed(tau) / timing.duration)[:, None, None] * delta
        law = (index + path, profile.speed(tau) / timing.duration, profile.acceleration(tau) / timing.duration ** 2)
        blocks.append((t0 + tau * timing.duration, interval, positions, accelerations, law, velocities))
        t0 += timing.duration
    end = np.vstack([last.base[1], last.pads[1]])[None]
    blocks.append((np.array([t0]), last, end, np.zeros_like(end), (np.array([last_index + 1.0]), np.zeros(1),
                                                                 np.zeros(1)), np.zeros_like(end)))
    times = np.concatenate([b[0] for b in blocks])
    positions = np.concatenate([b[2] for b in blocks])
    accelerations = np.concatenate([b[3] for b in blocks])
    legs = positions.shape[1] - 1
    phase = np.concatenate([np.full(len(b[0]), b[1].end[0]) for b in blocks])
    loaded = np.concatenate([np.repeat(np.isin(np.arange(legs), b[1].loaded)[None], len(b[0]), axis=0)
                             for b in blocks])
    p, q = homogeneous_coordinates(masses, positions, accelerations, scenario.gravity)
    com = np.einsum("j,njk->nk", masses, positions) / masses.sum()
    s, s_dot, s_ddot = (np.concatenate([b[4][j] for b in blocks]) for j in range(3))
    samples = Samples(t=times, phase=phase, base=positions[:, 0], com=com, pads=positions[:, 1:], loaded=loaded,
                      inertial=np.column_stack([p, q]), s=s, s_dot=s_dot, s_ddot=s_ddot)
    return samples, np.concatenate([b[5] for b in blocks]), accelerations


ENCODING = "base64, little-endian float64, row-major"   # the plan file's samples (`encode_samples`)
COLUMNS = {"t": (), "phase": (), "base": (2,), "com": (2,), "pads": ("legs", 2), "loaded": ("legs",),
           "inertial": (2,), "s": (), "s_dot": (), "s_ddot": ()}
"""The columns of `Samples` in the plan file, with the shape of one sample's entry ("legs": the number of legs)."""


def encode_samples(samples):
    """The plan file's ``samples``: every column as ``ENCODING`` text (one JSON string per column, no per-number
    formatting: a 256-swing trajectory writes and reads in milliseconds)."""
    data = {"encoding": ENCODING, "count": len(samples), "legs": samples.pads.shape[1]}
    for name in COLUMNS:
        column = np.ascontiguousarray(getattr(samples, name), dtype="<f8")
        data[name] = base64.b64encode(column.tobytes()).decode("ascii")
    return data
