"""rerun recordings of plans, read back with rerun's own reader (`rerun.chunk.RrdReader`).

Checks the fixed entity tree (viz/entities.py), one `knot` entry per plan knot, logged COM positions,
base path and swing paths equal to the plan's, the live `ipopt_iter` timeline (one entry per Ipopt
iterate), the atomic write, and `climb replay` through its own `register`. The drawn physics is
checked by independent routes: force arrows against the weight and the cones, the robust polygon
against the equilibrium LP point by point, the sliding cone against the planner's sliding margin,
footprints against the swing's legs.
"""

import argparse
import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import rerun.chunk as rc
from matplotlib.path import Path as MplPath

from models import Wrench, WrenchBox
from models.equilibrium import equilibrium_multipliers
from models.sliding import robust_sliding_margin
from planner.commands import replay
from planner.inputs.scenario import load_scenario
from planner.nlp.solve import solve
from planner.plan.reader import NO_TILT, scenario_from_dict
from planner.verify.stored import stored_knots
from tests.planning import assert_drawn_robust_region, scenario_path, solved
from viz import entities as E
from viz import recording, regions
from viz.live import LiveRecorder, add_viewer_arguments

SPATIAL = (E.TERRAIN, E.BASE, E.BASE_PATH, E.LEGS, E.PADS, E.COM, E.COM_PATH, E.SWING_PATH, E.CONES, E.FORCES,
           E.ROBUST, E.STRIP, E.STABLE, E.SLIDING_CONE)
STATIC = (E.WORLD, E.TERRAIN, E.SUMMARY, E.LEGEND)


def read_chunks(path):
    """``{entity path without the leading '/': [chunk, ...]}`` of a .rrd file."""
    reader = rc.RrdReader(str(path))
    assert len(reader.recordings()) == 1
    chunks = {}
    for chunk in reader.stream():
        chunks.setdefault(str(chunk.entity_path).lstrip("/"), []).append(chunk)
    return chunks


def outline(strips):
    """The polygon of a region drawn as the parts of its outline off the box's sides (their vertices in order)."""
    return np.concatenate([np.array(strip, dtype=float) for strip in strips])


def blueprint(path):
    """``{entity path: {component: first value}}`` of the last blueprint of a .rrd file."""
    reader = rc.RrdReader(str(path))
    out = {}
    for chunk in reader.stream(store=reader.blueprints()[-1]):
        batch = chunk.to_record_batch()
        entry = out.setdefault(str(chunk.entity_path).lstrip("/"), {})
        entry.update({name: batch.column(name).to_pylist()[-1] for name in batch.schema.names if ":" in name})
    return out


def views(bp):
    """``{display name: {"class", "origin", "contents", "range", "legend"}}`` of a blueprint's views."""
    out = {}
    for path, entry in bp.items():
        if path.startswith("view/") and path.count("/") == 1:
            def part(kind, component):
                value = bp.get(f"{path}/{kind}", {}).get(component)
                return value[0] if value else None
            out[entry["ViewBlueprint:display_name"][0]] = {
                "class": entry["ViewBlueprint:class_identifier"][0], "origin": entry["ViewBlueprint:space_origin"][0],
                "contents": part("ViewContents", "ViewContents:query"), "range": part("ScalarAxis", "ScalarAxis:range"),
                "legend": part("PlotLegend", "PlotLegend:corner"),
                "bounds": part("VisualBounds2D", "VisualBounds2D:range")}
    return out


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
    series = (f"{E.MARGINS_EQUILIBRIUM}/robust_equilibrium", f"{E.MARGINS_GEOMETRY}/reach", f"{E.LAMBDAS}/leg0",
              E.KAPPA_G, f"{E.CURVATURE}/liftoff_curvature", f"{E.SLIDING}/rotation")
    for entity in SPATIAL + STATIC + (E.PHASE, *series):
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


def _distance_to_polyline(points, vertices):
    """(n,) each point's distance to the polyline through ``vertices``."""
    a, b = vertices[:-1], vertices[1:]
    d = b - a
    t = np.clip(np.einsum("nsk,sk->ns", points[:, None] - a, d) / np.maximum((d * d).sum(axis=1), 1e-300), 0, 1)
    return np.hypot(*np.moveaxis(points[:, None] - (a + t[..., None] * d), -1, 0)).min(axis=1)


def test_swing_path_at_the_knots_of_each_swing_cleared_elsewhere(plan, plan_rrd):
    """At every knot of a swing and at its touchdown: the swinging pad's path from its old foothold to its new
    one, the trajectory's samples between (the corners of the air knots blended), within a quarter of each
    corner of the knots' polyline, taken here from the plan's phases."""
    chunks = read_chunks(plan_rrd)
    logged = rows_by_time(chunks, E.SWING_PATH, E.KNOT_TIMELINE, "LineStrips2D:strips")
    assert set(timeline_values({"path": chunks[E.SWING_PATH]}, E.KNOT_TIMELINE)) == set(range(len(plan.knots)))
    expected, g = {}, 0
    for p, phase in enumerate(plan.phases):
        if phase.kind == "swing":
            touchdown = plan.phases[p + 1].knots[0]
            assert phase.knots[0].liftoff and touchdown.touchdown
            path = [k.pads[phase.swing_leg] for k in phase.knots] + [touchdown.pads[phase.swing_leg]]
            expected.update({g + j: path for j in range(len(phase.knots) + 1)})
        g += len(phase.knots)
    assert len(expected) == 2 * 6 and {g for g, strips in logged.items() if strips} == expected.keys()
    footholds = np.array([f["point"] for f in plan.footholds])
    for g, path in expected.items():
        assert len(logged[g]) == 1
        drawn, path = np.array(logged[g][0], dtype=float), np.array(path, dtype=float)
        np.testing.assert_allclose(drawn[[0, -1]], path[[0, -1]], atol=1e-6)    # float32 in rerun
        assert len(drawn) > 10 * len(path)                                     # sampled, not the knots
        corners = np.hypot(*(path[:-2] - 2 * path[1:-1] + path[2:]).T).max()
        assert _distance_to_polyline(drawn, path).max() <= corners / 4 + 1e-6
        assert np.min(np.hypot(*(footholds - path[0]).T)) < 1e-9 and np.min(np.hypot(*(footholds - path[-1]).T)) < 1e-9
    stance = [g for g, (p, _, knot) in enumerate(plan.knots) if plan.phases[p].kind == "stance" and not knot.touchdown]
    assert stance and all(not logged.get(g) for g in stance)


def test_base_path_so_far(plan, plan_rrd):
    logged = rows_by_time(read_chunks(plan_rrd), E.BASE_PATH, E.KNOT_TIMELINE, "LineStrips2D:strips")
    bases = np.array([k.base for _, _, k in plan.knots])
    assert sorted(logged) == list(range(len(bases)))
    for g in logged:
        np.testing.assert_allclose(np.array(logged[g][0], dtype=float), bases[:g + 1], atol=1e-6)


def cone_edges(strips):
    """The two edges of a drawn sliding cone, each as (foot, apex): a polyline foot, apex, foot when the apex is in
    the frame, else two straight pieces cut by its top, extended here to where they meet."""
    pieces = [np.array(strip, dtype=float) for strip in strips]
    if len(pieces) == 1 and len(pieces[0]) == 3:
        foot_l, apex, foot_r = pieces[0]
        return (foot_l, apex), (foot_r, apex)
    (a0, a1), (b0, b1) = sorted(((p[np.argmin(p[:, 1])], p[np.argmax(p[:, 1])]) for p in pieces), key=lambda e: e[0][0])
    da, db = a1 - a0, b1 - b0

    def cross(u, v):
        return u[0] * v[1] - u[1] * v[0]
    assert len(pieces) == 2 and cross(da, db) != 0
    t = cross(b0 - a0, db) / cross(da, db)
    apex = a0 + t * da
    assert t > 1                                            # they meet above the frame
    return (a0, apex), (b0, apex)


def test_sliding_cone_only_during_swings(plan, plan_rrd):
    chunks = read_chunks(plan_rrd)
    cones = rows_by_time(chunks, E.SLIDING_CONE, E.KNOT_TIMELINE, "LineStrips2D:strips")
    swing = {g for g, (p, _, knot) in enumerate(plan.knots) if plan.phases[p].kind == "swing" or knot.touchdown}
    assert {g for g, strips in cones.items() if strips} == swing
    edges = {g: cone_edges(strips) for g, strips in cones.items() if g in swing}
    assert set(timeline_values({"cone": chunks[E.SLIDING_CONE]}, E.KNOT_TIMELINE)) == set(range(len(plan.knots)))
    # the drawn cone is the quasi-static one (recomputed with models): it leaves the COM at least the horizontal
    # room the planner's CasADi constraint reports as the sliding margin, which tilts it by every inertial wrench
    # of the budget; with none, exactly that room
    scenario = scenario_from_dict(plan.scenario)
    knots = stored_knots(plan, scenario, [np.array(f["point"], dtype=float) for f in plan.footholds])
    liftoffs = {g: state.swing for g, (_, state) in enumerate(knots)}
    checked = 0
    for g, (p, _, knot) in enumerate(plan.knots):
        if knot.margins["bounded_sliding"] is not None:
            (lx, ly), (ax, ay) = edges[g][0]
            half = (ax - lx) * (ay - knot.com[1]) / (ay - ly)
            room = half - abs(knot.com[0] - ax)
            assert room >= knot.margins["bounded_sliding"] - 1e-4, g
            contacts, com0 = liftoffs[g]
            static, _ = robust_sliding_margin(contacts, com0, np.array(knot.com), scenario.stability.sliding_tolerance,
                                              NO_TILT)
            assert room == pytest.approx(static, abs=1e-4), g
            checked += 1
    assert checked


def test_logged_forces_hold_the_weight_inside_the_cones(plan, plan_rrd):
    """Independent of how the arrows are chosen: they sum to the weight, balance its torque about the COM
    (the nominal wrench, p = q = 0), and lie in the contacts' friction cones."""
    chunks = read_chunks(plan_rrd)
    origins = rows_by_time(chunks, E.FORCES, E.KNOT_TIMELINE, "Arrows2D:origins")
    vectors = rows_by_time(chunks, E.FORCES, E.KNOT_TIMELINE, "Arrows2D:vectors")
    robot = plan.scenario["robot"]
    weight = (robot["base_mass"] + robot["legs"] * robot["pad_mass"]) * plan.scenario["gravity"]
    for g, (_, _, knot) in enumerate(plan.knots):
        x = np.array(origins[g], dtype=float)
        f = np.array(vectors[g], dtype=float) * (weight / recording.FORCE_SCALE)
        np.testing.assert_allclose(x, [c.point for c in knot.contacts], atol=1e-6)
        np.testing.assert_allclose(f.sum(axis=0), [0.0, weight], atol=1e-3 * weight)
        arm = x - np.asarray(knot.com)
        assert abs(np.sum(arm[:, 0] * f[:, 1] - arm[:, 1] * f[:, 0])) < 1e-3 * weight
        for c, fi in zip(knot.contacts, f):
            n = np.asarray(c.normal)
            t = np.array([-n[1], n[0]])
            assert fi @ n > 0 and abs(fi @ t) <= c.mu * (fi @ n) + 1e-3 * weight


def test_footprints_are_labelled_with_the_legs_of_the_swing_stance(plan, plan_rrd):
    """Predicted footprints belong to the two legs the swing stands on, at touchdown too (three contacts)."""
    chunks = read_chunks(plan_rrd)
    logged = {}
    for entity in chunks:
        if entity.startswith(f"{E.SLIDING}/footprint/leg"):
            leg = int(entity.rsplit("leg", 1)[1])
            for g, value in rows_by_time(chunks, entity, E.KNOT_TIMELINE, "Scalars:scalars").items():
                logged.setdefault(g, {})[leg] = value[0]
    expected, swing_leg = {}, None
    for g, (p, _, knot) in enumerate(plan.knots):
        swing_leg = plan.phases[p].swing_leg if plan.phases[p].kind == "swing" else swing_leg
        if knot.predicted_sliding is not None:
            stance = [leg for leg in range(len(knot.pads)) if leg != swing_leg]
            expected[g] = dict(zip(stance, knot.predicted_sliding["footprint"]))
    assert any(plan.knots[g][2].touchdown for g in expected)
    assert logged.keys() == expected.keys()
    for g in expected:
        assert logged[g] == pytest.approx(expected[g], rel=1e-6), g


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
    objective = rows_by_time(chunks, E.SOLVE_OBJECTIVE, E.IPOPT_TIMELINE, "Scalars:scalars")
    assert objective[iterations[-1]][0] == pytest.approx(solution.objective, rel=1e-9, abs=1e-12)
    assert f"{E.ITERATE}/com" in chunks and f"{E.ITERATE}/pads" in chunks
    dual = rows_by_time(chunks, f"{E.SOLVE_INFEASIBILITY}/dual", E.IPOPT_TIMELINE, "Scalars:scalars")
    assert {k: v[0] for k, v in dual.items()} == pytest.approx({0: 0.0, 1: -3.0, 2: -9.0})
    assert timeline_values(chunks, E.KNOT_TIMELINE) == list(range(len(plan.knots)))
    assert [p.name for p in tmp_path.iterdir()] == ["live.rrd"]
    # the Ipopt tab says its plots are on ipopt_iter; objective and log infeasibilities on separate axes
    shown = views(blueprint(tmp_path / "live.rrd"))
    assert shown["Ipopt objective"]["origin"] == E.SOLVE_OBJECTIVE
    assert shown["Ipopt log10 infeasibility"]["origin"] == E.SOLVE_INFEASIBILITY
    assert shown["Ipopt: on the ipopt_iter timeline"]["origin"] == E.IPOPT_NOTE
    (note,) = chunks[E.IPOPT_NOTE]
    assert note.is_static and E.IPOPT_TIMELINE in column(note, "TextDocument:text")[0][0]
    assert not any(e.startswith(E.SOLVE_OBJECTIVE + "/") for e in chunks)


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


@pytest.mark.parametrize("p, q", [((-0.02, 0.08), (-0.01, 0.03)), ((0.0, 0.0), (0.0, 0.0)), ((0.02, 0.05), (0.0, 0.01))])
def test_nominal_forces_hold_the_weight_for_any_box(plan, p, q):
    """Asymmetric boxes, a degenerate one and one without (0, 0): the arrows hold the weight alone."""
    weight = 130.0
    knot = plan.knots[4][2]                                    # a liftoff: two contacts
    contacts = regions.contacts_of(knot)
    box = WrenchBox(p, q)

    def forces(f):
        return [tuple(weight * (f[2 * i] * np.asarray(c.edges[0]) + f[2 * i + 1] * np.asarray(c.edges[1])))
                for i, c in enumerate(contacts)]
    vertex_forces = [forces(equilibrium_multipliers(contacts, knot.com, w)) for w in box.vertices()]
    knot = dataclasses.replace(knot, forces=tuple(vertex_forces))
    f = regions.nominal_forces(knot, box, weight)
    np.testing.assert_allclose(f.sum(axis=0), [0.0, weight], atol=1e-6 * weight)
    arm = np.array([c.point for c in contacts]) - np.asarray(knot.com)
    assert abs(np.sum(arm[:, 0] * f[:, 1] - arm[:, 1] * f[:, 0])) < 1e-6 * weight
    assert equilibrium_multipliers(contacts, knot.com, Wrench()) is not None


def test_drawn_regions_hold_the_plan_com(plan, plan_rrd):
    """Every knot is robust (force margin > 0), so its COM lies inside the drawn robust polygon, itself inside
    the nominal strip; three-leg knots (lambda margin > 0) have the COM inside the stable strip, and the
    liftoff knots on the stable half-line."""
    chunks = read_chunks(plan_rrd)
    shapes = {name: rows_by_time(chunks, name, E.KNOT_TIMELINE, "LineStrips2D:strips")
              for name in (E.ROBUST, E.STRIP, E.STABLE)}
    for g, (_, _, knot) in enumerate(plan.knots):
        robust, strip, stable = (outline(shapes[name][g]) for name in (E.ROBUST, E.STRIP, E.STABLE))
        assert knot.margins["robust_equilibrium"] > 0
        assert MplPath(robust).contains_point(knot.com), g
        assert MplPath(strip).contains_points(robust[:-1], radius=1e-4).all(), g
        if knot.margins["three_leg_lambda"] is not None and knot.margins["three_leg_lambda"] > 0:
            assert len(knot.contacts) == 3 and MplPath(stable).contains_point(knot.com), g
        if knot.liftoff:
            assert len(stable) == 2 and np.allclose(stable[:, 0], knot.com[0], atol=1e-5), g
            assert stable[:, 1].min() < knot.com[1] < stable[:, 1].max(), g
    # the logged robust polygon is the robust region of the knot's own stance and the plan's box, by the LP
    view = recording.view_box(plan).box
    kinds = {"stance": 0, "liftoff": 4, "swing": 6, "touchdown": 9}
    assert plan.knots[4][2].liftoff and plan.knots[9][2].touchdown and not plan.knots[6][2].liftoff
    for g in kinds.values():
        assert_drawn_robust_region(outline(shapes[E.ROBUST][g]), plan.knots[g][2], plan.disturbance, view)


def test_uncaught_error_leaves_no_temporary_rrd(tmp_path):
    """A run that dies between opening the .rrd sink and committing it leaves neither file behind."""
    code = ("import sys; from viz import recording; "
            "sink = recording.AtomicRrd(recording.new_recording(), sys.argv[1]); "
            "assert list(sink.tmp.parent.iterdir()) == [sink.tmp]; raise SystemExit(7)")
    root = Path(__file__).resolve().parents[2]
    result = subprocess.run([sys.executable, "-c", code, str(tmp_path / "x.rrd")], cwd=root, capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 7, result.stderr
    assert list(tmp_path.iterdir()) == []
