"""The dense trajectory of a timed plan: samples of every body, the COM, the loaded legs and the inertial wrench.

Each interval of duration T is sampled at ``max(MIN_STEPS, ceil(T * rate))`` equal steps (so at least
``timing.rate`` samples per second), from its start knot included to its end knot excluded; the last knot closes the
list. Intervals without motion (duration 0) add no sample. A sample holds

    t        [s] from the first knot, increasing
    phase    the phase of the interval's end knot (`planner.timing.durations.phase_durations`)
    base, com, pads   [m] on the straight motion of the interval (`planner.motion`) at the profile's
             path parameter (`planner.timing.profile`)
    loaded   the legs whose pads rest on a foothold over the interval
    inertial (p, q) [-], [m]: the homogeneous coordinates of gravity plus the inertial wrench of the moving
             masses, without the external part (`models.inertial.homogeneous_coordinates`)
"""

import gc
import math
from contextlib import contextmanager

import numpy as np

from models.inertial import homogeneous_coordinates

from . import profile
from .durations import displacement, masses_of

MIN_STEPS = 8    # samples per moving interval, at least: the differences of `climb verify` need a few


@contextmanager
def collector_paused():
    """The cyclic garbage collector off for a while: building (or serialising) a long plan's tens of thousands of
    sample dicts makes no reference cycles, but triggers collections that scan every container of the plan, half
    of the time of a 64-swing trajectory."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def trajectory_samples(motions, timings, scenario):
    """The list of sample dicts of the module docstring, for intervals ``motions`` timed by ``timings``."""
    with collector_paused():
        return _trajectory_samples(motions, timings, scenario)


def _trajectory_samples(motions, timings, scenario):
    masses = masses_of(scenario.robot)
    samples, t0, last = [], 0.0, motions[-1]
    for interval, timing in zip(motions, timings):
        if timing.duration == 0.0:
            continue
        last = interval
        start, delta = displacement(interval)
        steps = max(MIN_STEPS, math.ceil(timing.duration * scenario.timing.rate))
        tau = np.arange(steps) / steps
        positions = start + profile.position(tau)[:, None, None] * delta
        accelerations = (profile.acceleration(tau) / timing.duration ** 2)[:, None, None] * delta
        samples += _samples(t0 + tau * timing.duration, interval, positions, accelerations, masses, scenario.gravity)
        t0 += timing.duration
    end = np.vstack([last.base[1], last.pads[1]])[None]
    return samples + _samples(np.array([t0]), last, end, np.zeros_like(end), masses, scenario.gravity)


def _samples(times, interval, positions, accelerations, masses, gravity):
    """Sample dicts at ``times`` (n,) of bodies at ``positions`` with ``accelerations`` (n, bodies, 2)."""
    p, q = homogeneous_coordinates(masses, positions, accelerations, gravity)
    com = np.einsum("j,njk->nk", masses, positions) / masses.sum()
    loaded = list(interval.loaded)
    return [{"t": t, "phase": interval.end[0], "base": tuple(x[0]), "com": tuple(c), "pads": tuple(map(tuple, x[1:])),
             "loaded": list(loaded), "inertial": (pi, qi)}
            for t, x, c, pi, qi in zip(times.tolist(), positions.tolist(), com.tolist(), np.atleast_1d(p).tolist(),
                                       np.atleast_1d(q).tolist())]
