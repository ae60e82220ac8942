"""Checks shared by the figure tests: a written PNG's resolution, and the figures a drawing function builds."""

import struct

import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

MIN_DPI = 150


def png_dpi(path):
    """The resolution [dots per inch] a PNG file declares in its pHYs chunk (None without one)."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    at = 8
    while at < len(data):
        length, kind = struct.unpack(">I4s", data[at:at + 8])
        if kind == b"pHYs":
            x, y, unit = struct.unpack(">IIB", data[at + 8:at + 17])
            assert unit == 1 and x == y            # pixels per metre, square pixels
            return x * 0.0254
        at += 12 + length
    return None


def png_size(path):
    """(width, height) [px] of a PNG file."""
    return struct.unpack(">II", path.read_bytes()[16:24])


@pytest.fixture
def captured(monkeypatch):
    """``captured(module)``: record ``(file name, figure)`` of every matplotlib figure ``module`` hands to its PNG
    writer (drawn, so that boxes are final), then write it as usual; returns the list it fills."""
    figures = []

    def capture(module):
        original = module.save_png

        def save(fig, path, dpi, **kwargs):
            written = original(fig, path, dpi, **kwargs)
            FigureCanvasAgg(fig).draw()        # closing dropped the canvas; boxes are where the PNG shows them
            figures.append((path.name, fig))
            return written

        monkeypatch.setattr(module, "save_png", save)
        return figures

    return capture


def lines_through_box(ax, text):
    """The lines of ``ax`` (data polylines) that cross the box of ``text`` as drawn (display coordinates)."""
    box = text.get_window_extent(ax.figure.canvas.get_renderer())
    return [line for line in ax.lines if line.get_visible() and len(line.get_xydata()) >= 2
            and line.get_transform().transform_path(line.get_path()).intersects_bbox(box, filled=False)]


def axes_with_data(fig):
    """The visible axes of ``fig`` that hold plotted lines or patches (not legends only)."""
    return [ax for ax in fig.axes if ax.get_visible() and (ax.lines or ax.patches)]
