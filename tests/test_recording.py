"""rerun recordings of plans, read back with rerun's own reader (`rerun.chunk.RrdReader`).

Checks the fixed entity tree (viz/entities.py), one `knot` entry per plan knot, logged COM positions
equal to the plan's, the live `ipopt_iter` timeline (one entry per Ipopt iterate), the atomic write,
and `climb replay` through its own `register`.
"""

import argparse

import numpy as np
import pytest
import rerun.chunk as rc

from planner.commands import replay
from planner.scenario import load_scenario
from planner.solve import solve
from tests.planning import scenario_path, solved
from viz import entities as E
from viz import recording
from viz.live import LiveRecorder, add_viewer_arguments

SPATIAL = (E.TERRAIN, E.BASE, E.LEGS, E.PADS, E.COM, E.COM_PATH, E.CONES, E.FORCES, E.ROBUST, E.STRIP, E.STABLE,
           E.SLIDING_CONE)
STATIC = (E.WORLD, E.TERRAIN, E.SUMMARY, E.COST)


def read_chunks(path):
    """``{entity path without the leading '/': [chunk, ...]}`` of a .rrd file."""
    reader = rc.RrdReader(str(path))
    assert len(reader.recordings()) == 1
    chunks = {}
    for chunk in reader.stream():
        chunks.setdefault(str(chunk.entity_path).lstrip("/"), []).append(chunk)
    return chunks


def column(chunk, name):
    return chunk.to_record_batch().column(name).to_pylist()


def timeline_values(chunks, timeline):
    return sorted({v for group in chunks.values() for c in group if timeline in c.timeline_names
                   for v in column(c, timeline)})


def rows_by_time(chunks, entity, timeline, component):
    """``{time: value}`` of one component of ``entity`` on ``timeline``."""
    out = {}
    for chunk in chunks[entity]:
        if timeline in chunk.timeline_names and component in chunk.to_record_batch().schema.names:
            out.update(zip(column(chunk, timeline), column(chunk, component)))
    return out


@pytest.fixture(scope="module")
def plan():
    return solved("zigzag_30")[1]


@pytest.fixture(scope="module")
def plan_rrd(plan, tmp_path_factory):
    return recording.write_rrd(plan, tmp_path_factory.mktemp("rrd") / "plan.rrd")


def test_entity_tree_and_static_parts(plan_rrd):
    chunks = read_chunks(plan_rrd)
    for entity in SPATIAL + STATIC + (E.PHASE, f"{E.MARGINS}/force", f"{E.LAMBDAS}/leg0", E.KAPPA_G,
                                      f"{E.SLIDING}/rotation"):
        assert entity in chunks, entity
    for entity in STATIC:
        assert all(c.is_static for c in chunks[entity]), entity
    assert all(not c.is_static for c in chunks[E.COM])


def test_knot_timeline_has_one_entry_per_plan_knot(plan, plan_rrd):
    chunks = read_chunks(plan_rrd)
    n = len(plan.knots)
    assert timeline_values(chunks, E.KNOT_TIMELINE) == list(range(n))
    assert sorted(rows_by_time(chunks, E.PHASE, E.KNOT_TIMELINE, "TextDocument:text")) == list(range(n))


def test_logged_com_equals_the_plan(plan, plan_rrd):
    com = rows_by_time(read_chunks(plan_rrd), E.COM, E.KNOT_TIMELINE, "Points2D:positions")
    logged = np.array([com[k][0] for k in range(len(plan.knots))])
    np.testing.assert_allclose(logged, [k.com for _, _, k in plan.knots], atol=1e-6)   # float32 in rerun


def test_sliding_cone_only_during_swings(plan, plan_rrd):
    chunks = read_chunks(plan_rrd)
    cones = rows_by_time(chunks, E.SLIDING_CONE, E.KNOT_TIMELINE, "LineStrips2D:strips")
    swing = {g for g, (p, _, knot) in enumerate(plan.knots) if plan.phases[p].kind == "swing" or knot.touchdown}
    assert {g for g, strips in cones.items() if strips} == swing
    assert set(timeline_values({"cone": chunks[E.SLIDING_CONE]}, E.KNOT_TIMELINE)) == set(range(len(plan.knots)))


def test_rrd_is_written_atomically(plan, tmp_path, monkeypatch):
    target = tmp_path / "plan.rrd"

    def broken(*args, **kwargs):
        raise RuntimeError("interrupted")
    monkeypatch.setattr(recording, "log_plan", broken)
    with pytest.raises(RuntimeError):
        recording.write_rrd(plan, target)
    assert list(tmp_path.iterdir()) == []


def test_live_recording_has_every_iterate_then_the_plan(plan, tmp_path):
    scenario = load_scenario(scenario_path("zigzag_30"))
    recorder = LiveRecorder(scenario, rrd=tmp_path / "live.rrd")
    solution = solve(scenario, listener=recorder.listener())
    recorder.finish(plan, ipopt_history={"inf_du": [1.0, 1e-3, 1e-9]})
    chunks = read_chunks(tmp_path / "live.rrd")
    iterations = timeline_values(chunks, E.IPOPT_TIMELINE)
    assert iterations == list(range(recorder.iterates)) and recorder.iterates >= solution.iterations
    objective = rows_by_time(chunks, f"{E.SOLVE}/objective", E.IPOPT_TIMELINE, "Scalars:scalars")
    assert objective[iterations[-1]][0] == pytest.approx(solution.objective, rel=1e-9, abs=1e-12)
    assert f"{E.ITERATE}/com" in chunks and f"{E.ITERATE}/pads" in chunks
    dual = rows_by_time(chunks, f"{E.SOLVE}/log10_dual_infeasibility", E.IPOPT_TIMELINE, "Scalars:scalars")
    assert {k: v[0] for k, v in dual.items()} == pytest.approx({0: 0.0, 1: -3.0, 2: -9.0})
    assert timeline_values(chunks, E.KNOT_TIMELINE) == list(range(len(plan.knots)))
    assert [p.name for p in tmp_path.iterdir()] == ["live.rrd"]


def test_replay_command_writes_rrd_and_figure(plan, tmp_path, capsys):
    plan_file = tmp_path / "plan.json"
    plan.write(plan_file)
    parser = argparse.ArgumentParser()
    replay.register(parser.add_subparsers())
    args = parser.parse_args(["replay", str(plan_file), "--rrd", str(tmp_path / "r.rrd"),
                              "--figure", str(tmp_path / "r.png")])
    assert args.run(args) == 0
    assert (tmp_path / "r.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert timeline_values(read_chunks(tmp_path / "r.rrd"), E.KNOT_TIMELINE) == list(range(len(plan.knots)))


def test_viewer_options_are_exclusive():
    parser = argparse.ArgumentParser()
    add_viewer_arguments(parser)
    with pytest.raises(SystemExit):
        parser.parse_args(["--rrd", "x.rrd", "--serve"])
    args = parser.parse_args(["--figure", "p.png"])
    assert (args.rrd, args.spawn, args.serve, args.figure) == (None, False, False, "p.png")
