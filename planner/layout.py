"""Named blocks of one flat CasADi vector (the NLP's decision variables or parameters).

Each block is a dense matrix stored column-major at a fixed offset, so numeric
vectors can be split back into named numpy arrays without any symbol.
"""

import casadi as ca
import numpy as np


class Layout:
    """An ordered set of named SX blocks that concatenate into one column vector."""

    def __init__(self, prefix):
        self._prefix = prefix
        self._blocks = {}        # name -> (offset, rows, cols)
        self._symbols = []
        self.size = 0

    def add(self, name, rows=1, cols=1):
        """A new ``rows x cols`` SX block called ``name``."""
        symbol = ca.SX.sym(f"{self._prefix}_{name}", rows, cols)
        self._blocks[name] = (self.size, rows, cols)
        self._symbols.append(symbol)
        self.size += rows * cols
        return symbol

    def vector(self):
        """All blocks, vectorised and stacked (the order of `add`)."""
        return ca.vertcat(*[ca.vec(s) for s in self._symbols]) if self._symbols else ca.SX(0, 1)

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
