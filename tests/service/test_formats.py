"""QGroundControl .plan and QGC WPL 110 output, on a tiny hand-made path."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from pymavlink import mavwp

from service.exports.formats import QGCVehicle, qgc_plan, qgc_wpl
from tests.service.mission_paths import (
    ALTITUDE_M,
    LAND,
    LAT,
    LON,
    SPEED,
    SPEED_MPS,
    TAKEOFF,
    WAYPOINT,
)

# --- QGroundControl .plan --------------------------------------------------------------------


def test_qgc_plan_exact_structure() -> None:
    plan = qgc_plan(LON, LAT, ALTITUDE_M, SPEED_MPS)
    position = {"Altitude": 30.0, "AltitudeMode": 1, "AMSLAltAboveTerrain": None}
    nan = None
    assert plan == {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "mission": {
            "version": 2,
            "firmwareType": 12,
            "vehicleType": 2,
            "cruiseSpeed": 5.0,
            "hoverSpeed": 5.0,
            "globalPlanAltitudeMode": 1,
            "plannedHomePosition": [53.55, 9.99, 0.0],
            "items": [
                {
                    "type": "SimpleItem",
                    "autoContinue": True,
                    "command": TAKEOFF,
                    "doJumpId": 1,
                    "frame": 3,
                    "params": [0.0, 0.0, 0.0, nan, 53.55, 9.99, 30.0],
                    **position,
                },
                {
                    "type": "SimpleItem",
                    "autoContinue": True,
                    "command": SPEED,
                    "doJumpId": 2,
                    "frame": 2,
                    "params": [1.0, 5.0, -1.0, 0.0, 0.0, 0.0, 0.0],
                },
                {
                    "type": "SimpleItem",
                    "autoContinue": True,
                    "command": WAYPOINT,
                    "doJumpId": 3,
                    "frame": 3,
                    "params": [0.0, 0.0, 0.0, nan, 53.56, 10.0, 30.0],
                    **position,
                },
                {
                    "type": "SimpleItem",
                    "autoContinue": True,
                    "command": LAND,
                    "doJumpId": 4,
                    "frame": 3,
                    "params": [0.0, 0.0, 0.0, nan, 53.555, 10.01, 0.0],
                    "Altitude": 0.0,
                    "AltitudeMode": 1,
                    "AMSLAltAboveTerrain": None,
                },
            ],
        },
        "geoFence": {"version": 2, "circles": [], "polygons": []},
        "rallyPoints": {"version": 2, "points": []},
    }


def test_qgc_plan_lat_lon_order_and_command_sequence_on_a_longer_path() -> None:
    lon = np.linspace(9.9, 10.0, 6)
    lat = np.linspace(53.5, 53.6, 6)
    items = qgc_plan(lon, lat, 45.0, 8.0)["mission"]["items"]
    assert [item["command"] for item in items] == [TAKEOFF, SPEED] + [WAYPOINT] * 4 + [LAND]
    flown = [item for item in items if item["command"] != SPEED]
    assert [item["params"][4] for item in flown] == lat.tolist()
    assert [item["params"][5] for item in flown] == lon.tolist()
    assert [item["params"][6] for item in flown] == [45.0] * 5 + [0.0]
    assert [item["doJumpId"] for item in items] == list(range(1, 8))


def test_qgc_plan_is_strict_json_and_takes_firmware() -> None:
    plan = qgc_plan(
        LON, LAT, ALTITUDE_M, SPEED_MPS, vehicle=QGCVehicle(firmware_type=3, vehicle_type=13)
    )
    assert plan["mission"]["firmwareType"] == 3
    assert plan["mission"]["vehicleType"] == 13
    assert json.loads(json.dumps(plan, allow_nan=False)) == plan


# --- QGC WPL 110 -----------------------------------------------------------------------------


def test_qgc_wpl_exact_text() -> None:
    text = qgc_wpl(LON, LAT, ALTITUDE_M, SPEED_MPS)
    rows = [line.split("\t") for line in text.splitlines()[1:]]
    assert text.splitlines()[0] == "QGC WPL 110"
    assert text.endswith("\n")
    expected = """
        0 1 0 16  0.000000 0.000000 0.000000  0.000000 53.55000000 9.99000000  0.000000  1
        1 0 3 22  0.000000 0.000000 0.000000  nan      53.55000000 9.99000000  30.000000 1
        2 0 2 178 1.000000 5.000000 -1.000000 0.000000 0.00000000  0.00000000  0.000000  1
        3 0 3 16  0.000000 0.000000 0.000000  nan      53.56000000 10.00000000 30.000000 1
        4 0 3 21  0.000000 0.000000 0.000000  nan      53.55500000 10.01000000 0.000000  1
    """
    assert rows == [line.split() for line in expected.strip().splitlines()]


def test_qgc_wpl_loads_with_pymavlink(tmp_path: Path) -> None:
    lon = np.array([9.987654321, 9.99, 10.0, 10.012345678])
    lat = np.array([53.543210987, 53.55, 53.56, 53.567890123])
    path = tmp_path / "mission.waypoints"
    path.write_text(qgc_wpl(lon, lat, 25.0, 6.0))

    loader = mavwp.MAVWPLoader()
    assert loader.load(str(path)) == 6  # home, takeoff, speed, 2 waypoints, land
    items = [loader.wp(i) for i in range(loader.count())]
    assert [w.seq for w in items] == list(range(6))
    assert [w.command for w in items] == [WAYPOINT, TAKEOFF, SPEED, WAYPOINT, WAYPOINT, LAND]
    assert [w.current for w in items] == [1, 0, 0, 0, 0, 0]
    assert [w.frame for w in items] == [0, 3, 2, 3, 3, 3]
    assert all(w.autocontinue == 1 for w in items)

    flown = [w for w in items if w.command != SPEED]  # home, takeoff, waypoints, land
    expected_lat = [lat[0], lat[0], lat[1], lat[2], lat[3]]
    expected_lon = [lon[0], lon[0], lon[1], lon[2], lon[3]]
    assert [w.x for w in flown] == pytest.approx(expected_lat, abs=1e-8)
    assert [w.y for w in flown] == pytest.approx(expected_lon, abs=1e-8)
    assert [w.z for w in flown] == [0.0, 25.0, 25.0, 25.0, 0.0]
    speed = items[2]
    assert (speed.param1, speed.param2, speed.param3) == (1.0, 6.0, -1.0)


# --- validation shared by both missions ------------------------------------------------------


@pytest.mark.parametrize("writer", [qgc_plan, qgc_wpl])
@pytest.mark.parametrize(
    ("lon", "lat", "altitude_m", "speed_mps", "message"),
    [
        ([10.0, 10.1, 10.2], [53.5, 53.6], 30.0, 5.0, "same length"),
        ([10.0], [53.5], 30.0, 5.0, "at least 2 points"),
        ([10.0, math.nan], [53.5, 53.6], 30.0, 5.0, "lon must be finite"),
        ([10.0, 10.1], [53.5, math.inf], 30.0, 5.0, "lat must be finite"),
        ([10.0, 10.1], [53.5, 90.5], 30.0, 5.0, r"lat must lie within \[-90, 90\]"),
        ([10.0, 10.1], [-91.0, 53.6], 30.0, 5.0, r"lat must lie within \[-90, 90\]"),
        ([10.0, 181.0], [53.5, 53.6], 30.0, 5.0, r"lon must lie within \[-180, 180\]"),
        ([[10.0, 10.1]], [[53.5, 53.6]], 30.0, 5.0, "one-dimensional"),
        ([10.0, 10.1], [53.5, 53.6], 0.0, 5.0, "altitude_m must be a finite number above 0"),
        ([10.0, 10.1], [53.5, 53.6], 30.0, -1.0, "speed_mps must be a finite number above 0"),
        ([10.0, 10.1], [53.5, 53.6], 30.0, math.nan, "speed_mps must be a finite number"),
    ],
)
def test_missions_reject_bad_input(
    writer: object,
    lon: list[float],
    lat: list[float],
    altitude_m: float,
    speed_mps: float,
    message: str,
) -> None:
    with pytest.raises(ValueError, match=message):
        writer(lon, lat, altitude_m, speed_mps)  # type: ignore[operator]


def test_two_points_fly_takeoff_then_land() -> None:
    items = qgc_plan([10.0, 10.1], [53.5, 53.6], 30.0, 5.0)["mission"]["items"]
    assert [item["command"] for item in items] == [TAKEOFF, SPEED, LAND]
    assert (items[-1]["params"][4], items[-1]["params"][5]) == (53.6, 10.1)
