"""Filled polygons for rerun's 2D view, which draws lines, points and images but no filled shape.

A region is rasterised into an RGBA picture of the frame box (one cell per `Raster.cell` metres, rows
from the bottom up, so that under the y-flip of `viz.entities.WORLD` row 0 lands at the box's bottom),
transparent outside, and encoded as a PNG: a flat polygon deflates to a few kilobytes, where raw pixels
would make the recording megabytes per knot. `viz.recording` places the picture with a static scale and
translation (`Raster.transform`).
"""

import struct
import zlib
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Raster:
    """The pixel grid over ``bounds`` (a `viz.regions.Bounds`): ``cell`` [m] squares, ``width`` x ``height``."""

    bounds: object
    cell: float
    width: int
    height: int

    @classmethod
    def over(cls, bounds, cells=500):
        """The grid of about ``cells`` cells along the longer side of ``bounds``."""
        cell = max(bounds.xmax - bounds.xmin, bounds.ymax - bounds.ymin) / cells
        return cls(bounds, cell, int(np.ceil((bounds.xmax - bounds.xmin) / cell)),
                   int(np.ceil((bounds.ymax - bounds.ymin) / cell)))

    def centres(self):
        """(height, width) x and y [m] of the cell centres, row 0 at the bottom."""
        xs = self.bounds.xmin + (np.arange(self.width) + 0.5) * self.cell
        ys = self.bounds.ymin + (np.arange(self.height) + 0.5) * self.cell
        return np.meshgrid(xs, ys)

    def transform(self):
        """``(translation, scale)`` that put pixel (u, v) at world (xmin + u cell, ymin + v cell)."""
        return [self.bounds.xmin, self.bounds.ymin, 0.0], [self.cell, self.cell, 1.0]

    def mask(self, polygon):
        """(height, width) bool: the cell centres inside ``polygon`` ((n, 2), either orientation; even-odd rule)."""
        x, y = self.centres()
        inside = np.zeros(x.shape, dtype=bool)
        polygon = np.asarray(polygon, dtype=float)
        for (x0, y0), (x1, y1) in zip(polygon, np.roll(polygon, -1, axis=0)):
            if y0 == y1:
                continue
            straddles = (y0 > y) != (y1 > y)
            inside ^= straddles & (x < x0 + (y - y0) * (x1 - x0) / (y1 - y0))
        return inside

    def png(self, mask, rgb, alpha):
        """PNG bytes: ``rgb`` at opacity ``alpha`` where ``mask`` holds, transparent elsewhere."""
        rgba = np.zeros((self.height, self.width, 4), dtype=np.uint8)
        rgba[mask] = (*rgb, int(round(255 * alpha)))
        return encode_png(rgba)


def _chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def encode_png(rgba):
    """PNG bytes of an (height, width, 4) uint8 RGBA array, row 0 first (filter type 0 on every row)."""
    height, width, _ = rgba.shape
    rows = np.concatenate([np.zeros((height, 1), dtype=np.uint8), rgba.reshape(height, -1)], axis=1)
    header = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)      # 8-bit RGBA, no interlace
    return (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", header) + _chunk(b"IDAT", zlib.compress(rows.tobytes(), 9))
            + _chunk(b"IEND", b""))
