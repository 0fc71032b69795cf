"""Shared measuring helpers: a stopwatch call, medians, percentiles and per-item ratios.

Every comparison in the suite is made side by side in one run (ours, then the peer, query by
query), so that the load of a shared machine weighs on both; these helpers only summarise.

>>> value, ms = timed(sum, [1, 2, 3])
>>> value, ms >= 0
(6, True)
>>> median([3.0, 1.0, 2.0]), percentile([1.0, 2.0, 3.0, 4.0, 5.0], 90)
(2.0, 4.6)
>>> median_ratio([2.0, 3.0, 8.0], [4.0, 3.0, 2.0])
1.0
>>> median([])
nan
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import ParamSpec, TypeVar

import numpy as np

__all__ = ["fraction", "median", "median_ratio", "percentile", "timed"]

P = ParamSpec("P")
T = TypeVar("T")


def timed(function: Callable[P, T], *args: P.args, **kwargs: P.kwargs) -> tuple[T, float]:
    """Call ``function`` once and return its result and the wall time in milliseconds."""
    started = time.perf_counter()
    result = function(*args, **kwargs)
    return result, (time.perf_counter() - started) * 1e3


def median(values: Sequence[float]) -> float:
    """The median, or NaN for no values."""
    return float(np.median(values)) if len(values) else math.nan


def percentile(values: Sequence[float], q: float) -> float:
    """The ``q``-th percentile (linear interpolation), or NaN for no values."""
    return float(np.percentile(values, q)) if len(values) else math.nan


def median_ratio(numerators: Sequence[float], denominators: Sequence[float]) -> float:
    """The median of the per-item ratios ``numerators[i] / denominators[i]``."""
    if len(numerators) != len(denominators):
        raise ValueError("ratios need as many numerators as denominators")
    ratios = np.asarray(numerators, dtype=float) / np.asarray(denominators, dtype=float)
    return median(list(ratios))


def fraction(flags: Sequence[bool]) -> float:
    """The share of true flags (0 to 1), or NaN for none."""
    return float(np.mean(flags)) if len(flags) else math.nan
