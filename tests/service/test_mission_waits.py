"""Waits in the missions: two consecutive points at one position become a loiter item."""

from __future__ import annotations

from pathlib import Path

import pytest
from pymavlink import mavwp

from service.exports import mission_items
from service.exports.formats import qgc_plan, qgc_wpl
from tests.service.mission_paths import (
    ALTITUDE_M,
    LAND,
    LAT,
    LOITER,
    LON,
    SPEED,
    SPEED_MPS,
    TAKEOFF,
    WAIT_LAT,
    WAIT_LON,
    WAIT_TIMES,
    WAYPOINT,
)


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
