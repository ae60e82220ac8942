"""The timed motion at any instant (`planner.plan.timing.law`) against the plan's own records of it: the stored
trajectory samples (computed by `planner.plan.timing.optimal` and `planner.plan.timing.trajectory`, not by the law), the
knots where the robot rests at the stored interval durations, and finite differences of its own positions.

Both profiles: the default plan (fly-through) and the same path re-timed stop-and-go."""

import dataclasses

import numpy as np
import pytest

from planner.plan.motion import intervals
from planner.plan.reader import scenario_from_dict
from planner.plan.timing import time_plan
from planner.plan.timing.law import timed_motion
from tests.planning import solved


@pytest.fixture(scope="module")
def fly_through():
    return solved("zigzag_30")[1]


@pytest.fixture(scope="module")
def stop_and_go(fly_through):
    scenario = scenario_from_dict(fly_through.scenario)
    stop = dataclasses.replace(scenario, timing=dataclasses.replace(scenario.timing, profile="stop-and-go"))
    timing, trajectory = time_plan(fly_through, stop)
    return dataclasses.replace(fly_through, scenario=stop.to_dict(), timing=timing, trajectory=trajectory)


@pytest.fixture(params=["fly_through", "stop_and_go"])
def timed(request):
    return request.getfixturevalue(request.param)


def test_the_profiles_differ(fly_through, stop_and_go):
    assert fly_through.timing["profile"] != stop_and_go.timing["profile"]
    assert max(fly_through.timing["blends"]) > 0 and max(stop_and_go.timing["blends"]) == 0


def test_at_the_sample_times_the_motion_is_the_stored_samples(timed):
    samples = timed.trajectory["samples"]
    state = timed_motion(timed).at(samples.t)
    assert np.abs(state.positions - samples.positions).max() < 1e-9
    assert np.abs(state.s - samples.s).max() < 1e-12 and np.abs(state.s_dot - samples.s_dot).max() < 1e-12
    # the interval holding each sample: where s lies, and where the sample's loaded legs say it is
    motions = intervals(timed)
    inside = samples.s != np.round(samples.s)
    assert np.array_equal(state.interval[inside], np.floor(samples.s[inside]).astype(int))
    legs = samples.loaded.shape[1]
    loaded = np.array([[leg in motions[k].loaded for leg in range(legs)] for k in state.interval])
    assert np.array_equal(loaded[inside], samples.loaded[inside].astype(bool))


def test_between_samples_the_fly_through_law_is_the_stored_constant_path_acceleration(fly_through):
    """s(t) = s_i + s_dot_i (t - t_i) + s_ddot_i (t - t_i)^2 / 2 from sample i to the next
    (`planner.plan.timing.optimal`),
    here at a quarter and at three quarters of every step, on steps that stay inside one interval."""
    samples = fly_through.trajectory["samples"]
    same = np.floor(samples.s[:-1]) == np.floor(np.nextafter(samples.s[1:], -np.inf))
    i = np.flatnonzero(same)
    for u in (0.25, 0.75):
        dt = u * (samples.t[i + 1] - samples.t[i])
        s = samples.s[i] + samples.s_dot[i] * dt + 0.5 * samples.s_ddot[i] * dt ** 2
        assert np.abs(timed_motion(fly_through).at(samples.t[i] + dt).s - s).max() < 1e-9


def test_at_the_stored_knot_times_the_unblended_knots_are_reached(timed):
    """The durations of ``timing["intervals"]`` put the motion on every knot the path passes (blend 0)."""
    motions = intervals(timed)
    times = np.concatenate([[0.0], np.cumsum([iv["duration"] for iv in timed.timing["intervals"]])])
    corners = [k for k, b in enumerate(timed.timing["blends"]) if b == 0.0]
    knots = np.array([np.vstack([m.base[0], m.pads[0]]) for m in motions]
                     + [np.vstack([motions[-1].base[1], motions[-1].pads[1]])])
    state = timed_motion(timed).at(times[corners])
    assert np.abs(state.positions - knots[corners]).max() < 1e-6


def test_the_velocities_are_the_derivatives_of_the_positions(timed):
    motion = timed_motion(timed)
    t = np.random.default_rng(26).uniform(0.0, motion.duration, 4000)
    h = 1e-6
    numeric = (motion.at(t + h).positions - motion.at(t - h).positions) / (2 * h)
    velocities = motion.at(t).velocities
    # C1 in time, with jumps of acceleration (at samples and blend ends): a central difference is off by at most
    # h times the largest acceleration, below 1e-5 m/s for these limits (3 m/s^2 for a pad); 4e-9 measured
    assert np.abs(numeric - velocities).max() < 1e-7
    assert np.abs(velocities).max() > 0.1
