"""Zones that hold only in periods, met in time: when a timed path is near a zone while it holds.

A plan first leaves out the zones that hold only in some periods; whether its path (in time,
and in height where it is at a level) comes within the required clearance of one of them while it
holds, that zone is put back and the plan made again (:mod:`planner.problem.zone_plans`, which
may also wait a zone out). A soft zone with periods is no obstacle to be met: it costs the
whole flight where it holds at some time of it (:mod:`planner.problem.zones`).

Near is exact up to a circumscribed buffer: the zone's outline widened by a polygon that
contains the true offset by the clearance, so a path is never judged clear when it is not.
:func:`zones_near_flight` asks the same of every no-fly zone (one without periods holds
throughout): which a finished plan passes near while they hold, in its heights;
:func:`zones_crossed` which zones with periods a plan moved in time (a fleet's ground delay)
now crosses while they hold.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from planner.core.types import Obstacle, ObstacleKind, PlanResult
from planner.core.zones import ZoneTerms
from planner.geometry.world import World
from planner.problem.zone_windows import near_area, time_near, widened_m

__all__ = [
    "ZoneClearance",
    "timed_mask",
    "zones_crossed",
    "zones_met",
    "zones_near_flight",
]

_KEPT_TOLERANCE_M = 1e-6  # a path this close to its clearance from a zone keeps it


@dataclass(frozen=True)
class ZoneClearance:
    """What a flight keeps from a zone: horizontally (m) and, at a level, vertically (m)."""

    horizontal_m: float
    vertical_m: float


def zones_met(
    world: World,
    result: PlanResult,
    candidates: np.ndarray,
    terms: ZoneTerms,
    clearance: ZoneClearance,
) -> list[int]:
    """The candidates (indices into the world's obstacles) the plan comes near while they hold."""
    return _met(world.members, result, candidates, terms, clearance)


def zones_crossed(
    members: Sequence[Obstacle],
    ruled: Iterable[int],
    result: PlanResult,
    terms: ZoneTerms,
    clearance: ZoneClearance,
) -> list[int]:
    """The zones with periods the plan crosses while they hold for it (indices, ascending).

    ``ruled`` are the indices into ``members`` of the zones with periods or an authorisation
    (a :class:`~planner.geometry.world.World`'s ``members`` and ``ruled``, or a city's
    ``obstacles`` and ``ruled``). Crossed: passed closer in plan view than
    ``clearance.horizontal_m`` (a zone the path keeps its clearance from was planned round);
    then met near it in time (and in height at a level) as :func:`zones_met` says. A zone
    whose authorisation the flight holds is never crossed.
    """
    points = result.path.points
    line = shapely.LineString(points) if len(points) > 1 else shapely.Point(points[0])
    crossing = [
        int(index)
        for index in ruled
        if _timed(members[int(index)])
        and members[int(index)].authorization not in terms.authorizations
        and shapely.distance(line, members[int(index)].geometry)
        < clearance.horizontal_m - _KEPT_TOLERANCE_M
    ]
    return _met(members, result, np.asarray(crossing, dtype=int), terms, clearance)


def timed_mask(world: World, holding: np.ndarray) -> np.ndarray:
    """Of the members ``holding`` keeps, those met in time: the hard zones with periods."""
    members = world.members
    timed = np.zeros_like(holding)
    timed[world.ruled] = [_timed(members[int(i)]) for i in world.ruled]
    return timed & holding


def _timed(zone: Obstacle) -> bool:
    """Whether a zone is met in time: a hard zone with periods (a soft one costs throughout)."""
    return bool(zone.active) and not zone.is_soft


def zones_near_flight(
    obstacles: Sequence[Obstacle],
    tree: shapely.STRtree,
    result: PlanResult,
    terms: ZoneTerms,
    clearance: ZoneClearance,
) -> list[int]:
    """The no-fly zones the plan comes within ``clearance`` of while they hold, in its heights.

    ``obstacles`` and ``tree`` are a map's (a :class:`~planner.geometry.world.World`'s, or a
    city's: the tree indexes the obstacles in order). A zone whose authorisation the flight
    holds is left out; one without periods holds throughout; a plan at a level meets only
    the zones its heights reach (give ``clearance.vertical_m``), a flat plan every zone near.
    Indices into ``obstacles``, ascending.
    """
    points = result.path.points
    line = shapely.LineString(points) if len(points) > 1 else shapely.Point(points[0])
    reach = widened_m(clearance.horizontal_m)
    near = np.sort(np.asarray(tree.query(line, predicate="dwithin", distance=reach), dtype=int))
    zones = [
        int(index)
        for index in near
        if obstacles[int(index)].kind is ObstacleKind.NO_FLY
        and obstacles[int(index)].authorization not in terms.authorizations
    ]
    return _met(obstacles, result, np.asarray(zones, dtype=int), terms, clearance)


def _met(
    obstacles: Sequence[Obstacle],
    result: PlanResult,
    candidates: np.ndarray,
    terms: ZoneTerms,
    clearance: ZoneClearance,
) -> list[int]:
    heights = result.level.heights_m if result.level is not None else None
    return [
        int(index)
        for index in candidates
        if _meets(obstacles[int(index)], result, heights, terms, clearance)
    ]


def _meets(
    zone: Obstacle,
    result: PlanResult,
    heights: np.ndarray | None,
    terms: ZoneTerms,
    clearance: ZoneClearance,
) -> bool:
    windows = [terms.window_s(period) for period in zone.active] or [(-math.inf, math.inf)]
    near = near_area(zone.geometry, clearance.horizontal_m)
    points, times = result.path.points, result.path.times_s
    for i in range(len(points) - 1):
        span = time_near(near, points[i], points[i + 1], (times[i], times[i + 1]))
        if span is None:
            continue
        if heights is not None:
            span = _time_in_band(
                zone,
                (heights[i], heights[i + 1]),
                (times[i], times[i + 1]),
                span,
                clearance.vertical_m,
            )
            if span is None:
                continue
        if any(span[0] <= end and span[1] >= start for start, end in windows):
            return True
    return False


def _time_in_band(
    zone: Obstacle,
    heights: tuple[float, float],
    times: tuple[float, float],
    span: tuple[float, float],
    vertical_m: float,
) -> tuple[float, float] | None:
    """The part of ``span`` when the UAV's height (linear over ``times``) reaches the zone."""
    low, high = zone.base_m - vertical_m, zone.top_m + vertical_m
    z_a, z_b = float(heights[0]), float(heights[1])
    t_a, t_b = float(times[0]), float(times[1])
    if z_a == z_b or t_b == t_a:
        return span if low < z_a < high else None
    rate = (z_b - z_a) / (t_b - t_a)
    t_low, t_high = sorted((t_a + (low - z_a) / rate, t_a + (high - z_a) / rate))
    start, end = max(span[0], t_low), min(span[1], t_high)
    return (start, end) if start <= end else None
