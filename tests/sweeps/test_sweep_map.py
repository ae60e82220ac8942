"""The sweep map (planner.sweeps.sweep_map): real PNGs from synthetic sweep tables with the columns of `climb sweep`."""

from types import SimpleNamespace

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from planner.base.errors import UsageError
from planner.inputs.scenario import load_scenario
from planner.plan.document import MARGINS
from tests.figure_checks import MIN_DPI, captured, png_dpi  # noqa: F401
from planner.sweeps import sweep_map
from planner.sweeps.sweep_map import (BOUNDARY, COST_DOTS, COST_MESH, FAILURE, NECESSARY, UNCONVERGED,
                                      NecessaryCondition, axis_columns, axis_label, build_sweep_figure, draw_sweep_map,
                                      sweep_necessary_condition, zigzag_necessary_condition)

MU, ANGLE = "terrain.mu", "terrain.segments[0][1]"


def sweep_table(points, metadata=None):
    """A table with the contract columns; ``points``: (axis values dict, status, cost, failure family)."""
    rows = []
    for index, (axes, status, cost, family) in enumerate(points):
        row = {"point": index, "point_id": f"p{index:03d}", **axes, "status": status, "cost": cost,
               "cost_robustness": None if cost is None else cost / 2, "cost_sliding": None, "cost_smoothness": None,
               **{f"margin_{name}": None for name in MARGINS}, "iterations": 30, "climb_time_s": None,
               "failure_family": family, "failure_phase": None if family is None else 1,
               "failure_knot": None if family is None else 0, "message": None, "plan_file": None, "wall_s": 1.5,
               "worker": "w0"}
        rows.append(row)
    table = pa.Table.from_pylist(rows)
    return table.replace_schema_metadata(metadata) if metadata else table


# 3 frictions x 2 angles: planned at high friction, failures of every kind at low friction
GRID = [({MU: 0.1, ANGLE: 10.0}, "infeasible", None, "certificate"),
        ({MU: 0.1, ANGLE: 30.0}, "not_solved", None, "strong_equilibrium"),
        ({MU: 0.4, ANGLE: 10.0}, "optimal", 0.25, None),
        ({MU: 0.4, ANGLE: 30.0}, "crashed", None, None),
        ({MU: 0.7, ANGLE: 10.0}, "feasible", 0.2, None),
        ({MU: 0.7, ANGLE: 30.0}, "optimal", 0.125, None)]


def artists(fig, gid):
    return [a for ax in fig.axes for a in ax.get_children() if a.get_gid() == gid]


def legend_texts(fig):
    return [t.get_text() for legend in fig.legends for t in legend.get_texts()]


def test_grid_map_is_a_real_png_with_costs_failures_and_boundary(tmp_path, captured):
    figures = captured(sweep_map)
    path = tmp_path / "results.parquet"
    pq.write_table(sweep_table(GRID, {"base": "scenarios/zigzag_30.toml"}), path)
    written = draw_sweep_map(path, tmp_path / "map.png")
    assert written == tmp_path / "map.png" and png_dpi(written) >= MIN_DPI
    (_, fig), = figures
    mesh, = artists(fig, COST_MESH)
    values = mesh.get_array()
    centres = mesh.get_coordinates()                    # (rows + 1, columns + 1, 2) cell corners
    middle = (centres[:-1, :-1] + centres[1:, 1:]) / 2
    for (i, j), value in np.ndenumerate(values.reshape(middle.shape[:2])):
        x, y = middle[i, j]
        cell = next(p for p in GRID if abs(p[0][MU] - x) < 0.01 and abs(p[0][ANGLE] - y) < 0.5)
        if cell[1] in ("optimal", "feasible"):
            assert value == pytest.approx(cell[2])
        else:
            assert np.ma.is_masked(values.reshape(middle.shape[:2])[i, j])
    assert values.count() == 3
    assert artists(fig, BOUNDARY)
    texts = legend_texts(fig)
    assert {"certified infeasible: certificate", "not solved: strong_equilibrium", "crashed"} <= set(texts)
    assert "feasibility boundary" in texts
    markers = {tuple(a.get_offsets()[0]): a.get_label() for a in artists(fig, FAILURE)}
    assert markers == {(0.1, 10.0): "certified infeasible: certificate", (0.1, 30.0): "not solved: strong_equilibrium",
                       (0.4, 30.0): "crashed"}
    assert len({a.get_paths()[0].vertices.tobytes() for a in artists(fig, FAILURE)}) == 3   # distinct shapes
    ax = fig.axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("friction mu", "slope angle [deg]")
    assert "zigzag_30" in ax.get_title() and "3 of 6 points planned" in ax.get_title()
    assert [a.get_ylabel() for a in fig.axes[1:]] == ["plan cost (lower is better)"]   # the colour bar


def test_one_axis_gives_cost_against_it(tmp_path, captured):
    figures = captured(sweep_map)
    points = [({MU: mu}, status, cost, family) for mu, status, cost, family in
              [(0.1, "infeasible", None, "certificate"), (0.3, "optimal", 0.3, None), (0.5, "optimal", 0.2, None)]]
    assert png_dpi(draw_sweep_map(sweep_table(points), tmp_path / "line.png")) >= MIN_DPI
    (_, fig), = figures
    line, = [l for l in fig.axes[0].get_lines() if l.get_label() == "plan cost (planned points)"]
    assert list(line.get_xdata()) == [0.1, 0.3, 0.5]
    assert np.isnan(line.get_ydata()[0]) and list(line.get_ydata()[1:]) == [0.3, 0.2]
    assert artists(fig, BOUNDARY) and artists(fig, FAILURE)
    assert "certified infeasible: certificate" in legend_texts(fig)


def test_random_samples_are_dots(tmp_path, captured):
    figures = captured(sweep_map)
    rng = np.random.default_rng(3)
    points = []
    for mu, angle in zip(rng.uniform(0.05, 0.8, 30), rng.uniform(10, 40, 30)):
        ok = mu > 0.3
        points.append(({MU: float(mu), ANGLE: float(angle)}, "optimal" if ok else "timeout",
                       float(mu + angle / 100) if ok else None, None))
    draw_sweep_map(sweep_table(points), tmp_path / "dots.png", x=ANGLE, y=MU)
    (_, fig), = figures
    dots, = artists(fig, COST_DOTS)
    planned = [(p[0][ANGLE], p[0][MU], p[2]) for p in points if p[2] is not None]
    assert np.allclose(dots.get_offsets(), [(a, m) for a, m, _ in planned])
    assert np.allclose(dots.get_array(), [c for _, _, c in planned])
    assert artists(fig, BOUNDARY) and "timed out" in legend_texts(fig)
    assert {"planned (colour: cost)", "feasibility boundary"} <= set(legend_texts(fig))   # the drawn line is named
    assert fig.axes[0].get_xlabel() == "slope angle [deg]"


def test_a_missing_axis_is_a_clear_error(tmp_path):
    axes = r"its axes are: terrain.mu, terrain.segments\[0\]\[1\]"
    with pytest.raises(UsageError, match=r"y axis 'robot.pad_radius': the sweep table has no such .*" + axes):
        draw_sweep_map(sweep_table(GRID), tmp_path / "x.png", y="robot.pad_radius")
    assert not (tmp_path / "x.png").exists()
    with pytest.raises(UsageError, match="no axis column"):
        build_sweep_figure(sweep_table(GRID).drop_columns([MU, ANGLE]))
    with pytest.raises(UsageError, match="no rows"):
        build_sweep_figure(sweep_table(GRID).slice(0, 0))


def test_necessary_condition_is_hatched_where_it_fails(captured, tmp_path):
    figures = captured(sweep_map)
    condition = NecessaryCondition((MU, ANGLE), lambda point: point[MU] > 0.3, "fails here")
    draw_sweep_map(sweep_table(GRID), tmp_path / "n.png", necessary=condition)
    (_, fig), = figures
    region, = artists(fig, NECESSARY)
    (x0, _), (x1, _) = np.min(region.get_paths()[0].vertices, 0), np.max(region.get_paths()[0].vertices, 0)
    assert x1 == pytest.approx(0.3, abs=0.01) and x0 < 0.1
    assert "fails here" in legend_texts(fig)
    with pytest.raises(UsageError, match="necessary condition reads"):
        build_sweep_figure(sweep_table(GRID), x=MU, y=ANGLE,
                           necessary=NecessaryCondition(("robot.pad_radius", ANGLE), lambda p: True, "x"))


def test_zigzag_necessary_condition_of_the_default_scenario():
    condition = zigzag_necessary_condition(load_scenario("scenarios/zigzag_30.toml"))
    assert set(condition.keys) == {MU, ANGLE}
    assert not condition.holds({MU: 0.01, ANGLE: 30.0}) and condition.holds({MU: 0.05, ANGLE: 30.0})
    assert zigzag_necessary_condition(load_scenario("scenarios/stairs.toml")) is None   # a peak, not a valley


def test_axis_labels_in_plain_words():
    assert axis_label("terrain.mu") == "friction mu"
    assert axis_label("terrain.segments[3][0]") == "segment 3 length [m]"
    assert axis_label("robot.reach[1]") == "robot.reach[1]"


def test_an_unconverged_plan_is_marked_and_does_not_set_the_colour_scale(captured, tmp_path):
    figures = captured(sweep_map)
    points = [(axes, status, 2.0 if status == "feasible" else cost, family) for axes, status, cost, family in GRID]
    draw_sweep_map(sweep_table(points), tmp_path / "u.png")
    (_, fig), = figures
    mesh, = artists(fig, COST_MESH)
    assert (mesh.norm.vmin, mesh.norm.vmax) == (0.125, 0.25)       # the converged plans' range
    assert 2.0 in mesh.get_array().compressed()                    # the cell keeps its cost, above the scale
    marker, = artists(fig, UNCONVERGED)
    assert [tuple(p) for p in marker.get_offsets()] == [(0.7, 10.0)]
    assert any("not converged" in text for text in legend_texts(fig))


def test_a_wide_positive_axis_is_logarithmic_with_cells_halfway_in_log(captured, tmp_path):
    figures = captured(sweep_map)
    points = [({MU: mu, ANGLE: angle}, "optimal", mu + angle, None) for mu in (0.01, 0.1, 1.0) for angle in (10.0, 20.0)]
    draw_sweep_map(sweep_table(points), tmp_path / "log.png")
    (_, fig), = figures
    ax = fig.axes[0]
    assert (ax.get_xscale(), ax.get_yscale()) == ("log", "linear")
    assert [t.get_text() for t in ax.get_xticklabels()] == ["0.01", "0.1", "1"]
    mesh, = artists(fig, COST_MESH)
    x_edges = mesh.get_coordinates()[0, :, 0]
    assert np.allclose(x_edges, [10 ** -2.5, 10 ** -1.5, 10 ** -0.5, 10 ** 0.5])   # halfway in log, ends mirrored
    assert not artists(fig, BOUNDARY) and "not planned" not in legend_texts(fig)


def test_axes_are_the_columns_between_point_id_and_status(tmp_path, captured):
    figures = captured(sweep_map)
    table = sweep_table(GRID).append_column("build_time_s", pa.array([0.5] * len(GRID)))
    assert axis_columns(table) == [MU, ANGLE]
    reordered = table.select([name for name in table.column_names if name not in (MU, ANGLE)] + [ANGLE, MU])
    assert axis_columns(reordered) == [ANGLE, MU]          # no contract order: every numeric non-result column
    path = tmp_path / "results.parquet"
    pq.write_table(table, path)
    (tmp_path / "sweep.json").write_text('{"base": "/somewhere/scenarios/zigzag_30.toml", "axes": []}')
    draw_sweep_map(path, tmp_path / "map.png")
    (_, fig), = figures
    assert fig.axes[0].get_title().startswith("climbability map of zigzag_30:")


def test_the_condition_is_drawn_only_for_mu_against_a_mirrored_angle():
    base = load_scenario("scenarios/zigzag_30.toml")

    def axis(key, *also):
        return SimpleNamespace(key=key, also=[SimpleNamespace(key=k, factor=f, offset=0.0) for k, f in also])

    mirrored = [axis(MU), axis(ANGLE, ("terrain.segments[1][1]", -1.0))]
    condition = sweep_necessary_condition(base, mirrored, ANGLE, MU)
    assert condition is not None and not condition.holds({MU: 0.01, ANGLE: 30.0})
    assert sweep_necessary_condition(base, mirrored, None, None) is not None        # the map's default axes
    assert sweep_necessary_condition(base, [axis(MU), axis(ANGLE)], MU, ANGLE) is None          # not mirrored
    same_sign = [axis(MU), axis(ANGLE, ("terrain.segments[1][1]", 1.0))]
    assert sweep_necessary_condition(base, same_sign, MU, ANGLE) is None
    assert sweep_necessary_condition(base, mirrored + [axis("robot.pad_radius")], MU, "robot.pad_radius") is None
    assert zigzag_necessary_condition(load_scenario("scenarios/rough_slope.toml")) is None      # not a +-angle zigzag
