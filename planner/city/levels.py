"""A city plan at a level: the flat plan across the windows, flown at the level walls leave.

A city map keeps no heights so far: its obstacles (and zones) are walls at every height, so
every level of the band has the same obstacles and the same horizontal path. Of the levels the
level choice (:mod:`planner.static.levels`) plans on a map of walls, the preferred cruise and
the band's bottom, the one whose vertical legs cost least (climbing weighed by
``config.levels.climb_weight``; the preferred on a tie) is flown, as a map of the same walls
would fly it. The vertical legs stand on the ends, which keep the clearance from every wall at
every height.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import shapely

from planner.city.citymap import CityMap
from planner.city.flights import kept_distance_m
from planner.city.plan import plan_city
from planner.city.zone_sets import left_out
from planner.core.config import PlannerConfig
from planner.core.deadline import Deadline
from planner.core.types import PlanResult
from planner.core.vehicle import UAVConfig
from planner.core.zones import ZoneTerms
from planner.problem.levels import read_endpoint
from planner.static.profile import LevelEnds, at_level, vertical_cost

__all__ = ["plan_city_at_level"]


def plan_city_at_level(
    city: CityMap,
    start: Sequence[float],
    goal: Sequence[float],
    *,
    uav: UAVConfig,
    config: PlannerConfig | None = None,
    deadline: Deadline | None = None,
    zones: ZoneTerms | None = None,
) -> PlanResult:
    """The plan in ``uav.altitude``'s band: ``start`` and ``goal`` ``(x, y)`` or ``(x, y, z)``."""
    if uav.altitude is None:
        raise ValueError("a plan at a level needs uav.altitude")
    altitude, config = uav.altitude, config or PlannerConfig()
    ends = (read_endpoint(start, "start", altitude), read_endpoint(goal, "goal", altitude))
    flat_uav = replace(uav, altitude=None)
    flat = plan_city(
        city, ends[0].xy, ends[1].xy, uav=flat_uav, config=config, deadline=deadline, zones=zones
    )
    level_ends = LevelEnds(ends[0].z_m, ends[1].z_m, altitude)

    def cost(level: float) -> float:
        return vertical_cost(level_ends, level, config.levels.climb_weight).weighed_s

    cruise = min((altitude.preferred_cruise_m, altitude.min_m), key=cost)  # the first on a tie
    left = left_out(city, zones, config.time_aware.horizon_s)
    return _walls_in_3d(city, at_level(flat, level_ends, cruise), left, config)


def _walls_in_3d(
    city: CityMap, flown: PlanResult, left: frozenset[int], config: PlannerConfig
) -> PlanResult:
    """The plan's clearance figures in 3D: every obstacle of a city is a wall at every height.

    So a level stretch is as near as in plan view (the flat plan's figures) and a vertical leg
    as near as its position; the mean and the danger share take the legs in by their metres.
    """
    level, metrics = flown.level, flown.metrics
    assert level is not None
    if not math.isfinite(metrics.min_clearance_m):
        return flown
    points, heights = flown.path.points, level.heights_m
    legs = [
        (abs(float(heights[i + 1] - heights[i])), points[i])
        for i in range(len(points) - 1)
        if np.array_equal(points[i], points[i + 1])
    ]
    near = [(up_m, kept_distance_m(city, shapely.Point(at), left)) for up_m, at in legs]
    flown_m = metrics.length_m + sum(up_m for up_m, _ in near)
    if flown_m <= 0:
        return flown
    danger_m = config.apf.danger_distance_m
    mean = metrics.mean_clearance_m * metrics.length_m + sum(u * d for u, d in near)
    danger = metrics.danger_share * metrics.length_m + sum(u for u, d in near if d < danger_m)
    measured = replace(metrics, mean_clearance_m=mean / flown_m, danger_share=danger / flown_m)
    level = replace(level, clearance_horizontal_m=metrics.min_clearance_m, nearest="beside")
    return replace(flown, metrics=measured, level=level)
