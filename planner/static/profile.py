"""A horizontal plan flown at a level: the vertical legs at its ends, its times and its metrics.

The UAV climbs (or descends) straight up at the start from the start's height to the level,
flies the horizontal path at the level at its speed, and at the goal descends (or climbs) to
the goal's height. A vertical leg is two waypoints at one position; a leg of no height is
left out. A plan that stops short of the goal (``apf`` in a local minimum) has no leg there.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from planner.core.timed_path import TimedPath
from planner.core.types import FlightLevel, PlanResult
from planner.core.vehicle import AltitudeConfig

__all__ = ["LevelEnds", "VerticalCost", "at_level", "vertical_cost"]


@dataclass(frozen=True)
class LevelEnds:
    """The heights a flight starts and ends at (m above ground), and its vertical envelope."""

    start_m: float
    goal_m: float
    altitude: AltitudeConfig


@dataclass(frozen=True)
class VerticalCost:
    """The vertical legs of a flight at one level: metres up and down, seconds, weighed seconds.

    ``weighed_s`` counts the climbing seconds ``climb_weight`` times.
    """

    climb_m: float
    descent_m: float
    seconds: float
    weighed_s: float


def vertical_cost(
    ends: LevelEnds, cruise_m: float, climb_weight: float, to_goal: bool = True
) -> VerticalCost:
    """The vertical legs from the start's height to ``cruise_m`` and (``to_goal``) down again.

    >>> ends = LevelEnds(0.0, 0.0, AltitudeConfig())
    >>> vertical_cost(ends, 30.0, 2.0)
    VerticalCost(climb_m=30.0, descent_m=30.0, seconds=30.0, weighed_s=40.0)
    """
    legs = [(ends.start_m, cruise_m)] + ([(cruise_m, ends.goal_m)] if to_goal else [])
    climb = sum(max(b - a, 0.0) for a, b in legs)
    descent = sum(max(a - b, 0.0) for a, b in legs)
    climb_s, descent_s = climb / ends.altitude.climb_mps, descent / ends.altitude.descent_mps
    return VerticalCost(climb, descent, climb_s + descent_s, climb_weight * climb_s + descent_s)


def at_level(result: PlanResult, ends: LevelEnds, cruise_m: float) -> PlanResult:
    """The horizontal plan ``result`` flown at ``cruise_m``, with its vertical legs timed.

    >>> from planner.core.types import Metrics, PlanStatus
    >>> flat = TimedPath.flown(np.array([[0.0, 0.0], [40.0, 0.0]]), 4.0)
    >>> metrics = Metrics(40.0, 5.0, 5.0, 2, 0.0, 10.0, 1.0, 0)
    >>> flown = at_level(PlanResult(flat, metrics, PlanStatus.REACHED, "astar"),
    ...                  LevelEnds(0.0, 0.0, AltitudeConfig()), 30.0)
    >>> flown.path.times_s.tolist(), flown.level.heights_m.tolist()
    ([0.0, 10.0, 20.0, 40.0], [0.0, 30.0, 30.0, 0.0])
    >>> flown.metrics.flight_time_s, flown.metrics.arrival_s, flown.metrics.waypoint_count
    (40.0, 40.0, 4)
    """
    altitude, path = ends.altitude, result.path
    up_s = altitude.vertical_s(ends.start_m, cruise_m)
    points, times = [path.points], [path.times_s + up_s]
    heights = [np.full(len(path.points), cruise_m)]
    if ends.start_m != cruise_m:
        points.insert(0, path.points[:1])
        times.insert(0, np.zeros(1))
        heights.insert(0, np.array([ends.start_m]))
    end_s = float(times[-1][-1])
    if result.reached and ends.goal_m != cruise_m:
        points.append(path.points[-1:])
        times.append(np.array([end_s + altitude.vertical_s(cruise_m, ends.goal_m)]))
        heights.append(np.array([ends.goal_m]))
    flown = TimedPath(np.concatenate(points), np.concatenate(times))
    cost = vertical_cost(ends, cruise_m, 1.0, to_goal=result.reached)
    level = FlightLevel(
        cruise_m, np.concatenate(heights), cost.climb_m, cost.descent_m, cost.seconds
    )
    metrics = replace(
        result.metrics,
        flight_time_s=result.metrics.flight_time_s + cost.seconds,
        arrival_s=flown.end_s,
        waypoint_count=len(flown.points),
    )
    return replace(result, path=flown, metrics=metrics, level=level)
