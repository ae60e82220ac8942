"""The `time` timeline of timed plans in rerun recordings, read back with rerun's own reader (`rerun.chunk`).

A real .rrd of the default plan: the robot (base, legs, pads, COM) has one row per trajectory sample on
`time`, at the samples' instants, ending at the timing's total; the knots sit on `time` at the instants
where the samples are at the knots; the inertial p(t), q(t) series are the samples' and lie inside the
disturbance box drawn with them; a box with an external part adds the inertial budget's lines; an untimed
plan writes no `time` data at all.
"""

import dataclasses

import numpy as np
import pyarrow as pa
import pytest

from tests.planning import solved
from tests.viz.test_recording import read_chunks, rows_by_time
from viz import entities as E
from viz import recording

ROBOT = (E.BASE, E.LEGS, E.PADS, E.COM)


def time_rows(chunks, entity, component):
    """``[(ns, value)]`` of one component of ``entity`` on `time`, in time order. Times as int64 nanoseconds,
    rerun's unit (pyarrow turns durations into `datetime.timedelta`, which has only microseconds)."""
    rows = []
    for chunk in chunks.get(entity, ()):
        batch = chunk.to_record_batch()
        if E.TIME_TIMELINE in chunk.timeline_names and component in batch.schema.names:
            times = batch.column(E.TIME_TIMELINE).cast(pa.int64()).to_pylist()
            rows += zip(times, batch.column(component).to_pylist())
    return sorted(rows, key=lambda row: row[0])


def nanos(seconds):
    return round(seconds * 1e9)


@pytest.fixture(scope="module")
def plan():
    plan = solved("zigzag_30")[1]
    assert plan.trajectory is not None and plan.timing["total"] > 0
    return plan


@pytest.fixture(scope="module")
def chunks(plan, tmp_path_factory):
    return read_chunks(recording.write_rrd(plan, tmp_path_factory.mktemp("rrd") / "timed.rrd"))


def test_robot_has_one_row_per_sample_on_time(plan, chunks):
    samples = plan.trajectory["samples"]
    assert len(samples) > 1000
    component = {E.BASE: "Boxes2D:centers", E.LEGS: "LineStrips2D:strips", E.PADS: "Points2D:positions",
                 E.COM: "Points2D:positions"}
    for entity in ROBOT:
        rows = time_rows(chunks, entity, component[entity])
        assert [t for t, _ in rows] == [nanos(t) for t in samples.t], entity
    last = time_rows(chunks, E.COM, "Points2D:positions")[-1][0]
    assert last * 1e-9 == pytest.approx(plan.timing["total"], abs=1e-9)
    for entity, key, positions in ((E.BASE, "base", "Boxes2D:centers"), (E.COM, "com", "Points2D:positions")):
        logged = np.array([v[0] for _, v in time_rows(chunks, entity, positions)], dtype=float)
        np.testing.assert_allclose(logged, getattr(samples, key), atol=1e-6)              # float32 in rerun
    pads = np.array([v for _, v in time_rows(chunks, E.PADS, "Points2D:positions")], dtype=float)
    np.testing.assert_allclose(pads, samples.pads, atol=1e-6)
    legs = np.array([v for _, v in time_rows(chunks, E.LEGS, "LineStrips2D:strips")], dtype=float)  # base -> pad
    np.testing.assert_allclose(legs[:, :, 0], np.repeat(samples.base[:, None], 3, axis=1), atol=1e-6)
    np.testing.assert_allclose(legs[:, :, 1], pads, atol=1e-6)


def test_swinging_legs_are_drawn_apart_from_the_loaded_ones(plan, chunks):
    """A leg whose pad is off its foothold has one line colour per leg, different from that leg's loaded one; its
    pad keeps its one colour, darker than the loaded line (a readable label, which says "swinging")."""
    samples = plan.trajectory["samples"]
    pads = [v for _, v in time_rows(chunks, E.PADS, "Points2D:colors")]
    labels = [v for _, v in time_rows(chunks, E.PADS, "Points2D:labels")]
    lines = [v for _, v in time_rows(chunks, E.LEGS, "LineStrips2D:colors")]
    by_state, pad_colors = {}, {}
    for mask, line_row, pad_row, text in zip(samples.loaded, lines, pads, labels):
        for leg, (line, pad, label) in enumerate(zip(line_row, pad_row, text)):
            loaded = bool(mask[leg])
            by_state.setdefault((leg, loaded), set()).add(line)
            pad_colors.setdefault(leg, set()).add(pad)
            assert label.endswith("(swinging)") != loaded
    swung = {phase.swing_leg for phase in plan.phases if phase.kind == "swing"}
    assert swung and {leg for leg, loaded in by_state if not loaded} == swung
    assert all(len(c) == 1 for c in by_state.values()) and all(len(c) == 1 for c in pad_colors.values())
    for leg in swung:
        assert by_state[leg, True] != by_state[leg, False]
        ((pad,), (line,)) = pad_colors[leg], by_state[leg, True]
        assert sum(pad.to_bytes(4, "big")[:3]) < sum(line.to_bytes(4, "big")[:3])
    assert len({c for colors in pad_colors.values() for c in colors}) == len(pad_colors)   # legs told apart


def test_knots_sit_on_time_where_the_samples_reach_them(plan, chunks):
    """Every per-knot entity but the robot is on `time` at its knot's instant, the cumulative interval
    durations; the COM sample at that instant is the knot's COM."""
    phase = time_rows(chunks, E.PHASE, "TextDocument:text")
    assert len(phase) == len(plan.knots)
    expected = np.concatenate([[0.0], np.cumsum([i["duration"] for i in plan.timing["intervals"]])])
    np.testing.assert_allclose([t * 1e-9 for t, _ in phase], expected, atol=1e-9)
    by_knot = rows_by_time(chunks, E.PHASE, E.KNOT_TIMELINE, "TextDocument:text")
    assert [text for _, text in phase] == [by_knot[g] for g in range(len(plan.knots))]
    com = dict(time_rows(chunks, E.COM, "Points2D:positions"))
    blends = plan.timing["blends"]
    for g, ((t, _), (_, _, knot)) in enumerate(zip(phase, plan.knots)):
        if blends[g] == 0:        # a blended knot's corner is cut: the robot passes near it, not through it
            np.testing.assert_allclose(com[t][0], knot.com, atol=1e-6)
    assert any(b == 0 for b in blends[1:-1]) and any(b > 0 for b in blends)
    for entity in ROBOT:          # the robot's knot rows stay on `knot` only
        knot_rows = [c for c in chunks[entity] if E.KNOT_TIMELINE in c.timeline_names]
        assert knot_rows and all(E.TIME_TIMELINE not in c.timeline_names for c in knot_rows)


def test_inertial_series_are_the_samples_inside_the_box(plan, chunks):
    samples = plan.trajectory["samples"]
    ends = [0, nanos(plan.timing["total"])]
    for column, (axis, path) in enumerate((("p", E.INERTIAL_P), ("q", E.INERTIAL_Q))):
        rows = time_rows(chunks, f"{path}/{E.INERTIAL_VALUE}", "Scalars:scalars")
        assert [t for t, _ in rows] == [nanos(t) for t in samples.t]
        values = np.array([v[0] for _, v in rows])
        np.testing.assert_allclose(values, samples.inertial[:, column], rtol=0, atol=1e-15)
        assert np.ptp(values) > 0
        lo, hi = plan.disturbance[axis]
        assert lo <= values.min() and values.max() <= hi, axis
        for child, bound in zip(E.INERTIAL_BOX, (lo, hi)):
            line = time_rows(chunks, f"{path}/{child}", "Scalars:scalars")
            assert [t for t, _ in line] == ends and [v[0] for _, v in line] == [bound, bound]
        assert plan.scenario["external"][axis] != [0.0, 0.0]          # the default keeps a reserve
        assert all(f"{path}/{child}" in chunks for child in E.INERTIAL_BUDGET)


def test_external_part_adds_the_inertial_budget(plan, tmp_path):
    """The budget is the box minus the external part: lo - external lo, hi - external hi."""
    external = {"p": [-0.01, 0.02], "q": [0.0, 0.005]}
    scenario = {**plan.scenario, "external": external}
    chunks = read_chunks(recording.write_rrd(dataclasses.replace(plan, scenario=scenario), tmp_path / "ext.rrd"))
    for axis, path in (("p", E.INERTIAL_P), ("q", E.INERTIAL_Q)):
        (lo, hi), (e_lo, e_hi) = plan.disturbance[axis], external[axis]
        for child, bound in zip(E.INERTIAL_BUDGET + E.INERTIAL_BOX, (lo - e_lo, hi - e_hi, lo, hi)):
            assert [v[0] for _, v in time_rows(chunks, f"{path}/{child}", "Scalars:scalars")] == [bound, bound]


def test_untimed_plan_writes_no_time_timeline(plan, tmp_path):
    untimed = dataclasses.replace(plan, trajectory=None, timing=None)
    chunks = read_chunks(recording.write_rrd(untimed, tmp_path / "untimed.rrd"))
    assert all(E.TIME_TIMELINE not in c.timeline_names for group in chunks.values() for c in group)
    assert not any(entity.startswith(E.INERTIAL) for entity in chunks)
    assert sorted(rows_by_time(chunks, E.COM, E.KNOT_TIMELINE, "Points2D:positions")) == list(range(len(plan.knots)))
