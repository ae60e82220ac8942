"""Planar vector helpers used across the models (DESIGN.md conventions).

Scalars are plain floats: these sit in hot loops (closed-form regions, stability
tests) where numpy's per-call overhead dominates for 2-vectors.
"""

import math

from .errors import ModelInputError


def cross(a, b):
    """2D cross product ``a_x b_y - a_y b_x`` (counter-clockwise positive)."""
    return a[0] * b[1] - a[1] * b[0]


def perp(v):
    """``v`` rotated by +90 degrees (the paper's ``J v``)."""
    return (-v[1], v[0])


def finite_vector(value, name, length=2):
    """Return ``value`` as a tuple of ``length`` finite floats, or raise naming ``name``."""
    try:
        if isinstance(value, (str, bytes)):
            raise TypeError(value)
        items = tuple(float(x) for x in value)
    except (TypeError, ValueError):
        raise ModelInputError(
            f"{name} must be a sequence of {length} numbers, got {value!r}") from None
    if len(items) != length:
        raise ModelInputError(f"{name} must have {length} components, got {len(items)}: {value!r}")
    if not all(math.isfinite(x) for x in items):
        raise ModelInputError(f"{name} must be finite, got {value!r}")
    return items


def finite_scalar(value, name, minimum=None, allow_inf=False):
    """Return ``value`` as a float, checking it is a number, finite (unless allowed) and >= minimum."""
    try:
        if isinstance(value, (str, bytes)):
            raise TypeError(value)
        number = float(value)
    except (TypeError, ValueError):
        raise ModelInputError(f"{name} must be a number, got {value!r}") from None
    if math.isnan(number) or (math.isinf(number) and not allow_inf):
        raise ModelInputError(f"{name} must be finite, got {value!r}")
    if minimum is not None and number < minimum:
        raise ModelInputError(f"{name} must be >= {minimum}, got {value!r}")
    return number


def unit_vector(value, name):
    """Return ``value`` normalised to unit length; a zero or non-finite vector raises."""
    x, y = finite_vector(value, name)
    norm = math.hypot(x, y)
    if norm < 1e-12:
        raise ModelInputError(f"{name} must be a non-zero direction, got {value!r}")
    return (x / norm, y / norm)
