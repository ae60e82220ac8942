"""Terrain from data: a measured profile (a CSV file of x, y and optionally mu) simplified to the terrain polyline.

``[terrain] profile = "file.csv"`` with ``tolerance`` [m] makes the scenario's terrain the Douglas-Peucker
simplification of the file's points (`models.profile`): every measured point lies within ``tolerance`` of the
polyline, and the largest such distance is reported as the simplification error. A simplified segment's
friction is the least friction of the measured pieces it replaces (`models.profile.segment_friction`).

The profile, with its raw points, is part of the scenario and so of every plan file; a plan reader recomputes
the simplification from the raw points (`TerrainProfile` does so on construction) and refuses a plan whose
terrain does not match it.
"""

import csv
import math
from dataclasses import dataclass, field

from models.errors import ModelInputError
from models.profile import douglas_peucker, segment_friction, simplification_error

from planner.base.errors import ScenarioError
from planner.base.textfile import read_user_text

COLUMNS = ("x", "y", "mu")         # x, y required; mu optional
MAX_PROFILE_POINTS = 20_000        # a 2 cm scan of 400 m; keeps the error check (points x segments) to seconds
EXPECTED = "a CSV file with a header row naming the columns x, y and optionally mu"


@dataclass(frozen=True)
class TerrainProfile:
    """A measured profile and its simplification; ``kept`` and ``error`` are computed on construction."""

    path: str          # the CSV file as the scenario names it (relative to the scenario file's directory)
    tolerance: float   # [m] > 0, Douglas-Peucker: every raw point within this of the simplified polyline
    points: tuple      # [m] ((x, y), ...) the measured points, x strictly increasing, at least 2
    mu: tuple | None   # [-] friction per measured point (>= 0), or None: the scenario's one terrain.mu
    kept: tuple = field(init=False)    # indices of the points that are the terrain's vertices
    error: float = field(init=False)   # [m] largest distance of a measured point to the simplified polyline

    def __post_init__(self):
        if not (math.isfinite(self.tolerance) and self.tolerance > 0):
            raise ScenarioError(f"tolerance must be a number > 0 m, got {self.tolerance:g}")
        if not 2 <= len(self.points) <= MAX_PROFILE_POINTS:
            raise ScenarioError(f"needs 2 to {MAX_PROFILE_POINTS} points, got {len(self.points)}")
        for i in range(1, len(self.points)):
            if not self.points[i][0] > self.points[i - 1][0]:
                raise ScenarioError(f"point {i}: x must increase strictly (the terrain is walked left to right), "
                                    f"got {self.points[i][0]:g} after {self.points[i - 1][0]:g}")
        if self.mu is not None and (len(self.mu) != len(self.points)
                                    or not all(math.isfinite(m) and m >= 0 for m in self.mu)):
            raise ScenarioError(f"mu must be one finite number >= 0 per point ({len(self.points)})")
        try:
            kept = douglas_peucker(self.points, self.tolerance)
            error = simplification_error(self.points, kept)
        except ModelInputError as failure:
            raise ScenarioError(str(failure)) from None
        object.__setattr__(self, "kept", kept)
        object.__setattr__(self, "error", error)

    @property
    def vertices(self):
        """[m] the simplified polyline: the kept points."""
        return tuple(self.points[k] for k in self.kept)

    def segment_mu(self):
        """[-] friction per simplified segment, or None when the profile has no mu column."""
        return None if self.mu is None else segment_friction(self.mu, self.kept)


def read_profile(path):
    """``(points, mu or None)`` of the profile CSV file at ``path``; any problem is a `ScenarioError`
    naming the file and the line (1-based line of the file)."""
    text = read_user_text(path, ScenarioError, EXPECTED)
    rows = csv.reader(text.splitlines())
    header = None
    points, mu = [], []
    for row in rows:
        cells = [cell.strip() for cell in row]
        if not any(cells) or cells[0].startswith("#"):
            continue                      # blank lines and comments
        line = rows.line_num
        if header is None:
            header = _header(path, line, cells)
            continue
        if len(cells) != len(header):
            raise ScenarioError(f"{path}: line {line}: has {len(cells)} values, the header names {len(header)} "
                                f"columns ({', '.join(header)})")
        values = dict(zip(header, (_number(path, line, name, cell) for name, cell in zip(header, cells))))
        if points and not values["x"] > points[-1][0]:
            raise ScenarioError(f"{path}: line {line}: x = {values['x']:g} does not increase from "
                                f"{points[-1][0]:g}; x must increase strictly (the terrain is walked left to right)")
        if "mu" in values:
            if values["mu"] < 0:
                raise ScenarioError(f"{path}: line {line}: mu must be >= 0, got {values['mu']:g}")
            mu.append(values["mu"])
        points.append((values["x"], values["y"]))
        if len(points) > MAX_PROFILE_POINTS:
            raise ScenarioError(f"{path}: line {line}: more than {MAX_PROFILE_POINTS} points; at most "
                                f"{MAX_PROFILE_POINTS} are allowed (resample the profile)")
    if header is None:
        raise ScenarioError(f"{path}: has no header row, expected {EXPECTED}")
    if len(points) < 2:
        raise ScenarioError(f"{path}: has {len(points)} data row(s); at least 2 are needed")
    return tuple(points), (tuple(mu) if "mu" in header else None)


def _header(path, line, cells):
    for name in cells:
        if name not in COLUMNS:
            hint = " (the first row must be a header)" if _is_number(name) else ""
            raise ScenarioError(f"{path}: line {line}: unknown column {name!r}{hint}; "
                                f"allowed columns: x, y and optionally mu")
        if cells.count(name) > 1:
            raise ScenarioError(f"{path}: line {line}: column {name!r} appears twice")
    for name in ("x", "y"):
        if name not in cells:
            raise ScenarioError(f"{path}: line {line}: the header has no column {name!r}; expected {EXPECTED}")
    return cells


def _is_number(text):
    try:
        float(text)
    except ValueError:
        return False
    return True


def _number(path, line, name, cell):
    try:
        value = float(cell)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise ScenarioError(f"{path}: line {line}: column {name} must be a finite number, got {cell!r}")
    return value


def profile_summary(terrain):
    """One line on the simplification of ``terrain`` (a `planner.inputs.scenario.TerrainSpec`), or None without a
    profile."""
    profile = terrain.profile
    if profile is None:
        return None
    return (f"terrain: {len(profile.points)} profile points ({profile.path}) simplified to "
            f"{len(profile.kept) - 1} segments at tolerance {1000 * profile.tolerance:g} mm, "
            f"largest error {1000 * profile.error:.1f} mm")
