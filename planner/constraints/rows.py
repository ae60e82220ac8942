"""`Rows`: one block of constraint rows of a family, each row tagged with its knot."""

import casadi as ca
import numpy as np


class Rows:
    """Rows ``lb <= g <= ub`` of one family; ``detail`` says which condition of the family they are."""

    def __init__(self, family, detail, columns, knots, lb, ub, labels=None):
        """``columns``: SX matrix with one column per entry of ``knots`` (global knot indices); ``labels``:
        optionally, what each row of a column is, for diagnoses."""
        self.family, self.detail, self.labels = family, detail, labels
        self.g = ca.vec(columns)
        per_knot = columns.shape[0]
        self.knots = np.repeat(np.asarray(knots, dtype=int), per_knot)
        count = per_knot * len(knots)
        self.lb = np.broadcast_to(np.asarray(lb, dtype=float), (count,)).copy()
        self.ub = np.broadcast_to(np.asarray(ub, dtype=float), (count,)).copy()


def stack(symbols, attribute, repeat=1):
    """Horizontally concatenate ``attribute`` of every knot, each repeated ``repeat`` times (map inputs).

    Inputs of a mapped function must have exactly ``n`` times the columns of one call:
    CasADi silently cycles an input with a divisor of that, pairing the wrong knots.
    """
    return ca.horzcat(*[getattr(s, attribute) for s in symbols for _ in range(repeat)])


def knot_ids(symbols):
    return [s.id for s in symbols]


def mapped(function, count, *inputs):
    """``function.map(count)`` applied to ``inputs``, each checked to hold exactly ``count`` calls' columns.

    CasADi would silently cycle an input whose columns divide the expected number
    (pairing the wrong knots); a mismatch here is a programming error.
    """
    for i, value in enumerate(inputs):
        rows, cols = function.size1_in(i), function.size2_in(i)
        if value.shape != (rows, cols * count) and value.shape != (rows, cols):
            raise RuntimeError(f"{function.name()} input {function.name_in(i)!r}: expected {rows} x {cols * count} "
                               f"(or {rows} x {cols}, broadcast), got {value.shape[0]} x {value.shape[1]}")
    return function.map(count)(*inputs)
