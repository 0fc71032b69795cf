"""Which of a city's obstacles reach a flight level: their mask and the key of that set.

A city plan at a level routes and plans round the obstacles that reach the level only
(:func:`planner.core.heights.band_reaches`, the rule a grid map's levels read): its coarse level
and its fine windows are built of those, and kept under the set's key beside the city's own
(:mod:`planner.city.zone_sets`, :meth:`planner.city.citymap.CityMap.submap`). Where every
obstacle reaches the level (a city without heights) there is no cut: the city's own coarse level
and windows, the keys they have always had.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.core.heights import band_reaches
from planner.problem.subsets import subset_key

__all__ = ["LevelCut", "level_cut"]


@dataclass(frozen=True, eq=False)
class LevelCut:
    """The obstacles that reach a level: ``mask`` over the city's, ``key`` (its bits) to keep by.

    ``cruise_m`` is the level it was cut at (one of the levels of the same set of obstacles).
    """

    cruise_m: float
    mask: np.ndarray
    key: bytes


def level_cut(
    bases_m: np.ndarray, tops_m: np.ndarray, cruise_m: float, clearance_m: float
) -> LevelCut | None:
    """The cut at ``cruise_m`` of obstacles from ``bases_m`` to ``tops_m``; None when all reach.

    >>> import math
    >>> cut = level_cut(np.array([0.0, 0.0]), np.array([8.0, math.inf]), 20.0, 5.0)
    >>> cut.mask.tolist(), cut.key.hex()
    ([False, True], '40')
    >>> level_cut(np.array([0.0]), np.array([math.inf]), 20.0, 5.0) is None
    True
    """
    mask = band_reaches(bases_m, tops_m, cruise_m, cruise_m, clearance_m)
    if mask.all():
        return None
    return LevelCut(float(cruise_m), mask, subset_key(mask))
