"""The Parquet store of a sweep (planner.sweeps.store): a part file per row, atomic writes, resume checks."""

from pathlib import Path

import pyarrow.parquet as pq
import pytest

from planner.base.errors import OutputError
from planner.sweeps.point import COLUMNS, empty_row
from planner.sweeps.spec import load_sweep
from planner.sweeps.store import SweepStore, read_results

from tests.sweeps.test_sweeps_spec import MU_ANGLE, sweep_file


@pytest.fixture
def spec(tmp_path):
    return load_sweep(sweep_file(tmp_path, MU_ANGLE))


def _row(point, spec, **values):
    return {**empty_row(point, spec.axis_keys, worker="w"), "status": "optimal", **values}


def test_each_row_is_one_part_file_and_the_table_is_sorted_by_point(tmp_path, spec):
    store = SweepStore(tmp_path / "out", spec.axis_keys)
    store.open(spec)
    points = spec.points()
    for point in reversed(points[:3]):
        store.write_row(_row(point, spec, cost=float(point.index), iterations=point.index))
    assert sorted(p.name for p in store.parts.iterdir()) == sorted(f"{p.point_id}.parquet" for p in points[:3])
    table = store.read_table()
    assert table.column("point").to_pylist() == [0, 1, 2]
    assert table.column("cost").to_pylist() == [0.0, 1.0, 2.0]
    assert table.column_names == ["point", "point_id", *spec.axis_keys, *(name for name, _ in COLUMNS)]
    assert table.column("terrain.mu").to_pylist() == [0.5, 0.5, 0.5]
    assert table.column("margin_reach").null_count == 3      # typed nulls: float64 columns


def test_stray_temporary_files_are_ignored(tmp_path, spec):
    """What a sweep killed while writing leaves: a half-written temporary file beside complete parts."""
    store = SweepStore(tmp_path / "out", spec.axis_keys)
    store.open(spec)
    point = spec.points()[0]
    store.write_row(_row(point, spec))
    (store.parts / ".0123456789abcdef.parquet.tmp").write_bytes(b"PAR1 half a file")
    assert store.read_table().num_rows == 1 and store.stored_ids() == {point.point_id}
    path = store.consolidate()
    assert path.name == "results.parquet" and read_results(tmp_path / "out").num_rows == 1
    assert not list((tmp_path / "out").glob(".*.tmp"))        # the consolidated table went through a rename


def test_the_consolidated_table_holds_the_sweep_s_points_numbered_as_in_it(tmp_path, spec):
    store = SweepStore(tmp_path / "out", spec.axis_keys)
    store.open(spec)
    points = spec.points()
    store.write_row({**_row(points[4], spec), "point": 99})   # a row numbered by an earlier expansion
    table = pq.read_table(store.consolidate(points))
    assert table.column("point").to_pylist() == [4]


def test_an_outdir_with_results_needs_resume(tmp_path, spec):
    store = SweepStore(tmp_path / "out", spec.axis_keys)
    store.open(spec)
    assert (tmp_path / "out" / "sweep.toml").read_text() == spec.path.read_text()
    with pytest.raises(OutputError, match="holds the results of a sweep already; add --resume"):
        SweepStore(tmp_path / "out", spec.axis_keys).check(spec, resume=False)
    SweepStore(tmp_path / "out", spec.axis_keys).check(spec, resume=True)


def test_resume_refuses_another_base_scenario_or_other_axes(tmp_path, spec):
    SweepStore(tmp_path / "out", spec.axis_keys).open(spec)
    base = tmp_path / "heavier.toml"
    base.write_text(Path(spec.base_path).read_text().replace("base_mass = 10.0", "base_mass = 11.0"))
    other_base = load_sweep(sweep_file(tmp_path, MU_ANGLE.replace(str(spec.base_path), str(base)), "b.toml"))
    with pytest.raises(OutputError, match="another base scenario"):
        SweepStore(tmp_path / "out", other_base.axis_keys).check(other_base, resume=True)
    other_axes = load_sweep(sweep_file(tmp_path, MU_ANGLE.replace('"terrain.mu"', '"robot.base_mass"')
                                       .replace("[0.5, 0.3]", "[10.0, 11.0]"), "c.toml"))
    with pytest.raises(OutputError, match="other axis keys"):
        SweepStore(tmp_path / "out", other_axes.axis_keys).check(other_axes, resume=True)
