"""Piecewise-linear terrain with per-segment friction (both papers, Sec. II / VI-C).

The body lives on the left of the polyline walked from its first vertex to its
last, so for terrain laid out left to right every segment normal points up out
of the ground, as DESIGN.md requires.
"""

import math

import numpy as np

from .contact import Contact
from .errors import ModelInputError
from .geometry import finite_scalar, finite_vector


def _sequence(value, name):
    """``value`` as a list, or raise naming ``name`` (a string is not a sequence of numbers here)."""
    if isinstance(value, (str, bytes)):
        raise ModelInputError(f"{name} must be a sequence of numbers, got {value!r}")
    try:
        return list(value)
    except TypeError:
        raise ModelInputError(f"{name} must be a sequence, got {type(value).__name__}: {value!r}") from None


class Terrain:
    """A polyline of straight segments, each with its own friction coefficient.

    Parameters
    ----------
    vertices : sequence of (x, y)   # [m] at least two, consecutive ones distinct
    mu : float or sequence of float # friction per segment (one value for all, or one per segment)
    """

    def __init__(self, vertices, mu):
        points = [finite_vector(v, f"Terrain.vertices[{i}]") for i, v in enumerate(_sequence(vertices, "Terrain.vertices"))]
        if len(points) < 2:
            raise ModelInputError(f"Terrain.vertices needs at least 2 points, got {len(points)}")
        self._vertices = np.array(points, dtype=float)
        self._vertices.flags.writeable = False
        deltas = np.diff(self._vertices, axis=0)
        lengths = np.hypot(deltas[:, 0], deltas[:, 1])
        for i, length in enumerate(lengths):
            if length < 1e-9:
                raise ModelInputError(
                    f"Terrain segment {i} has zero length (vertices {i} and {i + 1} coincide)")
        self._lengths = lengths
        self._directions = deltas / lengths[:, None]
        self._normals = np.column_stack([-self._directions[:, 1], self._directions[:, 0]])
        count = len(lengths)
        mus = [mu] * count if np.ndim(mu) == 0 and not isinstance(mu, (str, bytes)) else list(_sequence(mu, "Terrain.mu"))
        if len(mus) != count:
            raise ModelInputError(f"Terrain.mu needs 1 or {count} values (one per segment), got {len(mus)}")
        self._mu = tuple(finite_scalar(m, f"Terrain.mu[{i}]", minimum=0.0) for i, m in enumerate(mus))

    @classmethod
    def from_segments(cls, segments, mu, start=(0.0, 0.0)):
        """Build from ``(length [m], angle [rad] from +x, CCW)`` pairs laid end to end from ``start``."""
        x, y = finite_vector(start, "Terrain.start")
        vertices = [(x, y)]
        for i, segment in enumerate(_sequence(segments, "Terrain.segments")):
            length, angle = finite_vector(segment, f"Terrain.segments[{i}]")
            if length <= 0:
                raise ModelInputError(f"Terrain.segments[{i}] length must be > 0, got {length}")
            x, y = x + length * math.cos(angle), y + length * math.sin(angle)
            vertices.append((x, y))
        return cls(vertices, mu)

    @property
    def vertices(self):
        """(N+1, 2) read-only array of vertices [m]."""
        return self._vertices

    @property
    def segment_count(self):
        return len(self._lengths)

    def _segment(self, index):
        if not isinstance(index, (int, np.integer)) or not 0 <= index < self.segment_count:
            raise ModelInputError(
                f"segment index must be an integer in [0, {self.segment_count - 1}], got {index!r}")
        return int(index)

    def length(self, index):
        """[m] length of segment ``index``."""
        return float(self._lengths[self._segment(index)])

    def direction(self, index):
        """Unit direction of segment ``index`` (from its first to its second vertex)."""
        return tuple(self._directions[self._segment(index)])

    def normal(self, index):
        """Unit normal of segment ``index``, pointing out of the ground (left of the walk)."""
        return tuple(self._normals[self._segment(index)])

    def mu(self, index):
        """Friction coefficient of segment ``index``."""
        return self._mu[self._segment(index)]

    def angle(self, index):
        """[rad] slope angle of segment ``index`` from +x, counter-clockwise."""
        dx, dy = self.direction(index)
        return math.atan2(dy, dx)

    def point(self, index, s):
        """Point at arc parameter ``s`` [m] along segment ``index`` (0 at its first vertex)."""
        index = self._segment(index)
        s = finite_scalar(s, "s")
        if not -1e-12 <= s <= self._lengths[index] + 1e-12:
            raise ModelInputError(
                f"s must lie on segment {index}, in [0, {self._lengths[index]:.6g}] m, got {s}")
        return tuple(self._vertices[index] + s * self._directions[index])

    def point_at_arc(self, arc):
        """Point at arc length ``arc`` [m] from the first vertex, along the whole polyline."""
        arc = finite_scalar(arc, "arc")
        total = float(self._lengths.sum())
        if not 0.0 <= arc <= total:
            raise ModelInputError(f"arc must be in [0, {total:.6g}] m, got {arc}")
        starts = np.concatenate([[0.0], np.cumsum(self._lengths)])
        index = min(int(np.searchsorted(starts, arc, side="right")) - 1, self.segment_count - 1)
        return self.point(index, min(arc - starts[index], self._lengths[index]))

    def height(self, x):
        """[m] height of the terrain's upper envelope at abscissa ``x``.

        Raises when no segment spans ``x`` (outside the terrain or in a vertical gap).
        """
        x = finite_scalar(x, "x")
        (x0, y0), (x1, y1) = self._vertices[:-1].T, self._vertices[1:].T
        lo, hi = np.minimum(x0, x1), np.maximum(x0, x1)
        spans = (lo - 1e-12 <= x) & (x <= hi + 1e-12)
        if not spans.any():
            xs = self._vertices[:, 0]
            raise ModelInputError(f"x = {x} is outside the terrain's span [{xs.min():.6g}, {xs.max():.6g}] m")
        with np.errstate(divide="ignore", invalid="ignore"):      # a vertical segment takes its upper end
            y = np.where(hi - lo < 1e-12, np.maximum(y0, y1), y0 + (y1 - y0) * (x - x0) / (x1 - x0))
        return float(y[spans].max())

    def signed_distance(self, points):
        """Signed distance [m] of point(s) to the polyline, positive on the body's side.

        ``points`` is a 2-vector or an (N, 2) array. The sign uses the angle-weighted
        pseudo-normal at a closest vertex, so it is exact for any simple polyline.
        """
        try:
            array = np.asarray(points, dtype=float)
        except (TypeError, ValueError):
            raise ModelInputError(f"points must be a 2-vector or an (N, 2) array of numbers, got {points!r}") from None
        single = array.ndim == 1
        array = np.atleast_2d(array)
        if array.ndim != 2 or array.shape[1] != 2 or not np.all(np.isfinite(array)):
            raise ModelInputError(f"points must be finite 2-vectors, got shape {np.shape(points)}")
        starts = self._vertices[:-1]
        rel = array[:, None, :] - starts[None, :, :]
        s = np.clip(np.einsum("nkj,kj->nk", rel, self._directions), 0.0, self._lengths)
        closest = starts[None] + s[..., None] * self._directions[None]
        gaps = array[:, None, :] - closest
        distance = np.hypot(gaps[..., 0], gaps[..., 1])
        nearest = np.argmin(distance, axis=1)
        rows = np.arange(len(array))
        side_normal = self._pseudo_normals(nearest, s[rows, nearest])
        sign = np.where(np.einsum("nj,nj->n", gaps[rows, nearest], side_normal) >= 0.0, 1.0, -1.0)
        result = sign * distance[rows, nearest]
        return float(result[0]) if single else result

    def _pseudo_normals(self, segment, s):
        """Normal used for the inside/outside test at parameter ``s`` on ``segment``."""
        normals = self._normals[segment].copy()
        at_start = (s <= 1e-12) & (segment > 0)
        at_end = (s >= self._lengths[segment] - 1e-12) & (segment < self.segment_count - 1)
        normals[at_start] += self._normals[segment[at_start] - 1]
        normals[at_end] += self._normals[segment[at_end] + 1]
        return normals

    def contact(self, index, s, pad_radius=0.0):
        """The `Contact` of a circular pad of radius ``pad_radius`` [m] resting on segment ``index`` at ``s``.

        A pad of radius 0 is a point pad. On a straight segment the contact point is
        the point on the segment, whatever the radius.
        """
        radius = finite_scalar(pad_radius, "pad_radius", minimum=0.0)
        return Contact(point=self.point(index, s), normal=self.normal(index), mu=self.mu(index),
                       pad_curvature=math.inf if radius == 0.0 else 1.0 / radius,
                       terrain_curvature=0.0)

    def __repr__(self):
        return f"Terrain({self.segment_count} segments, mu={self._mu})"
