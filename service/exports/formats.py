"""Write a planned path as a QGroundControl ``.plan`` or a ``QGC WPL 110`` mission.

Pure functions: numpy arrays in, plain ``dict`` or ``str`` out, ready for ``json.dumps`` or a
file. Nothing here knows HTTP; invalid input raises :class:`ValueError` whose message names the
offending argument, and the service maps it to a problem response. GeoJSON is
:mod:`service.exports.geojson`'s.

Coordinate order: the two mission formats put latitude before longitude, as MAVLink does, and
fly the same items (:mod:`service.exports.mission_items`: takeoff, speed, a waypoint or a
loiter per point, land; a wait becomes a loiter with its hold time).

Altitudes are metres above home (frame 3, MAV_FRAME_GLOBAL_RELATIVE_ALT); the speed change is a
command without a position (frame 2, MAV_FRAME_MISSION). A yaw of NaN ("keep the vehicle's yaw
mode") is written ``null`` in the ``.plan`` JSON and ``nan`` in the WPL text, as QGroundControl
writes them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy.typing as npt

from service.exports.geofence import qgc_geofence
from service.exports.inputs import lonlat
from service.exports.mission_items import (
    MAV_CMD_NAV_WAYPOINT,
    MAV_FRAME_GLOBAL,
    MissionItem,
    mission_items,
)

__all__ = ["PX4_QUADROTOR", "QGCVehicle", "qgc_plan", "qgc_wpl"]

MAV_AUTOPILOT_PX4 = 12
MAV_TYPE_QUADROTOR = 2
_QGC_ALTITUDE_MODE_RELATIVE = 1


@dataclass(frozen=True)
class QGCVehicle:
    """What a ``.plan`` is made for: MAV_AUTOPILOT and MAV_TYPE values (ArduPilot is 3)."""

    firmware_type: int = MAV_AUTOPILOT_PX4
    vehicle_type: int = MAV_TYPE_QUADROTOR


PX4_QUADROTOR = QGCVehicle()


def qgc_plan(
    lon: npt.ArrayLike,
    lat: npt.ArrayLike,
    altitude_m: float,
    speed_mps: float,
    *,
    times_s: npt.ArrayLike | None = None,
    vehicle: QGCVehicle = PX4_QUADROTOR,
    heights_m: npt.ArrayLike | None = None,
    geofence: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Return a QGroundControl ``.plan`` document (JSON-ready dict) that flies the path.

    Parameters
    ----------
    lon, lat : array_like, shape (N,)
        The path's points in WGS84 degrees. N >= 2, finite, ``|lat| <= 90``, ``|lon| <= 180``.
    altitude_m : float
        Cruise altitude above home, metres (> 0).
    speed_mps : float
        Ground speed, metres per second (> 0); also the plan's cruise and hover speed.
    times_s : array_like, shape (N,), optional
        Seconds from departure at each point; where two consecutive points share a position
        the vehicle waits there (a loiter item, see :func:`hold_times`).
    vehicle : QGCVehicle, optional
        The MAV_AUTOPILOT value the plan is made for (PX4, 12, by default; ArduPilot is 3) and
        the MAV_TYPE value (a quadrotor, 2, by default).
    heights_m : array_like, shape (N,), optional
        The height of each point above home, metres, for a plan at a level (its vertical legs
        are two points at one position): the items fly at these heights
        (:mod:`service.exports.mission_items`) instead of ``altitude_m``.
    geofence : mapping, optional
        The ``geoFence`` (:func:`service.exports.geofence.qgc_geofence`), else an empty one.

    Returns
    -------
    dict
        ``fileType`` "Plan", ``version`` 1, ``groundStation`` "QGroundControl", the
        ``geoFence``, empty ``rallyPoints``, and a ``mission`` (version 2) whose ``items`` are
        SimpleItems as laid out in the module docstring, numbered by ``doJumpId`` from 1.
        Each item's ``params`` holds latitude, longitude and altitude at positions 4, 5, 6;
        ``plannedHomePosition`` is ``[lat, lon, 0]`` of the first point.

    Raises
    ------
    ValueError
        If ``lon`` and ``lat`` differ in length, hold fewer than two points, a value is not
        finite or out of range, the altitude or speed is not positive, or ``times_s`` is
        not one finite, non-decreasing time per point.

    Examples
    --------
    >>> plan = qgc_plan([9.99, 10.0, 10.01], [53.55, 53.56, 53.55], 30.0, 5.0)
    >>> [item["command"] for item in plan["mission"]["items"]]
    [22, 178, 16, 21]
    >>> plan["mission"]["items"][2]["params"]
    [0.0, 0.0, 0.0, None, 53.56, 10.0, 30.0]
    >>> plan["mission"]["plannedHomePosition"]
    [53.55, 9.99, 0.0]

    A wait of 6 s at the middle point is a loiter item there:

    >>> lon, lat, times = [9.99, 10.0, 10.0, 10.01], [53.55, 53.56, 53.56, 53.55], [0, 5, 11, 16]
    >>> items = qgc_plan(lon, lat, 30.0, 5.0, times_s=times)["mission"]["items"]
    >>> [item["command"] for item in items], items[2]["params"][:3]
    ([22, 178, 19, 21], [6.0, 0.0, 0.0])

    A plan at a level climbs from the ground at the start and lands at the goal:

    >>> lon, lat = [9.99, 9.99, 10.0, 10.0], [53.55, 53.55, 53.56, 53.56]
    >>> items = qgc_plan(lon, lat, 30.0, 5.0, heights_m=[0, 40, 40, 0])["mission"]["items"]
    >>> [(item["command"], item["params"][6]) for item in items]
    [(22, 40.0), (178, 0.0), (16, 40.0), (21, 0.0)]
    >>> qgc_plan([9.99, 10.0], [53.55, 91.0], 30.0, 5.0)
    Traceback (most recent call last):
    ...
    ValueError: lat must lie within [-90, 90] degrees
    """
    lons, lats = lonlat(lon, lat)
    items = mission_items(lons, lats, altitude_m, speed_mps, times_s, heights_m)
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "mission": {
            "version": 2,
            "firmwareType": int(vehicle.firmware_type),
            "vehicleType": int(vehicle.vehicle_type),
            "cruiseSpeed": float(speed_mps),
            "hoverSpeed": float(speed_mps),
            "globalPlanAltitudeMode": _QGC_ALTITUDE_MODE_RELATIVE,
            "plannedHomePosition": [float(lats[0]), float(lons[0]), 0.0],
            "items": [_plan_item(item, jump_id) for jump_id, item in enumerate(items, start=1)],
        },
        "geoFence": dict(geofence) if geofence is not None else qgc_geofence(),
        "rallyPoints": {"version": 2, "points": []},
    }


def qgc_wpl(
    lon: npt.ArrayLike,
    lat: npt.ArrayLike,
    altitude_m: float,
    speed_mps: float,
    *,
    times_s: npt.ArrayLike | None = None,
    heights_m: npt.ArrayLike | None = None,
) -> str:
    """Return a MAVLink ``QGC WPL 110`` text mission that flies the path.

    The first line is ``QGC WPL 110``; each further line is one item, tab-separated:
    ``index current frame command p1 p2 p3 p4 lat lon alt autocontinue``. Index 0 is home (the
    first point at altitude 0, frame 0, current 1); the items of the module docstring follow.
    Latitude and longitude are written with 8 decimals (about 1 mm), other values with 6.

    Parameters
    ----------
    lon, lat : array_like, shape (N,)
        The path's points in WGS84 degrees. N >= 2, finite, ``|lat| <= 90``, ``|lon| <= 180``.
    altitude_m : float
        Cruise altitude above home, metres (> 0).
    speed_mps : float
        Ground speed, metres per second (> 0).
    times_s : array_like, shape (N,), optional
        Seconds from departure at each point; waits become loiter items, as in :func:`qgc_plan`.
    heights_m : array_like, shape (N,), optional
        The height of each point above home, metres, as in :func:`qgc_plan`.

    Returns
    -------
    str
        The mission text, ending with a newline.

    Raises
    ------
    ValueError
        As :func:`qgc_plan`.

    Examples
    --------
    >>> text = qgc_wpl([9.99, 10.0], [53.55, 53.56], 30.0, 5.0)
    >>> print(text)  # doctest: +NORMALIZE_WHITESPACE
    QGC WPL 110
    0  1  0  16  0.000000  0.000000  0.000000  0.000000  53.55000000  9.99000000   0.000000  1
    1  0  3  22  0.000000  0.000000  0.000000  nan       53.55000000  9.99000000  30.000000  1
    2  0  2  178 1.000000  5.000000  -1.000000 0.000000  0.00000000   0.00000000   0.000000  1
    3  0  3  21  0.000000  0.000000  0.000000  nan       53.56000000  10.00000000  0.000000  1
    >>> qgc_wpl([9.99, 10.0, 10.01], [53.55, 53.56], 30.0, 5.0)
    Traceback (most recent call last):
    ...
    ValueError: lon and lat must have the same length, got 3 and 2
    """
    lons, lats = lonlat(lon, lat)
    home = MissionItem(
        MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL, (0.0, 0.0, 0.0, 0.0, lats[0], lons[0], 0.0)
    )
    items = [home, *mission_items(lons, lats, altitude_m, speed_mps, times_s, heights_m)]
    lines = ["QGC WPL 110"]
    for index, item in enumerate(items):
        current = 1 if index == 0 else 0
        params = [f"{value:.6f}" for value in item.params[:4]]
        lat_text, lon_text = f"{item.params[4]:.8f}", f"{item.params[5]:.8f}"
        fields = [str(index), str(current), str(item.frame), str(item.command), *params]
        fields += [lat_text, lon_text, f"{item.params[6]:.6f}", "1"]
        lines.append("\t".join(fields))
    return "\n".join(lines) + "\n"


def _plan_item(item: MissionItem, jump_id: int) -> dict[str, Any]:
    """One ``SimpleItem`` of a ``.plan``; NaN params become ``null`` as QGroundControl writes."""
    entry: dict[str, Any] = {
        "type": "SimpleItem",
        "autoContinue": True,
        "command": item.command,
        "doJumpId": jump_id,
        "frame": item.frame,
        "params": [None if math.isnan(value) else value for value in item.params],
    }
    if item.has_position:
        entry["Altitude"] = item.params[6]
        entry["AltitudeMode"] = _QGC_ALTITUDE_MODE_RELATIVE
        entry["AMSLAltAboveTerrain"] = None
    return entry
