"""The leg-above-terrain rows (`planner.nlp.constraints.legs`) against a dense, independent check of the moving leg.

The oracle needs no code of the planner: the leg is the segment from the base to its pad, both moving on straight
lines at one parameter t; it passes through a terrain peak ``w`` at t when ``w`` lies strictly between them in x and
above the segment there. It is evaluated at 4001 values of t.
"""

import numpy as np
import pytest

from planner.nlp.constraints import legs
from planner.nlp.solve import _interval_form

SAMPLES = np.linspace(0.0, 1.0, 4001)


def _crosses(base, pad, peak):
    """True when the leg passes strictly below ``peak`` at some sampled instant (base, pad: (2, 2) at t = 0, 1)."""
    b = base[0] + SAMPLES[:, None] * (base[1] - base[0])
    p = pad[0] + SAMPLES[:, None] * (pad[1] - pad[0])
    dx = p[:, 0] - b[:, 0]
    within = (np.minimum(b[:, 0], p[:, 0]) < peak[0]) & (peak[0] < np.maximum(b[:, 0], p[:, 0]))
    t = np.where(within, (peak[0] - b[:, 0]) / np.where(dx == 0, 1.0, dx), 0.0)
    height = b[:, 1] + t * (p[:, 1] - b[:, 1])
    return bool(np.any(within & (peak[1] > height + 1e-12)))


FUNCTIONS = {"side": legs._side_function(), "sided end": legs._sided_end_function(),
             "product end": legs._product_end_function(), "sided middle": legs._sided_middle_function(),
             "product middle": legs._product_middle_function(), "above": legs._above_function()}


def _rows(base, pad, peak, form, middle=True):
    """Every row value of intervals in the form ``(reference, sign)`` of `planner.nlp.solve._interval_form`, as
    `constrain` builds them: the side rows and peak rows at both knots and (unless ``middle`` is False) the middle
    rows; one row of the result per interval. ``base``, ``pad``: (n, 2, 2) at the two knots; ``peak``: (n, 2)."""
    reference, sign = form
    n = len(peak)
    vertex = np.column_stack([peak, np.full(n, sign)]).T

    def mapped(name, *inputs):
        return np.array(FUNCTIONS[name].map(n)(*inputs)).reshape(-1, n)

    at = [(base[:, j].T, pad[:, j].T) for j in (0, 1)]
    values = []
    if reference is not None:
        reference_x, is_base = (np.zeros(n), np.ones(n)) if reference == legs.BASE else (peak[:, 0], np.zeros(n))
        values += [mapped("side", b, p, np.vstack([reference_x, is_base, np.full(n, sign)])) for b, p in at]
    if sign == legs.ABOVE:
        between = "above"
    else:
        kind = "sided" if sign in (-1, 1) else "product"
        values += [mapped(f"{kind} end", b, p, vertex) for b, p in at]
        between = f"{kind} middle"
    if middle:
        values.append(mapped(between, *at[0], *at[1], vertex))
    return np.vstack(values).T


def _random_intervals(rng, n):
    """``n`` random intervals: base (n, 2, 2), pad (n, 2, 2) at the two knots, peak (n, 2)."""
    base = np.stack([rng.uniform(-0.6, 0.6, (n, 2)), rng.uniform(0.7, 1.3, (n, 2))], axis=-1)
    pad = np.stack([rng.uniform(-1.5, 1.5, (n, 2)), rng.uniform(-0.1, 0.9, (n, 2))], axis=-1)
    peak = np.column_stack([rng.uniform(-1.2, 1.2, n), rng.uniform(0.0, 0.6, n)])
    return base, pad, peak


FORMS = {"base side": lambda s: (legs.BASE, s), "peak side": lambda s: (3, s), "above": lambda s: (None, legs.ABOVE),
         "product": lambda s: (None, 0)}


@pytest.mark.parametrize("name", sorted(FORMS))
def test_an_interval_whose_rows_hold_never_puts_the_leg_through_the_peak(name):
    """Sufficiency of every form, whatever the selection: rows >= 0 imply no crossing at any sampled instant."""
    base, pad, peak = _random_intervals(np.random.default_rng(20261222), 3000)
    held = 0
    for sign in (-1, 1):
        for i in np.flatnonzero(np.all(_rows(base, pad, peak, FORMS[name](sign)) >= 0.0, axis=1)):
            assert not _crosses(base[i], pad[i], peak[i]), (name, sign, base[i], pad[i], peak[i])
            held += 1
    assert held >= 200       # the check saw many intervals of this form


def test_the_selected_form_holds_at_the_knots_wherever_the_leg_clears_the_peak_with_room():
    """Not only safe but not needlessly strict at the knots: a leg that clears the peak all along with its pad on
    one side of the base, and the peak within its span, meets the knot rows of the form the selection picks for it
    (the middle row is the quadratic's Bernstein coefficient, a sufficient bound that may be below its minimum)."""
    base, pad, peak = _random_intervals(np.random.default_rng(7), 4000)
    checked = 0
    for i in range(len(peak)):
        b, p, w = base[i], pad[i], peak[i]
        kept_side = np.sign(p[0, 0] - b[0, 0]) == np.sign(p[1, 0] - b[1, 0])
        within_both = all(min(b[j, 0], p[j, 0]) < w[0] < max(b[j, 0], p[j, 0]) for j in (0, 1))
        if not (kept_side and within_both) or _crosses(b, p, w + np.array([0.0, 0.05])):
            continue                                    # keep the legs that clear the peak by 5 cm
        form = _interval_form(b, p, w, 3)
        assert form == (legs.BASE, int(np.sign(p[0, 0] - b[0, 0])))
        assert np.all(_rows(b[None], p[None], w[None], form, middle=False) >= 0.0), (b, p, w)
        checked += 1
    assert checked >= 100


def test_a_pad_passing_under_the_base_is_planned_with_the_peak_as_reference_where_the_product_fails():
    """The base moves over a loaded pad (its dx changes sign) while a peak stays within the leg's span at the
    start: the leg clears the peak all along, yet the product form (the rows before the peak reference) cannot
    hold, because at the vertical instant dx = 0 while cross(D, W) != 0."""
    pad = np.array([[0.0, 0.0], [0.0, 0.0]])          # a loaded pad: it does not move
    base = np.array([[0.9, 1.0], [-0.4, 1.0]])        # passes over it from right to left
    peak = np.array([0.3, 0.2])                       # between pad and base at t = 0, under the leg
    assert not _crosses(base, pad, peak)
    form = _interval_form(base, pad, peak, 3)
    assert form == (3, -1)                            # the pad's side of the peak: left of it, all along
    assert np.all(_rows(base[None], pad[None], peak[None], form) >= 0.0)
    assert np.min(_rows(base[None], pad[None], peak[None], (None, 0))) < 0.0


def test_a_pad_passing_both_under_the_base_and_over_the_peak_keeps_the_leg_above_the_peak_height():
    """A swinging pad that passes the peak's x and the base's x on one interval, high in the air: the form is the
    height rows, which hold, while a leg end below the peak's height is refused by them."""
    base = np.array([[0.0, 1.2], [0.2, 1.2]])
    pad = np.array([[-0.8, 0.7], [0.9, 0.7]])
    peak = np.array([-0.3, 0.4])
    assert _interval_form(base, pad, peak, 3) == (None, legs.ABOVE)
    assert np.all(_rows(base[None], pad[None], peak[None], (None, legs.ABOVE)) >= 0.0)
    low = pad.copy()
    low[0, 1] = 0.3
    assert np.min(_rows(base[None], low[None], peak[None], (None, legs.ABOVE))) < 0.0
