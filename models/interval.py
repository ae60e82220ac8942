"""Interval arithmetic on numpy arrays, rounded outward: enclosures that a float computation cannot break.

An `Interval` holds elementwise bounds ``lo <= x <= hi`` of arrays (or floats) that broadcast
together. Every operation returns bounds of the exact result for *every* value of its operands
within theirs: the arithmetic bounds (the four products of a product, the reciprocal of a
denominator that excludes 0) are computed in floats and then moved outward by one unit in the
last place (`numpy.nextafter`). IEEE 754 rounds ``+ - * / sqrt`` correctly, so one ulp outward
contains the exact value. Exact zeros stay exact (``0 * x = 0``, ``0 / x = 0``, ``0 + x = x``),
so a sign that is exactly 0 stays known. A denominator whose interval contains 0, and anything
times an infinite bound, give the whole line.

The arithmetic of `models.contact_modes.mode_candidates` is plain operators, so it runs on
Intervals unchanged: its conditions come out as enclosures over a box of inputs
(`models.strong_segment`).
"""

import math

import numpy as np

__all__ = ["Interval", "sqrt"]


def _down(x):
    return np.nextafter(x, -np.inf)


def _up(x):
    return np.nextafter(x, np.inf)


class Interval:
    """Elementwise bounds ``lo <= x <= hi`` (module docstring); ``lo`` and ``hi`` broadcast together."""

    __array_ufunc__ = None    # numpy arrays and scalars on the left defer to Interval's reflected operators

    def __init__(self, lo, hi=None):
        self.lo = np.asarray(lo, dtype=float)
        self.hi = self.lo if hi is None else np.asarray(hi, dtype=float)

    @staticmethod
    def of(value):
        """``value`` as an Interval (a number or array is a point interval)."""
        return value if isinstance(value, Interval) else Interval(value)

    def _zero(self):
        """Where the interval is exactly [0, 0]."""
        return (self.lo == 0) & (self.hi == 0)

    def __neg__(self):
        return Interval(-self.hi, -self.lo)

    def __add__(self, other):
        other = Interval.of(other)
        lo, hi = _down(self.lo + other.lo), _up(self.hi + other.hi)
        for zero, kept in ((self._zero(), other), (other._zero(), self)):    # x + 0 = x exactly
            lo, hi = np.where(zero, kept.lo, lo), np.where(zero, kept.hi, hi)
        return Interval(lo, hi)

    __radd__ = __add__

    def __sub__(self, other):
        return self + -Interval.of(other)

    def __rsub__(self, other):
        return Interval.of(other) + -self

    def __mul__(self, other):
        if other is self:
            return self.square()
        other = Interval.of(other)
        with np.errstate(invalid="ignore"):
            products = np.stack(np.broadcast_arrays(self.lo * other.lo, self.lo * other.hi,
                                                    self.hi * other.lo, self.hi * other.hi))
        lo, hi = _down(products.min(axis=0)), _up(products.max(axis=0))
        undefined = np.isnan(products).any(axis=0)     # 0 * inf: the bound is unknown
        zero = self._zero() | other._zero()             # 0 * x = 0 exactly
        lo = np.where(zero, 0.0, np.where(undefined, -np.inf, lo))
        return Interval(lo, np.where(zero, 0.0, np.where(undefined, np.inf, hi)))

    __rmul__ = __mul__

    def square(self):
        """``x^2`` (tighter than ``x * x``: never below 0)."""
        low, high = np.abs(self.lo), np.abs(self.hi)
        straddles = (self.lo < 0) & (self.hi > 0)
        lo = np.where(straddles, 0.0, _down(np.minimum(low, high) ** 2))
        return Interval(np.maximum(lo, 0.0), _up(np.maximum(low, high) ** 2))

    def __pow__(self, exponent):
        if exponent != 2:
            raise ValueError(f"Interval supports only the power 2, got {exponent!r}")
        return self.square()

    def reciprocal(self):
        """``1 / x``; the whole line where ``x``'s interval contains 0."""
        spans = (self.lo <= 0) & (self.hi >= 0)
        with np.errstate(divide="ignore"):
            lo, hi = _down(1.0 / self.hi), _up(1.0 / self.lo)
        return Interval(np.where(spans, -np.inf, lo), np.where(spans, np.inf, hi))

    def __truediv__(self, other):
        other = Interval.of(other)
        quotient = self * other.reciprocal()            # 0 / x = 0 exactly (the product's rule) ...
        spans = (other.lo <= 0) & (other.hi >= 0)       # ... unless x may be 0
        return Interval(np.where(spans, -np.inf, quotient.lo), np.where(spans, np.inf, quotient.hi))

    def __rtruediv__(self, other):
        return Interval.of(other) / self

    def sign(self):
        """-1, 0 or 1 elementwise where the sign is known for every value (exact 0 only for [0, 0]), else NaN."""
        return np.where(self.lo > 0, 1.0, np.where(self.hi < 0, -1.0,
                                                    np.where((self.lo == 0) & (self.hi == 0), 0.0, math.nan)))

    def __repr__(self):
        return f"Interval({self.lo!r}, {self.hi!r})"


def sqrt(x):
    """``sqrt`` of a float or of an Interval (bounds below 0 clipped: the argument is known to be >= 0)."""
    if not isinstance(x, Interval):
        return math.sqrt(x)
    return Interval(np.maximum(_down(np.sqrt(np.maximum(x.lo, 0.0))), 0.0), _up(np.sqrt(np.maximum(x.hi, 0.0))))
