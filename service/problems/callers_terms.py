"""Planner errors restated in the caller's terms: points as sent, the map's extent in its frame.

The planner speaks local metres. On a GeoJSON map the caller speaks lon/lat, so a point error
names the point as the caller sent it, an out-of-bounds point gets the map's extent in lon/lat
(and a hint when the point looks like ``[lat, lon]``), ``goal_unreachable`` says between which
points (never grid cells), and a map too large or too complex to build gets its extent in
lon/lat. Every route that plans or builds goes through :func:`restate` or
:func:`restate_build`. A map here is anything with a :class:`MapFrame` (a
:class:`~service.maps.cache.MapEntry` is one), so the problems stay below the maps.

>>> from planner import Bounds
>>> extent_text(None, False, Bounds(0, 0, 100, 50))
'x 0..100 m, y 0..50 m'
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np

from planner import (
    Bounds,
    GoalUnreachableError,
    InvalidPointError,
    LocalFrame,
    MapSideTooLongError,
    MapTooComplexError,
    MapTooLargeError,
    PlanningError,
    PointInMarginError,
    PointInObstacleError,
    PointNotJoinedError,
    PointOutOfBoundsError,
)

__all__ = ["MapFrame", "extent_text", "lonlat_text", "map_extent_text", "restate", "restate_build"]

Point = Sequence[float]


class MapFrame(Protocol):
    """What restating needs of a map: its grid map, its georeference, the caller's frame."""

    @property
    def bounds(self) -> Bounds:
        """The map's extent in its local frame (metres)."""
        ...

    @property
    def frame(self) -> LocalFrame | None:
        """The local frame's lon/lat centre, when the map has one."""
        ...

    @property
    def geographic(self) -> bool:
        """Whether callers speak lon/lat on this map."""
        ...


def _shown(point: Point) -> str:
    return f"({float(point[0]):.7g}, {float(point[1]):.7g})"


def _extent(frame: LocalFrame | None, geographic: bool, bounds: Bounds) -> np.ndarray:
    """(min_x, min_y, max_x, max_y) in the caller's frame: lon/lat on a GeoJSON map."""
    b = bounds
    x = np.array([b.min_x, b.max_x, b.min_x, b.max_x, 0.5 * (b.min_x + b.max_x)])
    y = np.array([b.min_y, b.min_y, b.max_y, b.max_y, b.min_y])
    if geographic and frame is not None:
        lon, lat = frame.to_lonlat(x, y)
        x, y = np.asarray(lon, dtype=float), np.asarray(lat, dtype=float)
    return np.array([x.min(), y.min(), x.max(), y.max()])


def lonlat_text(box: Sequence[float]) -> str:
    """A lon/lat box ``(min_lon, min_lat, max_lon, max_lat)`` as ``lon a..b, lat c..d``."""
    min_lon, min_lat, max_lon, max_lat = (float(v) for v in box)
    return f"lon {min_lon:.6f}..{max_lon:.6f}, lat {min_lat:.6f}..{max_lat:.6f}"


def extent_text(frame: LocalFrame | None, geographic: bool, bounds: Bounds) -> str:
    """The extent as the caller reads it: ``lon a..b, lat c..d`` or ``x a..b m, y c..d m``."""
    min_x, min_y, max_x, max_y = (float(v) for v in _extent(frame, geographic, bounds))
    if geographic:
        return lonlat_text((min_x, min_y, max_x, max_y))
    return f"x {min_x:g}..{max_x:g} m, y {min_y:g}..{max_y:g} m"


def map_extent_text(entry: MapFrame) -> str:
    """The built map's extent in the caller's frame."""
    return extent_text(entry.frame, entry.geographic, entry.bounds)


def _with_message(error: PlanningError, message: str) -> PlanningError:
    """The same error (same class and data) with a new message."""
    restated = type(error).__new__(type(error), message)
    restated.__dict__.update(error.__dict__)
    restated.args = (message,)
    return restated


def _out_of_bounds(entry: MapFrame, which: str, point: Point) -> str:
    text = f"{which} {_shown(point)} is outside the map's extent {map_extent_text(entry)}"
    if entry.geographic:
        min_x, min_y, max_x, max_y = _extent(entry.frame, True, entry.bounds)
        if min_x <= point[1] <= max_x and min_y <= point[0] <= max_y:
            text += (
                "; it looks like [lat, lon]: GeoJSON points are [lon, lat], so send "
                f"[{point[1]:.7g}, {point[0]:.7g}]"
            )
    return text


def _point_message(entry: MapFrame, error: InvalidPointError, point: Point) -> str:
    if isinstance(error, PointOutOfBoundsError):
        return _out_of_bounds(entry, error.which, point)
    if isinstance(error, PointInObstacleError):
        return f"{error.which} {_shown(point)} is inside obstacle {error.obstacle_id!r}"
    if isinstance(error, PointInMarginError):
        return (
            f"{error.which} {_shown(point)} is {error.clearance_m:.2f} m from the nearest "
            f"obstacle; the UAV needs {error.required_m:g} m (its radius plus the safety "
            "distance)"
        )
    if isinstance(error, PointNotJoinedError):
        return (
            f"{error.which} {_shown(point)} keeps {error.clearance_m:.2f} m from every "
            f"obstacle ({error.required_m:g} m needed), but no straight leg that keeps "
            f"{error.required_m:g} m reaches the planning grid within {error.radius_m:g} m "
            f"at its {error.resolution_m:g} m resolution: a finer resolution would join "
            "it"
        )
    return f"{error.which} {_shown(point)} cannot be used: {error}"


def restate(entry: MapFrame, error: PlanningError, start: Point, goal: Point) -> PlanningError:
    """The error with its message in the request's frame (``start``, ``goal`` as sent).

    Errors whose message names no place (a timeout, a track) come back as they are.
    """
    if isinstance(error, InvalidPointError):
        point = start if error.which == "start" else goal
        return _with_message(error, _point_message(entry, error, point))
    if isinstance(error, GoalUnreachableError):
        return _with_message(
            error,
            f"no path keeps the required clearance from start {_shown(start)} to goal "
            f"{_shown(goal)}: the goal (or the start) is closed in by obstacles and their "
            "margins",
        )
    return error


def restate_build(error: PlanningError, extent: str, bounds: Bounds) -> PlanningError:
    """A GeoJSON map's building error with the map's extent in lon/lat (:func:`lonlat_text`).

    ``bounds`` is the local rectangle the grid would cover, for its size.
    """
    size = f"{bounds.width_m / 1e3:.3g} km by {bounds.height_m / 1e3:.3g} km"
    if isinstance(error, MapSideTooLongError):
        return _with_message(
            error,
            f"the map's extent {extent} ({size}) is longer than a city map's side of "
            f"{error.max_side_m / 1e3:g} km (max_city_side_m): send a smaller bbox",
        )
    if isinstance(error, MapTooLargeError):
        return _with_message(
            error,
            f"the map's extent {extent} ({size}) needs {error.cells} grid cells, more than the "
            f"limit of {error.max_cells}: send a smaller bbox or a coarser resolution_m",
        )
    if isinstance(error, MapTooComplexError):
        return _with_message(error, f"{error} (the map's extent is {extent}, {size})")
    return error
