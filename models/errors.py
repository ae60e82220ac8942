"""The exception hierarchy shared by every climb package.

Every error is a `ClimbError`; the ones raised for bad arguments are also
`ValueError`s, so callers that only know the standard library still catch them.
Messages name the offending value and say what is allowed.
"""


class ClimbError(Exception):
    """Base class of every error climb raises on purpose."""


class ModelInputError(ClimbError, ValueError):
    """An argument of a `models` function or type is invalid (NaN, zero normal, ...)."""
