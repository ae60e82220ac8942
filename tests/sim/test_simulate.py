"""The default plan executed in MuJoCo, and the same plan failing where physics says it must.

The default plan is planned at test time (tests/planning.py) and simulated once per module; every number the
tests compare with is computed here from independent models (the frictional-equilibrium LP of Or & Rimon, the
verifier's inertial budget, Newton's law) or from the scenario, never copied from today's plan.

* executed: every check of the verdict holds, the contact forces carry the weight and the planned inertia
  around every knot (at rest or flown through), every servo stays below its limit, and the body barely turns in the swings: friction
  holds the two-leg stance, so the frictionless rocking of Lemma 6.2 never starts;
* the static check agrees: the plan's locked body at every knot, held still in MuJoCo under gravity
  (tests/models/test_mujoco_strong_equilibrium.py's model), holds, and in the run the pads stick there;
* played three times faster (nine times the accelerations), the verifier finds the inertial wrench out of the
  box, and the simulated robot fails by a slip or a separation in such a phase, before any fall;
* with every friction coefficient scaled to half of what gravity alone needs at some knot (the LP region of
  that knot empty at rest, so no static forces can hold the robot there, with or without the box), the robot
  slips on the way into one of those knots, and nowhere before.
"""

import csv
import io
import json
import math

import numpy as np
import pytest

pytest.importorskip("mujoco")

from models import Contact, Wrench                                # noqa: E402
from models.equilibrium import equilibrium_multipliers           # noqa: E402
from models.sliding import theta_max_from_tolerance              # noqa: E402
from planner.plan.body import radius_of_gyration                      # noqa: E402
from planner.plan.reader import plan_from_dict                   # noqa: E402
from planner.sim import simulate_plan                            # noqa: E402
from planner.sim.verdict import SEPARATION_GAP                    # noqa: E402
from planner.verify.knots import verify_plan                           # noqa: E402
from tests.planning import played_faster, solved                       # noqa: E402
from tests.models.test_mujoco_strong_equilibrium import simulate as hold_still   # noqa: E402

GRAVITY_ONLY = Wrench.from_box_point(0.0, 0.0)


@pytest.fixture(scope="module")
def plan():
    return solved("zigzag_30")[1]


@pytest.fixture(scope="module")
def default(plan):
    return simulate_plan(plan)


def _knot_times(sim, plan):
    """[s] simulated time of every knot (plan order): the plan's interval durations summed (a knot after an
    interval that does not move is reached at the same instant as the one before it)."""
    durations = [interval["duration"] for interval in plan.timing["intervals"]]
    return np.concatenate([[0.0], np.cumsum(durations)]) / sim.speed


def _near(sim, t, half=0.05):
    """Records within ``half`` [s] of simulated time ``t``."""
    return np.flatnonzero(np.abs(sim.measures.time - t) <= half)


def test_the_default_plan_executes(default):
    assert default.verdict.executed, [f.describe() for f in default.verdict.failures]
    assert default.record.stopped is None
    assert default.measures.time[-1] == pytest.approx(default.reference.duration, abs=0.01)


def test_the_contact_forces_carry_the_weight_and_the_inertia_around_every_knot(default, plan):
    """Newton's law on the whole robot: around every knot (at rest or flown through), the terrain's forces on
    the soles, averaged over 40 ms (a period of the body's ringing on its servos), are M (g + a), a the planned
    COM acceleration averaged alike, to 2.5 % of the weight (measured: 2.0 % at worst, at the last flown knot,
    where the base decelerates into the final rest and lags its reference on the servos' compliance). Not at a
    touchdown: the arriving pad meets the ground a moment early (the base has sagged a fraction of a millimetre
    onto the other two), lands with a little speed, and the impact rings for some 20 ms."""
    robot, weight = default.scenario.robot, default.robot.weight
    masses = np.array([robot.base_mass] + [robot.pad_mass] * robot.legs) / robot.total_mass
    h = 1e-3

    def com(t):
        return np.einsum("j,njk->nk", masses, default.reference.bodies(t)[1])

    for (p, i, knot), t in zip(plan.knots, _knot_times(default, plan)):
        if knot.touchdown:
            continue
        rows = _near(default, t, 0.02)
        times = default.measures.time[rows]
        acceleration = ((com(times + h) - 2 * com(times) + com(times - h)) / h ** 2).mean(axis=0)
        expected = robot.total_mass * (acceleration + np.array([0.0, default.scenario.gravity]))
        total = default.record.contact[rows].sum(axis=1).mean(axis=0)
        assert np.abs(total - expected).max() < 0.025 * weight, (p, i, total, expected)


def test_no_servo_reaches_its_limit(default):
    peaks = np.abs(default.measures.force).max(axis=0).reshape(3, 3)         # per leg: hip, length, ankle
    assert (peaks[:, 0] < 0.8 * default.robot.hip.limit).all() and (peaks[:, 1] < 0.8 * default.robot.length.limit).all()


def test_friction_holds_the_two_leg_stances_so_the_body_barely_turns(default, plan):
    """The frictionless rocking of Lemma 6.2 (the plan's predicted excursion, up to the bound) needs a pad to
    slide; with mu = 0.5 the stance sticks and only the servos' compliance turns it: under a tenth of the bound.
    The bound itself, from the measured footprints at liftoff, is the one of the planned liftoff stance."""
    swings = [p for p, phase in enumerate(plan.phases) if phase.kind == "swing"]
    from planner.sim.report import swing_summaries

    summaries = swing_summaries(default)
    assert [s["phase"] for s in summaries] == swings
    for summary in summaries:
        liftoff = plan.phases[summary["phase"]].knots[0]
        contacts = [Contact(c.point, c.normal, c.mu, c.pad_curvature or math.inf) for c in liftoff.contacts]
        bound = theta_max_from_tolerance(contacts, liftoff.com, plan.scenario["stability"]["sliding_tolerance"])
        assert summary["rotation_bound"] == pytest.approx(bound, rel=0.01)
        assert summary["rotation"] < 0.1 * summary["rotation_bound"], summary


def test_the_static_check_of_every_knot_agrees_with_the_run(default, plan):
    """Where the two overlap, at the knots: the plan's locked body held still in MuJoCo under gravity alone (the
    strong-equilibrium test's model) holds, and in the run the pads stick there, whether the robot rests there
    (liftoff, touchdown, the ends) or flies through: no pad's slip changes by more than 0.2 mm within 50 ms of
    the knot, and none separates. At a touchdown the arriving pad is exempt from the slip check: it lands within
    that window and takes its load there (the servos ramp its planned force in from zero), so its footprint
    settles by a fraction of a millimetre (measured 0.21 mm)."""
    m, scenario = default.measures, default.scenario
    for (p, i, knot), t in zip(plan.knots, _knot_times(default, plan)):
        contacts = [Contact(c.point, c.normal, c.mu) for c in knot.contacts]
        rho = radius_of_gyration(knot.com, knot.base, knot.pads, scenario.robot)
        static = hold_still(contacts, knot.com, GRAVITY_ONLY, radius_of_gyration=rho)
        assert static.holds, (p, i, static)
        rows = _near(default, t)
        arriving = plan.phases[p - 1].swing_leg if knot.touchdown else None
        for c in knot.contacts:
            if c.leg == arriving:
                continue
            slip = m.slip[rows, c.leg]
            slip = slip[np.isfinite(slip)]
            assert slip.size == 0 or slip.max() - slip.min() < 2e-4, (p, i, c.leg)
            gap = m.gap[rows, c.leg]
            assert not (gap[np.isfinite(gap)] > SEPARATION_GAP).any(), (p, i, c.leg)


@pytest.fixture(scope="module")
def three_times(plan):
    return simulate_plan(plan, speed=3.0)


def test_three_times_faster_fails_by_slip_or_separation_and_the_verifier_agrees(three_times, plan):
    """Nine times the accelerations: the verifier finds the inertial wrench out of the box, and the robot fails by
    a pad sliding or lifting in a phase where it does, before any fall and before its base leaves the 2 cm
    tolerance."""
    fast = verify_plan(plan_from_dict(played_faster(plan.to_dict(), 1.0 / 3.0)))
    assert any(v.condition == "inertial_budget" for v in fast.violations)
    first = three_times.verdict.first
    assert first is not None, "three times faster, and it executes?"
    assert first.check in ("slip", "separation") and not first.fall, first.describe()
    assert first.phase in {v.phase for v in fast.violations if v.condition == "inertial_budget"}
    assert not any(f.check == "base_error" or f.fall for f in three_times.verdict.failures if f.time <= first.time)


def _critical_mu_scale(contacts, com):
    """The smallest friction scale at which the LP of Or & Rimon finds static forces holding ``com`` under
    gravity alone on ``contacts`` (bisection to 1e-6; 0 when frictionless contacts hold it)."""
    def holds(scale):
        scaled = [Contact(c.point, c.normal, c.mu * scale) for c in contacts]
        return equilibrium_multipliers(scaled, com, GRAVITY_ONLY) is not None

    if holds(0.0):
        return 0.0
    lo, hi = 0.0, 1.0
    assert holds(hi)
    while hi - lo > 1e-6:
        lo, hi = (lo, (lo + hi) / 2) if holds((lo + hi) / 2) else ((lo + hi) / 2, hi)
    return hi


@pytest.mark.slow
def test_friction_scaled_below_what_some_knot_needs_slips_into_that_knot(plan):
    """Every knot's (and touchdown instant's) critical friction scale under gravity alone; at half the largest the
    region of those knots is empty (the robust region a fortiori). The run must then fail by a slip on the way
    into one of them (from the knot before it to the knot after), and hold until then.

    Half, not just below: the largest need is a touchdown instant's, the two staying pads holding the COM alone,
    and that lasts only until the arriving pad takes load, in the simulation a moment early (its base has
    sagged onto the other two). Measured on the default plan: at 0.9 and 0.8 of that need the robot passes the
    touchdown and fails later by a pad lifting 1.1 mm; at 0.6 and below it slips into that touchdown."""
    knots = plan.knots
    critical = []
    for g, (p, i, knot) in enumerate(knots):
        stances = [knot.contacts]
        if knot.touchdown:
            swung = plan.phases[p - 1].swing_leg
            stances.append([c for c in knot.contacts if c.leg != swung])
        critical.append(max(_critical_mu_scale([Contact(c.point, c.normal, c.mu) for c in s], knot.com)
                            for s in stances))
    scale = 0.5 * max(critical)
    sim = simulate_plan(plan, mu_scale=scale)
    times = _knot_times(sim, plan)
    windows = [(times[max(g - 1, 0)], times[min(g + 1, len(times) - 1)])
               for g, c in enumerate(critical) if c > scale]
    first = sim.verdict.first
    assert first is not None and first.check == "slip", (scale, None if first is None else first.describe())
    assert any(lo <= first.time <= hi for lo, hi in windows), (first.time, windows)
    assert first.time >= windows[0][0]


@pytest.mark.slow
def test_climb_simulate_writes_the_same_run_as_json_csv_and_recording(default, plan, tmp_path, capsys):
    """The command line runs the same plan again: its JSON is the fixture's run exactly (same plan, same machine,
    same results), the CSV holds the measured series row by row, and the recording the simulated robot and its
    series on the plan's time timeline."""
    from planner import cli
    from planner.sim import report
    from tests.viz.test_recording import read_chunks
    from tests.viz.test_recording_timing import nanos, time_rows
    from viz import entities as E
    from planner.sim.recording import DRAW_EVERY

    path, csv_path, rrd = tmp_path / "plan.json", tmp_path / "sim.csv", tmp_path / "sim.rrd"
    plan.write(path)
    assert cli.main(["simulate", str(path), "--json", "--csv", str(csv_path), "--rrd", str(rrd)]) == 0
    out, err = capsys.readouterr()
    data = json.loads(out)
    assert data.pop("wall_time") > 0
    assert data == json.loads(json.dumps(report.to_dict(default, str(path))))
    assert f"simulated series written to {csv_path}" in err and f"rerun recording written to {rrd}" in err
    rows = list(csv.reader(io.StringIO(csv_path.read_text())))
    m = default.measures
    assert rows[0] == report.header(3) and len(rows) == 1 + default.verdict.evaluated
    column = rows[0].index("base_error [m]")
    assert [float(r[column]) for r in rows[1:]] == m.base_error.tolist()
    chunks = read_chunks(rrd)
    drawn = time_rows(chunks, E.SIM_BASE, "Points2D:positions")
    assert [t for t, _ in drawn] == [nanos(t) for t in m.time[::DRAW_EVERY]]
    assert np.abs(np.array([p[0] for _, p in drawn]) - m.sim_base[::DRAW_EVERY]).max() < 1e-5
    slips = time_rows(chunks, f"{E.SIM_PLOTS}/slip/leg2", "Scalars:scalars")
    assert len(slips) == len(m.time) and np.nanmax(np.abs([v[0] for _, v in slips]) - np.abs(m.slip[:, 2])) < 1e-12
    assert any(E.KNOT_TIMELINE in chunk.timeline_names for chunk in chunks[E.BASE])     # the plan is there too


@pytest.mark.slow
def test_climb_simulate_names_the_failure_and_exits_1(plan, three_times, tmp_path, capsys):
    from planner import cli

    path = tmp_path / "plan.json"
    plan.write(path)
    assert cli.main(["simulate", str(path), "--speed", "3"]) == 1
    head = capsys.readouterr().out.splitlines()[0]
    first = three_times.verdict.first                        # the same run: same plan, same machine
    assert "FAILED in MuJoCo (speed x3" in head and f"phase {first.phase} (" in head and "t = " in head, head
    assert head.endswith(first.describe()), head
