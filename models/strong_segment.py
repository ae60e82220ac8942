"""Strong equilibrium along a vertical segment of COM heights, decided with interval arithmetic.

Whether *some* height ``y`` in ``[lo, hi]`` puts the COM ``(x, y)`` in strong equilibrium at
every wrench of a box (`models.contact_modes.strongly_balanced`) cannot be settled by testing
heights one by one: between two tested heights a window can open. `strong_heights` settles it:

* a cell of heights ``[y0, y1]`` is *proved* when, for some wrench, weak equilibrium fails on
  the whole cell (a half-plane of the strip R(w), Or & Rimon Thm. 1, excludes it), or some
  contact mode of `models.contact_modes.mode_candidates` is consistent at every height of the
  cell: the enclosure (`models.interval`) of each of its sign conditions is above 0. A mode whose
  unique solution meets every condition strictly is a motion from rest (its amplitude, its
  normal force and its sliding are non-zero), so no height of the cell is strongly balanced;
* a cell that is not proved is tested at its middle with the exact point test; a strongly
  balanced middle ends the search (such a height exists), otherwise the cell is halved.

The search starts from cells of `START_WIDTH` and halves the unproved ones `MAX_DEPTH` times (to
well under a micrometre). It proves that no height is strongly balanced, or finds one that is, or
reports the first cell it could decide neither way (a height where the closed form sits exactly on
a boundary, e.g. where one mode stops being consistent and the next starts): the caller then
claims nothing.
"""

import math
from dataclasses import dataclass

import numpy as np

from .contact_modes import mode_candidates, strongly_balanced
from .equilibrium import feasible_region
from .interval import Interval
from .strong_equilibrium import rms_arm

__all__ = ["SegmentVerdict", "strong_heights", "START_WIDTH", "MAX_DEPTH"]

START_WIDTH = 0.01    # [m] the first cells
MAX_DEPTH = 16        # halvings of an unproved cell: 0.01 m / 2^16 = 0.15 um
MAX_CELLS = 4096      # unproved cells at one depth beyond which the search gives up (undecided)
WEAK_SLACK = 1e-9     # [m] a cell counts as outside a strip half-plane only beyond this


@dataclass(frozen=True)
class SegmentVerdict:
    """Result of `strong_heights`.

    Attributes
    ----------
    none : bool              # proved: no height of [lo, hi] is strongly balanced at every wrench
    strong_at : float        # [m] a height that is (the exact point test), or None
    undecided : tuple        # (y0, y1) [m] a cell decided neither way, or None
    cells : int              # cells evaluated with intervals
    """

    none: bool
    strong_at: float | None
    undecided: tuple | None
    cells: int


def strong_heights(contacts, x, lo, hi, radius, wrenches):
    """Is some COM ``(x, y)``, ``lo <= y <= hi``, strongly balanced on ``contacts`` at every one of ``wrenches``?

    ``radius(y)``: the body's radius of gyration [m] at height ``y``, a float or (for an `Interval` of heights)
    an enclosure; None for a point mass (0 everywhere). Returns a `SegmentVerdict` (module docstring).
    """
    def point(y):
        rho = 0.0 if radius is None else float(radius(y))
        return all(strongly_balanced(contacts, (x, y), w, rho) for w in wrenches)

    for y in (lo, hi):
        if point(y):
            return SegmentVerdict(False, y, None, 0)
    count = max(1, math.ceil((hi - lo) / START_WIDTH))
    edges = np.linspace(lo, hi, count + 1)
    cells, evaluated = (edges[:-1], edges[1:]), 0
    strips = [feasible_region(contacts, w).halfplanes() for w in wrenches]
    for _ in range(MAX_DEPTH + 1):
        evaluated += len(cells[0])
        pending = ~_proved(contacts, x, *cells, radius, wrenches, strips)
        a, b = cells[0][pending], cells[1][pending]
        if not len(a):
            return SegmentVerdict(True, None, None, evaluated)
        if len(a) > MAX_CELLS:
            break
        middle = 0.5 * (a + b)
        for y in middle:
            if point(float(y)):
                return SegmentVerdict(False, float(y), None, evaluated)
        cells = (np.concatenate([a, middle]), np.concatenate([middle, b]))
    return SegmentVerdict(False, None, (float(a[0]), float(b[0])), evaluated)


def _proved(contacts, x, a, b, radius, wrenches, strips):
    """Per cell ``[a_i, b_i]``: no height in it is strongly balanced at every wrench (module docstring)."""
    proved = np.zeros(len(a), dtype=bool)
    for A, c in strips:      # weak equilibrium fails on the whole cell: a half-plane excludes both ends
        for (ax, ay), ci in zip(A, c):
            proved |= np.minimum(ax * x + ay * a, ax * x + ay * b) > ci + WEAK_SLACK
    heights = Interval(a[:, None], b[:, None])                         # (cells, 1)
    points = [c.point for c in contacts]
    if radius is None:
        length, eps = rms_arm(points, (x, heights)), 0
    else:
        length, eps = radius(heights), 1
    arms = [((px - x) / length, (py - heights) / length) for px, py in points]
    torque = np.array([[w.torque for w in wrenches]])                  # (1, wrenches)
    wrench = (np.array([[w.force[0] for w in wrenches]]), np.array([[w.force[1] for w in wrenches]]),
              Interval(torque) / length)
    shape = (len(a), len(wrenches))
    for candidate in mode_candidates([c.normal for c in contacts], arms, [c.mu for c in contacts], wrench, eps):
        consistent = np.ones(shape, dtype=bool)
        for condition in candidate.conditions:
            consistent &= np.broadcast_to(Interval.of(condition).lo > 0, shape)
        proved |= consistent.any(axis=1)
    return proved
