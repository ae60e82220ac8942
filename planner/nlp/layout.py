"""Named blocks of one flat vector (the NLP's decision variables or parameters).

Each block is a dense matrix stored column-major at a fixed offset, so numeric
vectors can be split back into named numpy arrays, and every entry has an index
(`indices`) that the bodies of the NLP gather (`planner.nlp.assembly`).
"""

import numpy as np


class Layout:
    """An ordered set of named blocks that concatenate into one column vector."""

    def __init__(self):
        self._blocks = {}        # name -> (offset, rows, cols)
        self.size = 0

    def add(self, name, rows=1, cols=1):
        """A new ``rows x cols`` block called ``name``, after the others."""
        self._blocks[name] = (self.size, rows, cols)
        self.size += rows * cols

    def indices(self, name):
        """The index of every entry of block ``name`` in the vector, as its (rows, cols) matrix."""
        offset, rows, cols = self._blocks[name]
        return np.arange(offset, offset + rows * cols).reshape((rows, cols), order="F")

    def split(self, values):
        """``{name: ndarray (rows, cols)}`` from a numeric vector of this layout."""
        flat = np.asarray(values, dtype=float).ravel()
        return {name: flat[o:o + r * c].reshape((r, c), order="F") for name, (o, r, c) in self._blocks.items()}

    def join(self, arrays, fill=0.0):
        """A numeric vector of this layout from ``{name: array}``; missing blocks get ``fill``."""
        out = np.full(self.size, fill, dtype=float)
        for name, array in arrays.items():
            offset, rows, cols = self._blocks[name]
            array = np.asarray(array, dtype=float)
            if array.size == rows * cols:            # a vector or a matrix of this block's size
                array = array.reshape((rows, cols), order="F") if array.ndim == 1 else array.reshape(rows, cols)
            out[offset:offset + rows * cols] = np.broadcast_to(array, (rows, cols)).ravel(order="F")
        return out
