"""Timing helpers for benchmarks: medians of repeated runs, never single samples.

Machines are shared and noisy, so every number is the median of ``repeat`` runs,
each timing ``number`` calls; ratios are taken between numbers of one run.
"""

import statistics
import time
import tracemalloc
from dataclasses import dataclass


@dataclass(frozen=True)
class Result:
    """One benchmark row of the report."""

    name: str
    value: float
    unit: str
    target: str = ""       # e.g. "<= 50 us"; empty when there is none
    met: bool | None = None
    note: str = ""


def median_seconds(fn, repeat=7, number=None, min_time=0.05):
    """Median over ``repeat`` runs of the time of one call of ``fn`` [s].

    ``number`` calls per run; when None it is chosen so one run takes ``min_time``.
    """
    if number is None:
        number = 1
        while True:
            start = time.perf_counter()
            for _ in range(number):
                fn()
            if time.perf_counter() - start >= min_time or number >= 1 << 20:
                break
            number *= 2
    samples = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - start) / number)
    return statistics.median(samples)


def peak_memory_bytes(fn):
    """Peak Python heap allocation [bytes] during one call of ``fn`` (tracemalloc)."""
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def at_most(name, value, unit, limit, note=""):
    """A row whose target is ``value <= limit``."""
    return Result(name, value, unit, f"<= {limit:g} {unit}", value <= limit, note)


def at_least(name, value, unit, limit, note=""):
    """A row whose target is ``value >= limit``."""
    return Result(name, value, unit, f">= {limit:g} {unit}", value >= limit, note)
