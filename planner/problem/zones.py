"""Which zones hold for one flight: their active periods and authorisations against its terms.

A zone holds unless the flight holds its authorisation, or none of its periods overlaps the
time the flight may be in the air, ``[0, horizon]`` seconds after its departure (a period that
touches it only at an end counts: a zone is left out only when it cannot meet the flight). An
obstacle with neither periods nor an authorisation (every building, most zones) always holds.
:func:`map_for_flight` is the map of those that hold, for planners that keep one map for a
whole flight (the closed loop): a zone that holds at some time of it is held throughout.
"""

from __future__ import annotations

import numpy as np

from planner.core.deadline import Deadline
from planner.core.types import Obstacle
from planner.core.zones import ZoneTerms
from planner.geometry.world import World
from planner.problem.maps import PlanningMap
from planner.problem.subsets import subset_map

__all__ = ["holding", "holds", "map_for_flight"]


def holds(obstacle: Obstacle, terms: ZoneTerms, horizon_s: float) -> bool:
    """Whether ``obstacle`` holds for a flight on ``terms`` that may fly ``horizon_s``.

    >>> import shapely
    >>> from planner.core.zones import ActivePeriod
    >>> later = Obstacle("z", shapely.box(0, 0, 1, 1), active=(ActivePeriod(100.0, 200.0),))
    >>> holds(later, ZoneTerms(departure_unix_s=0.0), 60.0)
    False
    >>> holds(later, ZoneTerms(departure_unix_s=50.0), 60.0)
    True
    >>> needs = Obstacle("r", shapely.box(0, 0, 1, 1), authorization="R1")
    >>> authorised = ZoneTerms(authorizations=frozenset({"R1"}))
    >>> holds(needs, ZoneTerms(), 60.0), holds(needs, authorised, 60.0)
    (True, False)
    """
    if obstacle.authorization is not None and obstacle.authorization in terms.authorizations:
        return False
    if not obstacle.active:
        return True
    windows = (terms.window_s(period) for period in obstacle.active)
    return any(start <= horizon_s and end >= 0.0 for start, end in windows)


def holding(world: World, terms: ZoneTerms, horizon_s: float) -> np.ndarray:
    """Which of the world's zones hold for the flight (a boolean mask over its members).

    A soft zone with periods that holds at some time of the flight counts throughout it.
    """
    members = world.members
    mask = np.ones(len(members), dtype=bool)
    for index in world.ruled:
        mask[index] = holds(members[int(index)], terms, horizon_s)
    return mask


def map_for_flight(
    city: PlanningMap, terms: ZoneTerms, horizon_s: float, deadline: Deadline
) -> PlanningMap:
    """The map of ``city``'s obstacles that hold for a flight on ``terms`` (:func:`holding`).

    ``city`` itself where every obstacle holds; else the map of those, built once per set and
    kept on ``city`` (:func:`planner.problem.subsets.subset_map`).

    >>> import shapely
    >>> from planner.problem.map_build import build_map
    >>> needs = Obstacle("r", shapely.box(4, 4, 6, 6), authorization="R1")
    >>> city = build_map([needs], bounds=(0, 0, 10, 10))
    >>> map_for_flight(city, ZoneTerms(), 60.0, Deadline.never()) is city
    True
    >>> authorised = ZoneTerms(authorizations=frozenset({"R1"}))
    >>> len(map_for_flight(city, authorised, 60.0, Deadline.never()).world.obstacles)
    0
    """
    if len(city.world.ruled) == 0:
        return city
    return subset_map(city, holding(city.world, terms, horizon_s), deadline)
