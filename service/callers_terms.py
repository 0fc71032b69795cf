"""Planner errors restated in the caller's terms: points as sent, the map's extent in its frame.

The planner speaks local metres. On a GeoJSON map the caller speaks lon/lat, so a point error
names the point as the caller sent it, an out-of-bounds point gets the map's extent in lon/lat
(and a hint when the point looks like ``[lat, lon]``), and ``goal_unreachable`` says between
which points, never grid cells.
"""

from __future__ import annotations

import numpy as np

from planner.errors import (
    GoalUnreachableError,
    InvalidPointError,
    PlanningError,
    PointInMarginError,
    PointInObstacleError,
    PointNotJoinedError,
    PointOutOfBoundsError,
)
from service.cache import MapEntry
from service.convert import from_local

__all__ = ["restate"]

Point = tuple[float, float]


def _shown(point: Point) -> str:
    return f"({point[0]:.7g}, {point[1]:.7g})"


def _extent(entry: MapEntry) -> tuple[float, float, float, float]:
    """The map's extent in the caller's frame: (min_x, min_y, max_x, max_y) or lon/lat."""
    b = entry.city.world.bounds
    corners = np.array(
        [[b.min_x, b.min_y], [b.max_x, b.min_y], [b.min_x, b.max_y], [b.max_x, b.max_y]]
    )
    shown = from_local(entry, corners)
    return (float(shown[:, 0].min()), float(shown[:, 1].min()),
            float(shown[:, 0].max()), float(shown[:, 1].max()))  # fmt: skip


def _out_of_bounds(entry: MapEntry, which: str, point: Point) -> str:
    min_x, min_y, max_x, max_y = _extent(entry)
    if entry.geographic:
        text = (f"{which} {_shown(point)} is outside the map, which spans lon {min_x:.6f} to "
                f"{max_x:.6f} and lat {min_y:.6f} to {max_y:.6f}")  # fmt: skip
        swapped_in = min_x <= point[1] <= max_x and min_y <= point[0] <= max_y
        if swapped_in:
            text += (
                "; it looks like [lat, lon]: GeoJSON points are [lon, lat], so send "
                f"[{point[1]:.7g}, {point[0]:.7g}]"
            )
        return text
    return (f"{which} {_shown(point)} is outside the map, which spans x {min_x:g} to {max_x:g} "
            f"and y {min_y:g} to {max_y:g} (metres)")  # fmt: skip


def restate(entry: MapEntry, error: PlanningError, start: Point, goal: Point) -> PlanningError:
    """The same error (same class and data) with a message in the request's frame."""
    if isinstance(error, InvalidPointError):
        point = start if error.which == "start" else goal
        if isinstance(error, PointOutOfBoundsError):
            message = _out_of_bounds(entry, error.which, point)
        elif isinstance(error, PointInObstacleError):
            message = f"{error.which} {_shown(point)} is inside obstacle {error.obstacle_id!r}"
        elif isinstance(error, PointInMarginError):
            message = (f"{error.which} {_shown(point)} is {error.clearance_m:.2f} m from the "
                       f"nearest obstacle; the UAV needs {error.required_m:g} m "
                       "(its radius plus the safety distance)")  # fmt: skip
        elif isinstance(error, PointNotJoinedError):
            message = (f"{error.which} {_shown(point)} keeps {error.clearance_m:.2f} m from "
                       f"every obstacle ({error.required_m:g} m needed), but no straight leg "
                       f"that keeps {error.required_m:g} m reaches the planning grid within "
                       f"{error.radius_m:g} m at its {error.resolution_m:g} m resolution: a "
                       "finer resolution would join it")  # fmt: skip
        else:
            message = f"{error.which} {_shown(point)} cannot be used: {error}"
    elif isinstance(error, GoalUnreachableError):
        message = (f"no path keeps the required clearance from start {_shown(start)} to goal "
                   f"{_shown(goal)}: the goal (or the start) is closed in by obstacles and "
                   "their margins")  # fmt: skip
    else:
        return error
    restated = type(error).__new__(type(error), message)  # same class and data, new message
    restated.__dict__.update(error.__dict__)
    restated.args = (message,)
    return restated
