"""GeoJSON, QGroundControl .plan and QGC WPL 110 output, on a tiny hand-made path."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from pymavlink import mavwp

from service.exports import mission_items
from service.exports.formats import QGCVehicle, qgc_plan, qgc_wpl
from service.exports.geojson import geojson_feature

# Three points in Hamburg: lon east, lat north.
LON = np.array([9.99, 10.0, 10.01])
LAT = np.array([53.55, 53.56, 53.555])
ALTITUDE_M = 30.0
SPEED_MPS = 5.0

TAKEOFF, SPEED, WAYPOINT, LAND = 22, 178, 16, 21


# --- GeoJSON ---------------------------------------------------------------------------------


def test_geojson_feature_exact_structure() -> None:
    coords = np.array([[0, 0], [30, 40], [30, 80]])
    times = np.array([0.0, 12.5, 22.5])
    feature = geojson_feature(coords, times, {"algorithm": "astar_apf", "length_m": 90.0})
    assert feature == {
        "type": "Feature",
        "geometry": {"type": "LineString", "coordinates": [[0.0, 0.0], [30.0, 40.0], [30.0, 80.0]]},
        "properties": {"algorithm": "astar_apf", "length_m": 90.0, "times": [0.0, 12.5, 22.5]},
    }
    coordinates = feature["geometry"]["coordinates"]
    assert len(coordinates) == len(feature["properties"]["times"])
    assert all(type(value) is float for point in coordinates for value in point)
    assert all(type(value) is float for value in feature["properties"]["times"])


def test_geojson_feature_is_json_and_leaves_properties_alone() -> None:
    properties = {"map_id": "abc"}
    feature = geojson_feature(np.column_stack([LON, LAT]), [0.0, 1.0, 2.0], properties)
    assert properties == {"map_id": "abc"}
    assert json.loads(json.dumps(feature, allow_nan=False)) == feature
    assert feature["geometry"]["coordinates"][1] == [10.0, 53.56]  # lon, lat as RFC 7946


@pytest.mark.parametrize(
    ("coords", "times", "properties", "message"),
    [
        ([[0, 0]], [0.0], {}, "at least 2 points"),
        ([0, 1, 2], [0.0, 1.0, 2.0], {}, "shape"),
        ([[0, 0, 0, 0], [1, 1, 1, 1]], [0.0, 1.0], {}, "shape"),  # 2 or 3 positions
        ([[0, 0], [1, 1]], [0.0], {}, "one time per point"),
        ([[0, 0], [1, math.nan]], [0.0, 1.0], {}, "coords must be finite"),
        ([[0, 0], [1, 1]], [0.0, math.inf], {}, "times_s must be finite"),
        ([[0, 0], [1, 1]], [1.0, 0.5], {}, "non-decreasing"),
        ([[0, 0], [1, 1]], [-1.0, 0.5], {}, "non-negative"),
        ([[0, 0], [1, 1]], [0.0, 1.0], {"times": []}, "'times'"),
        ([["a", "b"], [1, 1]], [0.0, 1.0], {}, "array of numbers"),
    ],
)
def test_geojson_feature_rejects_bad_input(
    coords: object, times: object, properties: dict[str, object], message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        geojson_feature(coords, times, properties)  # type: ignore[arg-type]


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
    zero = "0.000000"
    assert rows == [
        ["0", "1", "0", "16", zero, zero, zero, zero, "53.55000000", "9.99000000", zero, "1"],
        ["1", "0", "3", "22", zero, zero, zero, "nan", "53.55000000", "9.99000000", "30.000000",
         "1"],
        ["2", "0", "2", "178", "1.000000", "5.000000", "-1.000000", zero, "0.00000000",
         "0.00000000", zero, "1"],
        ["3", "0", "3", "16", zero, zero, zero, "nan", "53.56000000", "10.00000000", "30.000000",
         "1"],
        ["4", "0", "3", "21", zero, zero, zero, "nan", "53.55500000", "10.01000000", zero, "1"],
    ]  # fmt: skip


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


# --- waits (two consecutive points at one position) -----------------------------------------

LOITER = 19
# Start, a wait of 6 s at the second point, a wait of 2.5 s at the goal before landing.
WAIT_LON = np.array([9.99, 10.0, 10.0, 10.01, 10.01])
WAIT_LAT = np.array([53.55, 53.56, 53.56, 53.555, 53.555])
WAIT_TIMES = np.array([0.0, 5.0, 11.0, 16.0, 18.5])


def test_hold_times_fold_runs_and_sum_their_durations() -> None:
    lon, lat, hold = mission_items.hold_times(WAIT_LON, WAIT_LAT, WAIT_TIMES)
    assert lon.tolist() == [9.99, 10.0, 10.01]
    assert lat.tolist() == [53.55, 53.56, 53.555]
    assert hold.tolist() == [0.0, 6.0, 2.5]
    none = mission_items.hold_times(LON, LAT, [0.0, 1.0, 2.0])[2]
    assert none.tolist() == [0.0, 0.0, 0.0]


@pytest.mark.parametrize(
    ("times", "message"),
    [([0.0, 1.0], "one time per point"), ([0.0, 2.0, 1.0], "non-decreasing")],
)
def test_hold_times_reject_bad_times(times: list[float], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        qgc_plan(LON, LAT, ALTITUDE_M, SPEED_MPS, times_s=times)


def test_qgc_plan_writes_waits_as_loiter_time_items() -> None:
    items = qgc_plan(WAIT_LON, WAIT_LAT, ALTITUDE_M, SPEED_MPS, times_s=WAIT_TIMES)["mission"][
        "items"
    ]
    assert [item["command"] for item in items] == [TAKEOFF, SPEED, LOITER, LOITER, LAND]
    assert items[2]["params"] == [6.0, 0.0, 0.0, None, 53.56, 10.0, 30.0]
    assert items[3]["params"] == [2.5, 0.0, 0.0, None, 53.555, 10.01, 30.0]
    assert items[4]["params"][4:] == [53.555, 10.01, 0.0]
    assert [item["doJumpId"] for item in items] == [1, 2, 3, 4, 5]


def test_a_wait_at_the_start_comes_after_the_takeoff() -> None:
    items = qgc_plan([9.99, 9.99, 10.0], [53.55, 53.55, 53.56], 30.0, 5.0, times_s=[0, 4, 9])[
        "mission"
    ]["items"]
    assert [item["command"] for item in items] == [TAKEOFF, SPEED, LOITER, LAND]
    assert items[2]["params"][:1] + items[2]["params"][4:6] == [4.0, 53.55, 9.99]


def test_without_times_a_repeated_point_stays_a_waypoint() -> None:
    items = qgc_plan(WAIT_LON, WAIT_LAT, ALTITUDE_M, SPEED_MPS)["mission"]["items"]
    assert LOITER not in [item["command"] for item in items]


def test_qgc_wpl_with_waits_loads_with_pymavlink(tmp_path: Path) -> None:
    path = tmp_path / "waits.waypoints"
    path.write_text(qgc_wpl(WAIT_LON, WAIT_LAT, 25.0, 6.0, times_s=WAIT_TIMES))
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(path)) == 6  # home, takeoff, speed, 2 loiters, land
    items = [loader.wp(i) for i in range(loader.count())]
    assert [w.command for w in items] == [WAYPOINT, TAKEOFF, SPEED, LOITER, LOITER, LAND]
    loiters = items[3:5]
    assert [w.param1 for w in loiters] == [6.0, 2.5]
    assert [w.x for w in loiters] == pytest.approx([53.56, 53.555], abs=1e-8)
    assert [w.y for w in loiters] == pytest.approx([10.0, 10.01], abs=1e-8)
    assert [w.z for w in loiters] == [25.0, 25.0]


def test_geojson_keeps_a_wait_as_two_points_with_their_times() -> None:
    feature = geojson_feature(np.column_stack([WAIT_LON, WAIT_LAT]), WAIT_TIMES, {})
    coordinates = feature["geometry"]["coordinates"]
    assert coordinates[1] == coordinates[2] == [10.0, 53.56]
    assert feature["properties"]["times"][1:3] == [5.0, 11.0]
