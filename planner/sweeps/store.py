"""The rows of a sweep as Parquet files under its output directory OUTDIR, safe to interrupt at any moment.

    OUTDIR/sweep.toml        a copy of the sweep file
    OUTDIR/sweep.json        what --resume checks: the axis keys and a hash of the base scenario's data
    OUTDIR/parts/<id>.parquet    one row per finished point, named by its point id, written as it finishes
    OUTDIR/results.parquet   the whole table, sorted by point, written when the sweep ends (also on Ctrl-C)
    OUTDIR/plans/<id>.plan.json  the plans kept ([sweep] keep_plans)

Every file is written to a temporary name beside it and renamed, so a killed sweep leaves complete files
and perhaps a temporary one (a dot-name ending in .tmp), which `read_table` ignores. `--resume` reads the
stored rows and plans only the points without one. It refuses an OUTDIR whose rows were made with other
axis keys or another base scenario (their rows would not be this sweep's); changing the axis values, the
number of samples or [sweep] is fine, since a point's id depends only on what it sets.
"""

import json
import os
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from planner.base.atomic import temporary_beside, write_atomically
from planner.base.errors import OutputError
from planner.sweeps.point import COLUMNS

SCHEMA = "climb.sweep/1"
PARTS, RESULTS, META, SPEC_COPY = "parts", "results.parquet", "sweep.json", "sweep.toml"
_TYPES = {"float": pa.float64(), "int": pa.int64(), "str": pa.string()}


def table_schema(axis_keys):
    """The Arrow schema of a sweep table: point, point_id, one float column per axis, then `point.COLUMNS`."""
    fields = [pa.field("point", pa.int64(), nullable=False), pa.field("point_id", pa.string(), nullable=False)]
    fields += [pa.field(key, pa.float64()) for key in axis_keys]
    fields += [pa.field(name, _TYPES[kind]) for name, kind in COLUMNS]
    return pa.schema(fields)


def _write_table_atomically(table, path):
    """Write the Parquet ``table`` to ``path`` through a temporary file beside it (a dot name: `_part_files`
    skips it) and `os.replace`."""
    temporary = temporary_beside(path)
    try:
        pq.write_table(table, temporary)
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


class SweepStore:
    """The output directory of one sweep (module docstring)."""

    def __init__(self, directory, axis_keys):
        self.directory, self.axis_keys = Path(directory), tuple(axis_keys)
        self.schema = table_schema(self.axis_keys)

    @property
    def parts(self):
        return self.directory / PARTS

    def holds_results(self):
        return (self.directory / META).exists() or any(self._part_files())

    @staticmethod
    def _meta(spec):
        return {"schema": SCHEMA, "axes": list(spec.axis_keys), "base": str(spec.base_path),
                "base_fingerprint": spec.base_fingerprint()}

    def check(self, spec, resume):
        """`OutputError` (exit 2) unless the directory can take this sweep's rows: without ``resume`` it holds no
        results, with it only rows of this sweep. Reads, writes nothing."""
        if self.holds_results():
            if not resume:
                raise OutputError(f"-o {self.directory}: holds the results of a sweep already; add --resume to plan "
                                  f"only its missing points, or choose another directory")
            self._check_resumable(self._meta(spec))

    def open(self, spec):
        """Create the directory and write the copy of the sweep file and sweep.json (after `check`)."""
        self.parts.mkdir(parents=True, exist_ok=True)
        write_atomically(self.directory / SPEC_COPY, Path(spec.path).read_bytes())
        write_atomically(self.directory / META, json.dumps(self._meta(spec), indent=2) + "\n")

    def _check_resumable(self, meta):
        try:
            stored = json.loads((self.directory / META).read_text())
        except (OSError, ValueError):
            stored = {}
        for key, what in (("axes", "other axis keys"), ("base_fingerprint", "another base scenario")):
            if stored.get(key) != meta[key]:
                raise OutputError(f"-o {self.directory}: --resume: its rows are of a sweep with {what} "
                                  f"(stored: {stored.get(key)!r}, this sweep: {meta[key]!r}); resume only the same "
                                  f"sweep, or choose another directory")

    def write_row(self, row):
        """Store one finished point's row: parts/<point_id>.parquet, atomically."""
        _write_table_atomically(pa.Table.from_pylist([row], schema=self.schema), self.parts / f"{row['point_id']}.parquet")

    def _part_files(self):
        if not self.parts.is_dir():
            return []
        return sorted(p for p in self.parts.iterdir() if p.suffix == ".parquet" and not p.name.startswith("."))

    def stored_ids(self):
        """The point ids that have a row."""
        return {path.stem for path in self._part_files()}

    def read_table(self, points=None):
        """Every stored row as one Arrow table sorted by point (temporary files ignored); with ``points`` (the
        sweep's `Point` list), only their rows, each numbered by its position in this sweep."""
        tables = [pq.read_table(path, schema=self.schema) for path in self._part_files()]
        table = pa.concat_tables(tables) if tables else self.schema.empty_table()
        if points is not None:
            index = {point.point_id: point.index for point in points}
            rows = [{**row, "point": index[row["point_id"]]} for row in table.to_pylist() if row["point_id"] in index]
            table = pa.Table.from_pylist(rows, schema=self.schema)
        return table.sort_by("point")

    def consolidate(self, points=None):
        """Write results.parquet (the table of `read_table`) atomically; its path."""
        path = self.directory / RESULTS
        _write_table_atomically(self.read_table(points), path)
        return path


def result_rows(directory):
    """The number of rows of the consolidated table (results.parquet), read from its footer."""
    return pq.read_metadata(Path(directory) / RESULTS).num_rows


def read_results(directory):
    """The consolidated table of a sweep directory (results.parquet) as an Arrow table."""
    return pq.read_table(Path(directory) / RESULTS)
