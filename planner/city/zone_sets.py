"""The zones a flight leaves out on a city map, and the city's coarse level without them.

A zone leaves a flight alone when the flight holds its authorisation, or when none of its active
periods meets ``[0, horizon]`` after the departure (:func:`planner.problem.zones.holds`); on a
city a zone that holds at some time of the flight is kept out of for the whole flight (a grid
map lets a path cross it before it opens: :mod:`planner.problem.zone_times`). The coarse level
must then over-approximate the free space of the zones that hold, so that "no route at the
coarse level" stays a proof of "no path": it is built again without the zones left out, once a
set, and kept on the city (the last :data:`KEPT_SETS` sets). A plan at a level on a city with
heights routes on the coarse level of the obstacles that reach it (:mod:`planner.city.reach`),
kept among those sets under its key.
"""

from __future__ import annotations

from planner.city.citymap import CityMap
from planner.city.coarse import CoarseLevel, coarse_level
from planner.city.reach import LevelCut
from planner.core.deadline import Deadline
from planner.core.zones import ZoneTerms
from planner.problem.zones import holds

__all__ = ["KEPT_SETS", "coarse_without", "left_out"]

KEPT_SETS = 4


def left_out(city: CityMap, terms: ZoneTerms | None, horizon_s: float) -> frozenset[int]:
    """The indices of the city's obstacles that do not hold for a flight on ``terms``."""
    if terms is None:
        return frozenset()
    return frozenset(i for i in city.ruled if not holds(city.obstacles[i], terms, horizon_s))


def coarse_without(
    city: CityMap, left: frozenset[int], deadline: Deadline, level: LevelCut | None = None
) -> CoarseLevel:
    """The coarse level of the city's obstacles but ``left`` (the city's own when none).

    ``level`` keeps only the obstacles that reach a flight level.
    """
    if not left and level is None:
        return city.coarse
    key = left if level is None else (left, level.key)
    kept = city.coarse_sets.get(key)
    if kept is not None:
        return kept
    deadline.check("the coarse level without the zones left out")
    reach = level.mask if level is not None else None
    geometries = [
        o.geometry
        for i, o in enumerate(city.obstacles)
        if i not in left and (reach is None or reach[i])
    ]
    built = coarse_level(
        city.bounds,
        geometries,
        max_cells=city.config.coarse_cells,
        min_cell_m=city.config.min_coarse_m,
    )
    for stale in list(city.coarse_sets)[: max(0, len(city.coarse_sets) - KEPT_SETS + 1)]:
        city.coarse_sets.pop(stale, None)  # the oldest first (another request may race us)
    city.coarse_sets[key] = built
    return built
