"""A city plan at a level: planned across the windows round what reaches the level, one level.

On a city with heights (a building's top or underside, a zone's floor or ceiling) a level's plan
is :func:`planner.city.plan.plan_city` on the obstacles that reach it
(:mod:`planner.city.reach`: its coarse level and windows of those alone), so it flies over a low
shed and round a tower as a grid map's level does. The levels tried: the preferred cruise, then
the band's bottom and the levels just over a roof or under a floor near the straight line
between the ends, cheapest climb first; at most ``config.levels.max_levels`` sets of obstacles
are planned (a level of a set already planned reuses its plan), none whose climb and descent
with the straight line already cost more than the best plan so far. The cost is the grid
map's (:mod:`planner.static.levels`): horizontal flight time, climbing weighed by
``config.levels.climb_weight``, descending time. A level whose vertical legs pass too close to
what the ends stand in or under, or whose plan fails, is passed over; where every level fails,
the first error (the preferred level's, if it was tried) is raised. Once a plan is kept,
another set of obstacles is planned only while the deadline leaves at least the time the
slowest set took (its windows are built within the same deadline and window cache): the plan
kept is not lost to the deadline. A city flight keeps one level: no change of level.

A city without heights plans as before: its obstacles are walls at every height, every level
has the same plan, so the one flat plan is flown at the preferred cruise or the band's bottom,
whichever costs less (the preferred on a tie), as a map of the same walls would fly it.

The clearance figures are in 3D, as a grid map's plan at a level has them: exact to what the
obstacles near the flown path are from underside to top
(:func:`planner.city.level_checks.city_measured_in_3d`); among walls, the flat plan's with each
vertical leg at its position's distance.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import shapely

from planner.city.citymap import CityMap
from planner.city.flights import kept_distance_m
from planner.city.level_checks import CityEnds, city_measured_in_3d
from planner.city.plan import plan_city
from planner.city.reach import level_cut
from planner.city.zone_sets import left_out
from planner.core.config import PlannerConfig
from planner.core.deadline import Deadline
from planner.core.errors import PlanningCancelledError, PlanningError, PlanningTimeoutError
from planner.core.types import PlanResult, PlanStatus
from planner.core.vehicle import UAVConfig
from planner.core.zones import ZoneTerms
from planner.problem.levels import read_endpoint
from planner.static.profile import LevelEnds, at_level, vertical_cost

__all__ = ["plan_city_at_level"]


@dataclass(frozen=True)
class _Flight:
    """What every level's plan of one flight shares."""

    city: CityMap
    uav: UAVConfig
    config: PlannerConfig
    deadline: Deadline
    zones: ZoneTerms | None
    level_ends: LevelEnds

    def weighed_s(self, cruise_m: float) -> float:
        """The vertical legs' cost at ``cruise_m``, climbing weighed."""
        weight = self.config.levels.climb_weight
        return vertical_cost(self.level_ends, cruise_m, weight).weighed_s


@dataclass
class _Choice:
    """The levels' plans by set of obstacles (None: failed), the best so far, the first error."""

    plans: dict[bytes, PlanResult | None] = field(default_factory=dict)
    best: tuple[float, float, PlanResult] | None = None  # cost, level, plan
    fallback: tuple[float, float, PlanResult] | None = None  # the first that stopped short
    first_error: PlanningError | None = None
    slowest_s: float = 0.0  # the longest a set's plan took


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
    deadline = deadline if deadline is not None else Deadline.after(config.deadline_s)
    ends = (read_endpoint(start, "start", altitude), read_endpoint(goal, "goal", altitude))
    level_ends = LevelEnds(ends[0].z_m, ends[1].z_m, altitude)
    flight = _Flight(city, replace(uav, altitude=None), config, deadline, zones, level_ends)
    if not city.has_heights:
        return _among_walls(flight, ends[0].xy, ends[1].xy)
    left = left_out(city, zones, config.time_aware.horizon_s)
    checks = CityEnds(city, ends, altitude, uav.required_clearance_m, left)
    choice = _Choice()
    straight_s = math.dist(ends[0].xy, ends[1].xy) / uav.speed_mps
    for cruise in _levels(flight, checks):
        deadline.check("levels")
        if len(choice.plans) >= config.levels.max_levels:
            break
        if choice.best is not None and deadline.remaining_s() < choice.slowest_s:
            break  # another set's plan would likely miss the deadline: keep the best
        if choice.best is not None and straight_s + flight.weighed_s(cruise) >= choice.best[0]:
            continue
        _try_level(flight, checks, choice, cruise)
    kept = choice.best or choice.fallback
    if kept is None:
        assert choice.first_error is not None  # the preferred level was tried and failed
        raise choice.first_error
    _, cruise, flat = kept
    return _flown(flight, flat, cruise, left)


def _levels(flight: _Flight, checks: CityEnds) -> list[float]:
    """The preferred cruise, then the band's bottom and the levels near the line, cheapest first."""
    altitude = checks.altitude
    preferred = altitude.preferred_cruise_m
    near = checks.levels_near_line(flight.config.levels.near_m) | {altitude.min_m}
    others = sorted(near - {preferred}, key=lambda level: (flight.weighed_s(level), level))
    return [preferred, *others]


def _try_level(flight: _Flight, checks: CityEnds, choice: _Choice, cruise: float) -> None:
    """Plan ``cruise`` (or reuse the plan of its set of obstacles) and keep it if it is best."""
    city, altitude = flight.city, checks.altitude
    cut = level_cut(city.bases_m, city.tops_m, cruise, altitude.vertical_clearance_m)
    key = b"" if cut is None else cut.key
    try:
        checks.check_legs(cruise)
        if key not in choice.plans:
            choice.plans[key] = None  # a failure below leaves it so
            started = time.perf_counter()
            choice.plans[key] = plan_city(
                city,
                checks.ends[0].xy,
                checks.ends[1].xy,
                uav=flight.uav,
                config=flight.config,
                deadline=flight.deadline,
                zones=flight.zones,
                level=cut,
            )
            choice.slowest_s = max(choice.slowest_s, time.perf_counter() - started)
    except (PlanningTimeoutError, PlanningCancelledError):
        raise
    except PlanningError as error:
        choice.first_error = choice.first_error or error
        return
    flat = choice.plans[key]
    if flat is None:
        return
    cost = flat.metrics.length_m / flight.uav.speed_mps + flight.weighed_s(cruise)
    if flat.status is not PlanStatus.REACHED:
        choice.fallback = choice.fallback or (cost, cruise, flat)
    elif choice.best is None or cost < choice.best[0]:
        choice.best = (cost, cruise, flat)


def _flown(flight: _Flight, flat: PlanResult, cruise_m: float, left: frozenset[int]) -> PlanResult:
    """The horizontal plan flown at ``cruise_m``, its clearance figures in 3D."""
    flown = at_level(flat, flight.level_ends, cruise_m)
    danger_m = flight.config.apf.danger_distance_m
    return city_measured_in_3d(flight.city, flown, danger_m, left)


def _among_walls(
    flight: _Flight, start: tuple[float, float], goal: tuple[float, float]
) -> PlanResult:
    """A city without heights: the one flat plan, at the level whose vertical legs cost least."""
    flat = plan_city(
        flight.city,
        start,
        goal,
        uav=flight.uav,
        config=flight.config,
        deadline=flight.deadline,
        zones=flight.zones,
    )
    altitude = flight.level_ends.altitude
    cruise = min((altitude.preferred_cruise_m, altitude.min_m), key=flight.weighed_s)
    left = left_out(flight.city, flight.zones, flight.config.time_aware.horizon_s)
    return _walls_in_3d(flight, at_level(flat, flight.level_ends, cruise), left)


def _walls_in_3d(flight: _Flight, flown: PlanResult, left: frozenset[int]) -> PlanResult:
    """The plan's clearance figures in 3D where every obstacle is a wall at every height.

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
    near = [(up_m, kept_distance_m(flight.city, shapely.Point(at), left)) for up_m, at in legs]
    flown_m = metrics.length_m + sum(up_m for up_m, _ in near)
    if flown_m <= 0:
        return flown
    danger_m = flight.config.apf.danger_distance_m
    mean = metrics.mean_clearance_m * metrics.length_m + sum(u * d for u, d in near)
    danger = metrics.danger_share * metrics.length_m + sum(u for u, d in near if d < danger_m)
    measured = replace(metrics, mean_clearance_m=mean / flown_m, danger_share=danger / flown_m)
    level = replace(level, clearance_horizontal_m=metrics.min_clearance_m, nearest="beside")
    return replace(flown, metrics=measured, level=level)
