"""The one rule of heights: whether a band from a base to a top reaches a flight's heights.

It holds the band a flight at a cruise height occupies too (:func:`cruise_band`: the height
widened by how far the UAV may stray from it), which intents' volumes and fleets' motions take.

Something from ``base_m`` to ``top_m`` (metres above ground) reaches a flight between ``low_m``
and ``high_m`` that keeps ``clearance_m`` above and below what it passes, unless its top plus
the clearance is at most ``low_m`` (flown over) or its base is at least ``high_m`` plus the
clearance (flown under). Obstacles at a level (:mod:`planner.problem.levels`) and moving
obstacles' bands (:mod:`planner.moving.bands`) are read by it; numbers or numpy arrays alike.
"""

from __future__ import annotations

from typing import overload

import numpy as np

__all__ = ["band_reaches", "cruise_band"]


@overload
def band_reaches(
    base_m: float, top_m: float, low_m: float, high_m: float, clearance_m: float
) -> bool: ...
@overload
def band_reaches(
    base_m: np.ndarray, top_m: np.ndarray, low_m: float, high_m: float, clearance_m: float
) -> np.ndarray: ...
def band_reaches(
    base_m: float | np.ndarray,
    top_m: float | np.ndarray,
    low_m: float,
    high_m: float,
    clearance_m: float,
) -> bool | np.ndarray:
    """Whether the band reaches the flight's heights (a bool, or a boolean array).

    >>> band_reaches(150.0, 300.0, 0.0, 40.0, 5.0), band_reaches(40.0, 60.0, 0.0, 40.0, 5.0)
    (False, True)
    >>> band_reaches(np.array([0.0, 10.0]), np.array([38.0, 34.0]), 40.0, 40.0, 5.0).tolist()
    [True, False]
    """
    return (top_m + clearance_m > low_m) & (base_m < high_m + clearance_m)


def cruise_band(cruise_m: float, uncertainty_m: float) -> tuple[float, float]:
    """The heights a flight cruising at ``cruise_m`` occupies: widened by ``uncertainty_m``.

    Floored at the ground (metres above ground).

    >>> cruise_band(30.0, 5.0), cruise_band(3.0, 5.0)
    ((25.0, 35.0), (0.0, 8.0))
    """
    return max(float(cruise_m) - float(uncertainty_m), 0.0), float(cruise_m) + float(uncertainty_m)
