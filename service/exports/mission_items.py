"""The MAVLink mission items a planned path flies: takeoff, speed, waypoints or loiters, land.

Every mission format (:mod:`service.exports.formats`) writes the same items::

    takeoff  (MAV_CMD_NAV_TAKEOFF, 22)      at the first point, climbing to altitude_m
    speed    (MAV_CMD_DO_CHANGE_SPEED, 178) ground speed speed_mps from then on
    waypoint (MAV_CMD_NAV_WAYPOINT, 16)     at every point between the first and the last
    loiter   (MAV_CMD_NAV_LOITER_TIME, 19)  instead of a waypoint where the plan waits:
                                            fly there and hold param1 seconds
    land     (MAV_CMD_NAV_LAND, 21)         at the last point

A wait is two consecutive points at one position with different times (how the planner writes
"hover here for 6 s, then cross"). Given ``times_s``, each such run folds into one point with a
hold time: a loiter item there (after the takeoff for a wait at the start, before the landing for
one at the goal). Without ``times_s`` every point is a plain waypoint. Altitudes are metres above
home (frame 3, MAV_FRAME_GLOBAL_RELATIVE_ALT); the speed change is a command without a position
(frame 2, MAV_FRAME_MISSION).

A flat plan flies every item at one altitude. A plan at a level gives each point its height
(``heights_m``, above ground: above home where the ground is level): the take-off climbs to the
top of the start's vertical leg (or, for a start in the air, to the start's height), each
waypoint is at its point's height, and the flight lands at a goal on the ground (a goal in the
air is its last waypoint, at its height). A point's run of waits is a run at one position and
height.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from service.exports.inputs import check_finite, positive, vector

__all__ = ["MissionItem", "held_points", "hold_times", "mission_items"]

MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_NAV_LOITER_TIME = 19
MAV_CMD_NAV_LAND = 21
MAV_CMD_NAV_TAKEOFF = 22
MAV_CMD_DO_CHANGE_SPEED = 178
MAV_FRAME_GLOBAL = 0
MAV_FRAME_MISSION = 2
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3
_SPEED_TYPE_GROUND = 1.0
_THROTTLE_UNCHANGED = -1.0
_YAW_UNCHANGED = math.nan
_SAME_POSITION_DEG = 1e-9  # about 0.1 mm: two points this close are one position (a wait)


class MissionItem(NamedTuple):
    """One MAVLink mission item: command, frame and its seven params (lat, lon, alt last)."""

    command: int
    frame: int
    params: tuple[float, float, float, float, float, float, float]

    @property
    def has_position(self) -> bool:
        """Whether the item is at a place (every item but the speed change)."""
        return self.frame != MAV_FRAME_MISSION


def hold_times(
    lon: npt.ArrayLike, lat: npt.ArrayLike, times_s: npt.ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fold each run of consecutive points at one position into one point with a hold time.

    Returns the kept longitudes, latitudes and the seconds to hold at each (0 for a plain
    waypoint). Points closer than about 0.1 mm (1e-9 degrees) are one position.

    >>> lon, lat, hold = hold_times([1, 2, 2, 2, 3], [5, 6, 6, 6, 7], [0, 1, 4, 5.5, 7])
    >>> lon.tolist(), lat.tolist(), hold.tolist()
    ([1.0, 2.0, 3.0], [5.0, 6.0, 7.0], [0.0, 4.5, 0.0])
    """
    lons = vector(lon, "lon")
    kept_lon, kept_lat, _, hold = held_points(lon, lat, np.zeros(len(lons)), times_s)
    return kept_lon, kept_lat, hold


def held_points(
    lon: npt.ArrayLike, lat: npt.ArrayLike, heights_m: npt.ArrayLike, times_s: npt.ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """As :func:`hold_times` for points with heights: a run at one position and one height.

    Returns the kept longitudes, latitudes, heights and hold times. A vertical leg (one
    position, two heights) is two points.

    >>> heights, times = [0, 30, 30, 30], [0, 10, 12, 20]
    >>> lon, lat, z, hold = held_points([1, 1, 1, 2], [5, 5, 5, 6], heights, times)
    >>> z.tolist(), hold.tolist()
    ([0.0, 30.0, 30.0], [0.0, 2.0, 0.0])
    """
    lons, lats = vector(lon, "lon"), vector(lat, "lat")
    heights, times = vector(heights_m, "heights_m"), vector(times_s, "times_s")
    if len(times) != len(lons) or len(lats) != len(lons) or len(heights) != len(lons):
        raise ValueError(f"times_s must have one time per point: {len(times)} for {len(lons)}")
    check_finite(times, "times_s")
    check_finite(heights, "heights_m")
    if np.any(np.diff(times) < 0):
        raise ValueError("times_s must be non-decreasing")
    steps = np.hypot(np.diff(lons), np.diff(lats))
    same = np.concatenate([[False], (steps <= _SAME_POSITION_DEG) & (np.diff(heights) == 0)])
    run = np.cumsum(~same) - 1  # index of the kept point each point folds into
    kept = ~same
    hold = np.zeros(int(kept.sum()))
    np.add.at(hold, run[1:][same[1:]], np.diff(times)[same[1:]])
    return lons[kept], lats[kept], heights[kept], hold


def mission_items(
    lons: np.ndarray,
    lats: np.ndarray,
    altitude_m: float,
    speed_mps: float,
    times_s: npt.ArrayLike | None,
    heights_m: npt.ArrayLike | None = None,
) -> list[MissionItem]:
    """Takeoff at the first point, a speed change, waypoints (or loiters) between, land.

    With ``heights_m`` each at its point's height (the module docstring), else at ``altitude_m``.
    """
    altitude = positive(altitude_m, "altitude_m")
    speed = positive(speed_mps, "speed_mps")
    if heights_m is not None:
        return _items_at_heights(lons, lats, heights_m, speed, times_s)
    hold = np.zeros(len(lons))
    if times_s is not None:
        lons, lats, hold = hold_times(lons, lats, times_s)
        if len(lons) < 2:  # the whole plan is one wait: take off, hold, land where it began
            lons, lats, hold = np.repeat(lons, 2), np.repeat(lats, 2), np.append(hold, 0.0)
    points = list(zip(lats.tolist(), lons.tolist(), hold.tolist(), strict=True))
    first_lat, first_lon, first_hold = points[0]
    last_lat, last_lon, last_hold = points[-1]
    yaw = _YAW_UNCHANGED
    relative = MAV_FRAME_GLOBAL_RELATIVE_ALT

    def visit(y: float, x: float, hold_s: float) -> MissionItem:
        if hold_s > 0:
            return MissionItem(
                MAV_CMD_NAV_LOITER_TIME, relative, (hold_s, 0.0, 0.0, yaw, y, x, altitude)
            )
        return MissionItem(MAV_CMD_NAV_WAYPOINT, relative, (0.0, 0.0, 0.0, yaw, y, x, altitude))

    takeoff = (0.0, 0.0, 0.0, yaw, first_lat, first_lon, altitude)
    change_speed = (_SPEED_TYPE_GROUND, speed, _THROTTLE_UNCHANGED, 0.0, 0.0, 0.0, 0.0)
    start_wait = [visit(first_lat, first_lon, first_hold)] if first_hold > 0 else []
    goal_wait = [visit(last_lat, last_lon, last_hold)] if last_hold > 0 else []
    return [
        MissionItem(MAV_CMD_NAV_TAKEOFF, relative, takeoff),
        MissionItem(MAV_CMD_DO_CHANGE_SPEED, MAV_FRAME_MISSION, change_speed),
        *start_wait,
        *(visit(y, x, hold_s) for y, x, hold_s in points[1:-1]),
        *goal_wait,
        MissionItem(MAV_CMD_NAV_LAND, relative, (0.0, 0.0, 0.0, yaw, last_lat, last_lon, 0.0)),
    ]


class _Stop(NamedTuple):
    """A point of a plan at a level: where, how high (m above home), how long it holds (s)."""

    lat: float
    lon: float
    z: float
    hold_s: float

    def item(self) -> MissionItem:
        """A waypoint there, or a loiter where it holds."""
        command = MAV_CMD_NAV_LOITER_TIME if self.hold_s > 0 else MAV_CMD_NAV_WAYPOINT
        params = (self.hold_s, 0.0, 0.0, _YAW_UNCHANGED, self.lat, self.lon, self.z)
        return MissionItem(command, MAV_FRAME_GLOBAL_RELATIVE_ALT, params)

    def above(self, other: _Stop) -> bool:
        """Whether it is at the other's position (a vertical leg between them)."""
        return math.hypot(self.lat - other.lat, self.lon - other.lon) <= _SAME_POSITION_DEG


def _items_at_heights(
    lons: np.ndarray,
    lats: np.ndarray,
    heights_m: npt.ArrayLike,
    speed: float,
    times_s: npt.ArrayLike | None,
) -> list[MissionItem]:
    """The items of a plan at a level: takeoff up the start's leg, waypoints at their heights."""
    times = np.zeros(len(lons)) if times_s is None else times_s
    lons, lats, heights, hold = held_points(lons, lats, heights_m, times)
    columns = (lats.tolist(), lons.tolist(), heights.tolist(), hold.tolist())
    stops = [_Stop(*values) for values in zip(*columns, strict=True)]
    first, rest = stops[0], stops[1:]
    takeoff_m = first.z
    if first.z == 0 and rest:  # on the ground: the takeoff climbs the start's vertical leg
        takeoff_m = rest[0].z
        if rest[0].above(first) and rest[0].hold_s == 0 and len(rest) > 1:
            rest = rest[1:]  # the top of the leg is where the takeoff ends
    lands = bool(rest) and rest[-1].z == 0
    relative, yaw = MAV_FRAME_GLOBAL_RELATIVE_ALT, _YAW_UNCHANGED
    change_speed = (_SPEED_TYPE_GROUND, speed, _THROTTLE_UNCHANGED, 0.0, 0.0, 0.0, 0.0)
    items = [
        MissionItem(
            MAV_CMD_NAV_TAKEOFF, relative, (0.0, 0.0, 0.0, yaw, first.lat, first.lon, takeoff_m)
        ),
        MissionItem(MAV_CMD_DO_CHANGE_SPEED, MAV_FRAME_MISSION, change_speed),
    ]
    if first.z > 0 and first.hold_s > 0:  # a start in the air that waits first
        items.append(first.item())
    items.extend(stop.item() for stop in (rest[:-1] if lands else rest))
    if lands:
        goal = rest[-1]
        items.append(
            MissionItem(MAV_CMD_NAV_LAND, relative, (0.0, 0.0, 0.0, yaw, goal.lat, goal.lon, 0.0))
        )
    return items
