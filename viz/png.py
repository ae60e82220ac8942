"""Writing matplotlib figures as PNG files, atomically (no half-written picture is ever left)."""

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)

from planner.base.atomic import write_atomically  # noqa: E402


def save_png(fig, path, dpi, tight=False):
    """Render ``fig`` to the PNG ``path`` (temporary file, then rename), close it, and return the path."""
    try:
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight" if tight else None)
    finally:
        plt.close(fig)
    write_atomically(path, buffer.getvalue())
    return Path(path)
