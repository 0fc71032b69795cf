"""The map of a map's obstacles and one no-fly zone more (a zone published during a flight).

:func:`map_with_zone` builds it on the same grid, sharing the map's search arrays
(:func:`planner.problem.subsets.map_on_grid_of`); :class:`ZoneMaps` is the shape of any maker
of such maps, so that a caller with a memory budget (the service's map cache) builds them
through it instead.
"""

from __future__ import annotations

from typing import Protocol

from planner.core.deadline import Deadline
from planner.core.errors import InvalidMapError
from planner.core.types import Obstacle, ObstacleKind
from planner.problem.maps import PlanningMap
from planner.problem.subsets import map_on_grid_of

__all__ = ["ZoneMaps", "map_with_zone"]


class ZoneMaps(Protocol):
    """Makes the map of ``city``'s obstacles and ``zone`` by ``deadline`` (its errors typed)."""

    def __call__(self, city: PlanningMap, zone: Obstacle, deadline: Deadline) -> PlanningMap:
        """The map with the zone added."""
        ...


def map_with_zone(city: PlanningMap, zone: Obstacle, deadline: Deadline) -> PlanningMap:
    """The map of ``city``'s obstacles (and soft zones) and the no-fly ``zone``, on its grid.

    Raises :class:`~planner.core.errors.InvalidMapError` for a zone that is not a no-fly zone.

    >>> import shapely
    >>> from planner.problem.map_build import build_map
    >>> city = build_map([[(2, 2), (4, 2), (4, 4)]], bounds=(0, 0, 10, 10))
    >>> fire = Obstacle("fire", shapely.box(6, 6, 8, 8), ObstacleKind.NO_FLY)
    >>> [o.id for o in map_with_zone(city, fire, Deadline.never()).world.obstacles]
    ['0', 'fire']
    >>> map_with_zone(city, Obstacle("shed", shapely.box(6, 6, 8, 8)), Deadline.never())
    Traceback (most recent call last):
    ...
    planner.core.errors.InvalidMapError: a published zone must be no-fly: 'shed' is a building
    """
    if zone.kind is not ObstacleKind.NO_FLY:
        raise InvalidMapError(
            f"a published zone must be no-fly: {zone.id!r} is a {zone.kind.value}",
            obstacle_id=zone.id,
        )
    return map_on_grid_of(city, (*city.world.members, zone), deadline)
