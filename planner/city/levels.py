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

from planner.city.citymap import CityMap
from planner.city.plan import plan_city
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
    flown = at_level(flat, level_ends, cruise)
    # every obstacle of a city is a wall at every height: in 3D as near as beside
    clearance_m = flat.metrics.min_clearance_m
    nearest = "beside" if math.isfinite(clearance_m) else None
    assert flown.level is not None
    level = replace(flown.level, clearance_3d_m=clearance_m, nearest=nearest)
    return replace(flown, level=level)
