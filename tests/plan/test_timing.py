"""Timed plans (`models.inertial`, `planner.plan.timing`, `planner.verify.timing`, `climb export`).

The inertial wrench is checked against Newton-Euler written about the origin (not the COM), the
acceleration interval and the durations against dense evaluations of the raw wrench along the real
motion, and the verifier against a plan played twice as fast.
"""

import csv
import dataclasses
import json
import math
import re

import numpy as np
import pytest

from models.inertial import acceleration_interval, homogeneous_coordinates
from planner import cli
from planner.inputs.scenario import TimingOptions
from planner.plan.motion import intervals
from planner.plan.reader import read_plan, scenario_from_dict
from planner.plan.timing import profile, time_plan
from planner.plan.timing.durations import displacement, masses_of
from tests.legacy_plans import as_old_file, quasi_static
from tests.sample_columns import sample_columns
from tests.planning import played_faster, scenario_path, solved

G = 9.81


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def _newton_euler_about_origin(masses, positions, accelerations, gravity, external=(0.0, 0.0)):
    """(p, q) the independent way: the contacts supply ``sum m_j (a_j - g)`` and its moment about the origin
    (minus the external wrench); the static box model has them supply ``lam (-p M g, M g)`` and the moment
    ``lam (-(c x (p M g, -M g)) - q M g)``; solve the three equations for (lam, p, q)."""
    m, r, a = (np.asarray(v, dtype=float) for v in (masses, positions, accelerations))
    total = m.sum()
    com = m @ r / total
    p_e, q_e = external
    weight = np.array([0.0, -gravity])
    force = (m[:, None] * (a - weight)).sum(axis=0) - np.array([p_e * total * gravity, 0.0])
    torque = sum(mj * _cross(rj, aj - weight) for mj, rj, aj in zip(m, r, a))
    torque -= _cross(com, [p_e * total * gravity, 0.0]) + q_e * total * gravity
    lam = force[1] / (total * gravity)
    p = -force[0] / (lam * total * gravity)
    q = -(torque + lam * _cross(com, [p * total * gravity, -total * gravity])) / (lam * total * gravity)
    return p, q


def test_the_inertial_coordinates_are_newton_euler_about_any_point():
    rng = np.random.default_rng(7)
    for _ in range(50):
        masses = rng.uniform(0.5, 20.0, 4)
        positions, accelerations = rng.normal(size=(4, 2)), rng.normal(scale=2.0, size=(4, 2))
        external = tuple(rng.uniform(-0.1, 0.1, 2))
        expected = _newton_euler_about_origin(masses, positions, accelerations, G, external)
        assert homogeneous_coordinates(masses, positions, accelerations, G, external) == pytest.approx(expected,
                                                                                                        abs=1e-12)
    # the vertical acceleration rescales both coordinates: not linearised
    p, _ = homogeneous_coordinates([1.0], [[0.0, 0.0]], [[1.0, 0.5 * G]], G)
    assert p == pytest.approx(-1.0 / (1.5 * G))
    with pytest.raises(ValueError, match="downwards"):
        homogeneous_coordinates([1.0], [[0.0, 0.0]], [[0.0, -G]], G)


def _wrench_along(interval, masses, u, s, gravity, external=(0.0, 0.0)):
    start, delta = displacement(interval)
    return homogeneous_coordinates(masses, start + s * delta, u * delta, gravity, external)


@pytest.fixture(scope="module")
def default():
    solution, plan = solved("zigzag_30")
    return solution.scenario, plan


@pytest.fixture(scope="module")
def box_only(default):
    """The default plan timed stop-and-go by the box alone (no external part, no limits): every interval's
    duration is then the shortest its minimum-jerk profile allows under the box."""
    scenario, plan = default
    free = dataclasses.replace(scenario, external=dataclasses.replace(scenario.external, p=(0.0, 0.0), q=(0.0, 0.0)),
                               timing=TimingOptions(profile="stop-and-go", rate=scenario.timing.rate))
    timing, trajectory = time_plan(plan, free)
    return free, dataclasses.replace(plan, scenario=free.to_dict(), timing=timing, trajectory=trajectory)


def test_the_acceleration_interval_is_exact_on_every_interval_of_the_default_plan(default):
    """At the interval's ends the raw wrench touches the box; 0.1 % beyond, it leaves it, wherever on the line."""
    scenario, plan = default
    masses, box = masses_of(scenario.robot), scenario.disturbance
    for interval in intervals(plan):
        start, delta = displacement(interval)
        if not np.abs(delta).any():
            continue
        com, dcom = masses @ start / masses.sum(), masses @ delta / masses.sum()
        arms = start - com
        eta = float(masses @ (arms[:, 0] * delta[:, 1] - arms[:, 1] * delta[:, 0])) / masses.sum()
        allowed = acceleration_interval(dcom, eta, box.p, box.q, [(0.0, 0.0)], G)
        for s in (0.0, 0.37, 1.0):
            for u, inside in ((allowed.upper, True), (allowed.lower, True),
                              (1.001 * allowed.upper, False), (1.001 * allowed.lower, False)):
                p, q = _wrench_along(interval, masses, u, s, G)
                slack = min(p - box.p[0], box.p[1] - p, q - box.q[0], box.q[1] - q)
                assert (slack >= -1e-12) == inside and (not inside or slack < 1e-9), (interval.start, s, u)


def test_each_duration_is_the_shortest_the_box_allows_for_the_profile(box_only):
    """Dense evaluation of the raw wrench along the real motion: the stop-and-go durations keep it inside the box,
    0.5 % shorter ones do not (the interval limited by the budget), and halving every one leaves it by far."""
    scenario, plan = box_only
    masses, box = masses_of(scenario.robot), scenario.disturbance
    taus = np.linspace(0.0, 1.0, 4001)

    def worst(interval, duration):
        start, delta = displacement(interval)
        s, u = profile.position(taus), profile.acceleration(taus) / duration ** 2
        p, q = homogeneous_coordinates(masses, start + s[:, None, None] * delta, u[:, None, None] * delta, G)
        return np.min([p - box.p[0], box.p[1] - p, q - box.q[0], box.q[1] - q])

    timed = [(i, t["duration"]) for i, t in zip(intervals(plan), plan.timing["intervals"]) if t["duration"] > 0]
    assert len(timed) == len(plan.timing["intervals"]) and all(
        t["limited_by"].startswith("inertial budget") for t in plan.timing["intervals"])
    for interval, duration in timed:
        assert worst(interval, duration) >= -1e-12
        assert worst(interval, 0.995 * duration) < 0
        assert worst(interval, 0.5 * duration) < -0.5 * (box.p[1] - box.p[0])
    assert plan.timing["total"] == pytest.approx(sum(d for _, d in timed))
    assert plan.timing["total"] == pytest.approx(sum(ph["duration"] for ph in plan.timing["phases"]))


def test_the_default_plan_states_its_climb_time(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert cli.main(["plan", str(scenario_path("zigzag_30")), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    data = json.loads(out.read_text())
    total = data["timing"]["total"]
    assert 10.0 < total < 40.0 and f"climb time {total:.4g} s" in printed
    samples = sample_columns(data)
    assert samples["t"][0] == 0.0 and samples["t"][-1] == pytest.approx(total)
    steps = np.diff(samples["t"])
    assert steps.min() > 0 and steps.max() <= 1.0 / data["trajectory"]["rate"] + 1e-12
    assert data["phases"][-1]["knots"][-1]["base"] == pytest.approx(samples["base"][-1])


@pytest.fixture(scope="module")
def stop_and_go(default):
    """The default plan timed stop-and-go under the default scenario's budget and limits."""
    scenario, plan = default
    stop = dataclasses.replace(scenario, timing=dataclasses.replace(scenario.timing, profile="stop-and-go"))
    timing, trajectory = time_plan(plan, stop)
    return stop, dataclasses.replace(plan, scenario=stop.to_dict(), timing=timing, trajectory=trajectory)


@pytest.mark.parametrize("timed", ["default", "stop_and_go"])
def test_a_plan_played_twice_as_fast_is_rejected_naming_phase_time_and_wrench(timed, request, tmp_path, capsys):
    """Fly-through (the default) and stop-and-go."""
    _, plan = request.getfixturevalue(timed)
    good = tmp_path / "plan.json"
    plan.write(good)
    assert cli.main(["verify", str(good)]) == 0
    assert f"timing: {plan.timing['total']:.4g} s, " in capsys.readouterr().out
    fast = tmp_path / "fast.json"
    fast.write_text(json.dumps(played_faster(json.loads(good.read_text()), 0.5)))
    assert cli.main(["verify", str(fast)]) == 1
    lines = [line for line in capsys.readouterr().out.splitlines() if "inertial_budget" in line]
    assert len(lines) == len(plan.phases)                       # every phase moves too fast
    for line in lines:
        assert line.strip().startswith("phase ") and "t = " in line and "(p, q) = (" in line
        assert "outside the box p [-0.05, 0.05], q [-0.02, 0.02]" in line or "outside the inertial budget" in line
    slower = tmp_path / "slow.json"                             # slower than the minimum is still safe
    slower.write_text(json.dumps(played_faster(json.loads(good.read_text()), 1.5)))
    assert cli.main(["verify", str(slower)]) == 1               # but the stored inertial values no longer match
    assert "stored inertial" in capsys.readouterr().out


def _with(tmp_path, name, **tables):
    """Scenario ``name`` with ``tables`` = {table: {key: TOML value}} set (replaced where the file has the key)."""
    text = scenario_path(name).read_text()
    for table, entries in tables.items():
        header = re.search(rf"^\[{table}\][^\n]*\n", text, re.M)
        if header is None:
            text, header = text + f"\n[{table}]\n", None
            header = re.search(rf"^\[{table}\][^\n]*\n", text, re.M)
        head, body = text[:header.end()], text[header.end():]
        end = re.search(r"^\[", body, re.M)
        own, rest = (body, "") if end is None else (body[:end.start()], body[end.start():])
        for key, value in entries.items():
            own = re.sub(rf"^{key} = [^\n]*\n", "", own, flags=re.M)
        text = head + "".join(f"{k} = {v}\n" for k, v in entries.items()) + own + rest
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def test_an_external_part_and_speed_limits_lengthen_the_climb(default, tmp_path):
    scenario, plan = default
    from planner.inputs.scenario import load_scenario
    limited = load_scenario(_with(tmp_path, "zigzag_30", disturbance={"external_p": "[-0.025, 0.025]"},
                                  timing={"max_base_speed": 0.15, "max_pad_acceleration": 2.0}))
    timing, trajectory = time_plan(plan, limited)
    assert timing["total"] > 1.2 * plan.timing["total"]
    reasons = {t["limited_by"] for t in timing["intervals"]}
    assert "timing.max_base_speed" in reasons and any(r.startswith("inertial budget") for r in reasons)
    data = dataclasses.replace(plan, scenario=limited.to_dict(), timing=timing, trajectory=trajectory).to_dict()
    path = tmp_path / "limited.json"
    path.write_text(json.dumps(data))
    assert cli.main(["verify", str(path)]) == 0
    fast = tmp_path / "limited_fast.json"
    fast.write_text(json.dumps(played_faster(data, 0.8)))
    assert cli.main(["verify", str(fast)]) == 1                 # 0.8: over the speed limit, 1/0.64 the budget


@pytest.mark.parametrize("tables, key", [
    ({"disturbance": {"external_p": "[-0.1, 0.0]"}}, "disturbance.external_p"),
    ({"timing": {"rate": 0}}, "timing.rate"),
    ({"timing": {"rate": 5000}}, "timing.rate"),
    ({"timing": {"max_base_speed": -1}}, "timing.max_base_speed"),
    ({"timing": {"max_speed": 1}}, "timing.max_speed"),
])
def test_bad_timing_keys_exit_2_naming_the_key(tmp_path, capsys, tables, key):
    path = _with(tmp_path, "zigzag_30", **tables)
    assert cli.main(["plan", str(path), "-o", str(tmp_path / "p.json")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(path) in err and key in err and not (tmp_path / "p.json").exists()


def test_export_writes_one_row_per_sample_with_units(default, tmp_path, capsys):
    _, plan = default
    path, table = tmp_path / "plan.json", tmp_path / "plan.csv"
    plan.write(path)
    assert cli.main(["export", str(path), "--csv", str(table)]) == 0
    rows = list(csv.reader(table.open()))
    header, body = rows[0], rows[1:]
    assert header[:6] == ["t [s]", "phase", "base_x [m]", "base_y [m]", "com_x [m]", "com_y [m]"]
    assert header[12:26] == ["loaded0", "loaded1", "loaded2", "inertial_p [-]", "inertial_q [m]", "s [-]",
                             "s_dot [1/s]", "s_ddot [1/s^2]", "base_vx [m/s]", "base_vy [m/s]", "pad0_vx [m/s]",
                             "pad0_vy [m/s]", "pad1_vx [m/s]", "pad1_vy [m/s]"]
    table = np.array([[float(v) for v in row] for row in body])
    t = table[:, 0]
    # the velocities against central differences of the positions (rows are at least 100 per second)
    for name in ("base", "pad0", "pad1", "pad2"):
        for axis in "xy":
            x, v = table[:, header.index(f"{name}_{axis} [m]")], table[:, header.index(f"{name}_v{axis} [m/s]")]
            central = (x[2:] - x[:-2]) / (t[2:] - t[:-2])
            scale = max(1.0, np.abs(v).max())
            accel = 3.0 * 3.0                      # [m/s^2] the limits, with room: the error of a central step
            assert np.abs(central - v[1:-1]).max() <= accel * np.diff(t).max() + 1e-9 * scale, (name, axis)
    samples = plan.trajectory["samples"]
    assert len(body) == len(samples)
    for i in range(0, len(samples), 97):
        values = dict(zip(header, body[i]))
        assert float(values["t [s]"]) == samples.t[i] and float(values["pad1_y [m]"]) == samples.pads[i, 1, 1]
        assert [int(values[f"loaded{leg}"]) for leg in range(3)] == samples.loaded[i].astype(int).tolist()
    swinging = [int(r[header.index("loaded0")]) for r in body]
    assert 0 in swinging and 1 in swinging                       # leg 0 swings in phase 1


def test_an_old_plan_is_read_and_verified_but_has_nothing_to_export(default, tmp_path, capsys):
    scenario, plan = default
    data = as_old_file(quasi_static(plan, scenario).to_dict(), "climb.plan/1")
    path = tmp_path / "old.json"
    path.write_text(json.dumps(data))
    old = read_plan(path)
    assert old.timing is None and old.trajectory is None and scenario_from_dict(old.scenario).timing.rate == 100
    assert cli.main(["verify", str(path)]) == 0
    assert "timing: none to check (a climb.plan/1 plan without timing)" in capsys.readouterr().out
    assert cli.main(["export", str(path), "--csv", str(tmp_path / "old.csv")]) == 2
    err = capsys.readouterr().err
    assert "has no trajectory" in err and "climb.plan/1" in err and not (tmp_path / "old.csv").exists()


def test_a_box_without_room_leaves_the_plan_untimed(default):
    scenario, plan = default
    no_room = dataclasses.replace(scenario, external=scenario.disturbance)
    timing, trajectory = time_plan(plan, no_room)
    assert trajectory is None and timing["total"] is None
    assert "leave no motion" in timing["untimed"] and "disturbance.external_" in timing["untimed"]
    assert math.isinf(timing["intervals"][0]["duration"])
