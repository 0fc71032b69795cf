"""Checks of the arrays every export format takes: each failure a ValueError naming its input."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

__all__ = ["check_count", "check_finite", "float_array", "lonlat", "positive", "vector"]


def lonlat(lon: npt.ArrayLike, lat: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Validated WGS84 longitude and latitude vectors of one path."""
    lons, lats = vector(lon, "lon"), vector(lat, "lat")
    if len(lons) != len(lats):
        raise ValueError(f"lon and lat must have the same length, got {len(lons)} and {len(lats)}")
    check_count(len(lons), "lon and lat")
    check_finite(lons, "lon")
    check_finite(lats, "lat")
    if np.any(np.abs(lats) > 90.0):
        raise ValueError("lat must lie within [-90, 90] degrees")
    if np.any(np.abs(lons) > 180.0):
        raise ValueError("lon must lie within [-180, 180] degrees")
    return lons, lats


def float_array(values: npt.ArrayLike, name: str) -> np.ndarray:
    """``values`` as a float64 array, or a ValueError naming the argument."""
    try:
        return np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be an array of numbers") from error


def vector(values: npt.ArrayLike, name: str) -> np.ndarray:
    """``values`` as a one-dimensional float64 array."""
    values_array = float_array(values, name)
    if values_array.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {values_array.shape}")
    return values_array


def check_count(count: int, name: str) -> None:
    """Raise unless a path holds at least two points."""
    if count < 2:
        raise ValueError(f"{name} must hold at least 2 points, got {count}")


def check_finite(array: np.ndarray, name: str) -> None:
    """Raise unless every value is finite."""
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite (no NaN or infinity)")


def positive(value: float, name: str) -> float:
    """``value`` as a float above 0, or a ValueError naming the argument."""
    try:
        number = float(value)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be a number") from error
    if not math.isfinite(number) or number <= 0:
        raise ValueError(f"{name} must be a finite number above 0, got {value!r}")
    return number
