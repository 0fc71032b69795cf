"""Zones with periods as a time-aware plan takes them: each zone's own map and its windows (s).

A zone that holds only in periods is an obstacle only then. For the time-aware search
(:mod:`planner.timed`) each such zone is a :class:`TimedZone`: the map of that zone alone (on
the same grid as the map it is planned on, built once and kept there: its cells are those
within the required clearance of it, as the static rasteriser and clearance field mark them)
and its windows on the flight's clock (``ZoneTerms.window_s``, widened in time by nothing).
:func:`timed_zones` makes them; :func:`path_meets` tells, exactly up to the circumscribed
buffer of :mod:`planner.problem.zone_times`, whether a timed path comes within the clearance
of one while it holds.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from planner.core.deadline import Deadline
from planner.core.timed_path import TimedPath
from planner.core.zones import ZoneTerms
from planner.problem.maps import PlanningMap
from planner.problem.subsets import subset_map

__all__ = ["TimedZone", "near_area", "path_meets", "time_near", "timed_zones", "widened_m"]

_QUAD_SEGMENTS = 16  # the buffer's arcs: a polygon of 64 sides a circle, widened to contain it


@dataclass(frozen=True, eq=False)
class TimedZone:
    """One zone with periods for the time-aware search.

    ``index`` is its place among the map's obstacles, ``alone`` the map of it alone (same grid),
    ``windows_s`` the ``(start, end)`` seconds after departure while it holds.
    """

    index: int
    alone: PlanningMap
    windows_s: tuple[tuple[float, float], ...]

    @property
    def geometry(self) -> shapely.Geometry:
        """The zone's outline (the one obstacle of its map)."""
        return self.alone.world.obstacles[0].geometry


def timed_zones(
    city: PlanningMap, indices: Sequence[int], terms: ZoneTerms, deadline: Deadline
) -> tuple[TimedZone, ...]:
    """The zones ``indices`` (obstacles of ``city`` with periods) with their maps and windows.

    >>> import shapely
    >>> from planner.core.types import Obstacle
    >>> from planner.core.zones import ActivePeriod
    >>> from planner.problem.map_build import build_map
    >>> zone = Obstacle("z", shapely.box(4, 4, 6, 6), active=(ActivePeriod(10.0, 20.0),))
    >>> city = build_map([zone], bounds=(0, 0, 10, 10))
    >>> [found] = timed_zones(city, [0], ZoneTerms(departure_unix_s=5.0), Deadline.never())
    >>> found.windows_s, found.alone.grid == city.grid
    (((5.0, 15.0),), True)
    """
    found = []
    for index in indices:
        mask = np.zeros(len(city.world.members), dtype=bool)  # over obstacles, then soft zones
        mask[int(index)] = True
        zone = city.world.obstacles[int(index)]
        windows = tuple(terms.window_s(period) for period in zone.active)
        found.append(TimedZone(int(index), subset_map(city, mask, deadline), windows))
    return tuple(found)


def path_meets(zone: TimedZone, path: TimedPath, clearance_m: float) -> bool:
    """Whether ``path`` comes within ``clearance_m`` of the zone (in plan view) while it holds.

    >>> import shapely
    >>> from planner.core.types import Obstacle
    >>> from planner.core.zones import ActivePeriod
    >>> from planner.problem.map_build import build_map
    >>> zone = Obstacle("z", shapely.box(4, 0, 6, 10), active=(ActivePeriod(0.0, 2.0),))
    >>> city = build_map([zone], bounds=(0, 0, 10, 10))
    >>> [timed] = timed_zones(city, [0], ZoneTerms(), Deadline.never())
    >>> across = TimedPath(np.array([[1.0, 5.0], [9.0, 5.0]]), np.array([0.0, 2.0]))
    >>> late = TimedPath(np.array([[1.0, 5.0], [9.0, 5.0]]), np.array([10.0, 12.0]))
    >>> path_meets(timed, across, 1.0), path_meets(timed, late, 1.0)
    (True, False)
    """
    near = near_area(zone.geometry, clearance_m)
    points, times = path.points, path.times_s
    for i in range(len(points) - 1):
        span = time_near(near, points[i], points[i + 1], (times[i], times[i + 1]))
        if span is not None and any(
            span[0] <= end and span[1] >= start for start, end in zone.windows_s
        ):
            return True
    return False


def near_area(geometry: shapely.Geometry, clearance_m: float) -> shapely.Geometry:
    """The zone widened by a polygon that contains its true offset by ``clearance_m``."""
    return shapely.buffer(geometry, widened_m(clearance_m), quad_segs=_QUAD_SEGMENTS)


def widened_m(clearance_m: float) -> float:
    """How far a 64-sided buffer must reach to contain the true offset by ``clearance_m``."""
    return clearance_m / math.cos(math.pi / (4 * _QUAD_SEGMENTS))


def time_near(
    near: shapely.Geometry, a: np.ndarray, b: np.ndarray, times: tuple[float, float]
) -> tuple[float, float] | None:
    """When the straight motion from ``a`` to ``b`` over ``times`` is inside ``near`` (or None)."""
    t_a, t_b = float(times[0]), float(times[1])
    length = float(np.hypot(*(b - a)))
    if length == 0.0:  # a wait or a vertical leg: there the whole time, or not at all
        return (t_a, t_b) if near.intersects(shapely.Point(a)) else None
    segment = shapely.LineString([a, b])
    inside = shapely.intersection(segment, near)
    if inside.is_empty:
        return None
    along = [segment.project(shapely.Point(xy)) for xy in shapely.get_coordinates(inside)]
    first, last = min(along) / length, max(along) / length
    return (t_a + first * (t_b - t_a), t_a + last * (t_b - t_a))
