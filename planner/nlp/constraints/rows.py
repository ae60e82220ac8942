"""`Rows`: one block of constraint rows of a family, a `planner.nlp.assembly.Body` with each call tagged by its knot."""

import numpy as np

from planner.nlp.assembly import Body


class Rows:
    """Rows ``lb <= g <= ub`` of one family; ``detail`` says which condition of the family they are."""

    def __init__(self, family, detail, template, columns, knots, lb, ub, labels=None):
        """``columns``: the SX rows of one call of ``template`` (one call per entry of ``knots``, global knot
        indices); ``labels``: optionally, what each call's rows are, for diagnoses."""
        self.family, self.detail, self.labels = family, detail, labels
        self.body = Body(f"{family}_{len(detail)}", template, columns)
        per_call = self.body.size
        self.knots = np.repeat(np.asarray(knots, dtype=int), per_call)
        count = per_call * len(knots)
        self.lb = np.broadcast_to(np.asarray(lb, dtype=float), (count,)).copy()
        self.ub = np.broadcast_to(np.asarray(ub, dtype=float), (count,)).copy()


def knot_ids(views):
    """The knot of every call of a `KnotView`, as a list."""
    return views.knots.tolist()
