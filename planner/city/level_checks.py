"""A city flight's checks in height: its vertical legs, the levels near it, its 3D clearance.

Each reads a small :class:`~planner.geometry.world.World` of the city's obstacles near what it
checks (found on the city's STR tree), with the grid map's own functions: the vertical legs by
:func:`planner.problem.levels.leg_check`, the levels just over a roof or under a floor by
:func:`planner.static.near_levels.levels_near`, the 3D clearance figures by
:func:`planner.geometry.profile3d.measured_in_3d`. An obstacle farther than the small world
reaches cannot change what these find (each widens its reach where it must).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely

from planner.city.citymap import CityMap
from planner.core.types import PlanResult
from planner.core.vehicle import AltitudeConfig
from planner.geometry.profile3d import measured_in_3d
from planner.geometry.world import World, polyline_of
from planner.problem.levels import Endpoint3, leg_check
from planner.static.near_levels import levels_near

__all__ = ["CityEnds", "city_measured_in_3d"]

_FIRST_REACH_M = 16.0  # the first reach of the 3D clearance's world, widened while too short


@dataclass(frozen=True)
class _Near:
    """The city's obstacles near something: their world and which of them hold for the flight."""

    world: World
    holding: np.ndarray


def _near(city: CityMap, geometry: shapely.Geometry, reach_m: float, left: frozenset[int]) -> _Near:
    """The world of the city's obstacles within ``reach_m`` of ``geometry``, in the city's order."""
    hits = np.sort(np.asarray(city.tree.query(geometry, predicate="dwithin", distance=reach_m)))
    min_x, min_y, max_x, max_y = shapely.bounds(geometry)
    box = (min_x - reach_m, min_y - reach_m, max_x + reach_m, max_y + reach_m)
    world = World.create([city.obstacles[int(i)] for i in hits], box)
    holding = np.fromiter((int(i) not in left for i in hits), bool, len(hits))
    return _Near(world, holding)


@dataclass
class CityEnds:
    """A flight's two ends on a city, with the obstacles near each (queried once, then kept).

    ``left`` are the zones that do not hold for the flight (:mod:`planner.city.zone_sets`).
    """

    city: CityMap
    ends: tuple[Endpoint3, Endpoint3]
    altitude: AltitudeConfig
    required_m: float
    left: frozenset[int] = frozenset()
    _at_ends: tuple[_Near, ...] | None = field(default=None, repr=False)

    def check_legs(self, cruise_m: float) -> None:
        """Raise unless both vertical legs to ``cruise_m`` keep the clearance (as a grid map)."""
        if self._at_ends is None:
            self._at_ends = tuple(
                _near(self.city, shapely.Point(end.xy), self.required_m, self.left)
                for end in self.ends
            )
        for end, near in zip(self.ends, self._at_ends, strict=True):
            leg_check(
                near.world,
                end,
                cruise_m,
                self.altitude.vertical_clearance_m,
                self.required_m,
                holding=near.holding,
            )

    def levels_near_line(self, near_m: float) -> set[float]:
        """The levels where the obstacles near the straight line between the ends change."""
        line = np.array([end.xy for end in self.ends])
        near = _near(self.city, polyline_of(line), near_m, self.left)
        return levels_near(near.world, line, self.altitude, near_m, near.holding)


def city_measured_in_3d(
    city: CityMap, flown: PlanResult, danger_m: float, left: frozenset[int]
) -> PlanResult:
    """A city plan at a level with its clearance figures in 3D, as a grid map's plan has them.

    :func:`planner.geometry.profile3d.measured_in_3d` on the world of the obstacles near the
    flown path that hold for the flight (all but ``left``). The least distance and the danger
    share are exact: the world reaches at least the danger distance, then the distance found
    (or doubles while none is found), up to the city's diagonal. A piece of the path whose
    nearest obstacle is farther than the reach counts in the mean at its distance within the
    world read (at least the reach), as a flat city plan's mean counts within its windows.
    """
    assert flown.level is not None  # only a plan at a level has heights
    line = polyline_of(flown.path.points)
    widest_m = math.hypot(city.bounds.width_m, city.bounds.height_m)
    reach_m = max(_FIRST_REACH_M, danger_m)
    while True:
        near = _near(city, line, reach_m, left)
        measured = measured_in_3d(flown, near.world, danger_m, near.holding)
        found_m = measured.metrics.min_clearance_m
        if found_m <= reach_m or reach_m > widest_m:
            return measured
        reach_m = found_m if math.isfinite(found_m) else 2 * reach_m
