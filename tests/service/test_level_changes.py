"""A plan that changes level within the flight, over HTTP: its waypoints' z in every format."""

from __future__ import annotations

import pytest

ORIGIN = {"lon": 9.99, "lat": 53.55}
WALL = {"id": "wall", "polygon": [[95, 0], [105, 0], [105, 290], [95, 290]], "height_m": 24}
ZONE = {
    "id": "zone",
    "kind": "no_fly",
    "polygon": [[0, 0], [60, 0], [60, 300], [0, 300]],
    "floor_m": 30,
}
BODY = {
    "map": {"bounds": [0, 0, 200, 300], "obstacles": [WALL, ZONE], "origin": ORIGIN},
    "start": [10, 50],
    "goal": [190, 50],
    "uav": {"altitude": {"min_m": 20, "max_m": 60}},
}
HEIGHTS = [0, 20, 20, 29, 29, 0]  # under the zone's floor, then over the wall (24 m + 5 m)


def _post(client, body: dict):
    response = client.post("/v1/plan", json=body)
    assert response.status_code == 200, response.text
    return response


def test_the_waypoints_carry_each_stretchs_level_and_the_climb_between(client):
    answer = _post(client, BODY).json()
    waypoints = answer["waypoints"]
    assert [w["z"] for w in waypoints] == HEIGHTS
    switch = waypoints[2]
    assert (waypoints[3]["x"], waypoints[3]["y"]) == (switch["x"], switch["y"])  # straight up
    assert 61.1 <= switch["x"] <= 93.9  # past the zone, before the wall
    times = [w["t"] for w in waypoints]
    assert times[3] - times[2] == pytest.approx(9 / 3)  # 9 m at 3 m/s
    metrics = answer["metrics"]
    assert (metrics["cruise_m"], metrics["climb_m"], metrics["descent_m"]) == (29, 29, 29)
    assert metrics["flight_time_s"] == pytest.approx(times[-1])
    assert metrics["length_m"] < 180.01  # over the wall, not round it (over 500 m)


def test_the_mission_formats_climb_at_the_change(client):
    feature = _post(client, {**BODY, "format": "geojson"}).json()
    assert [c[2] for c in feature["geometry"]["coordinates"]] == HEIGHTS
    items = _post(client, {**BODY, "format": "qgc_plan"}).json()["mission"]["items"]
    assert [item["command"] for item in items] == [22, 178, 16, 16, 16, 21]
    assert [item["params"][6] for item in items] == [20, 0, 20, 29, 29, 0]
    assert items[2]["params"][4:6] == items[3]["params"][4:6]  # one position, two heights
    rows = [line.split("\t") for line in _post(client, {**BODY, "format": "wpl"}).text.split("\n")]
    rows = [row for row in rows[1:] if len(row) > 10]
    assert [(int(row[3]), float(row[10])) for row in rows] == [
        (16, 0.0),
        (22, 20.0),
        (178, 0.0),
        (16, 20.0),
        (16, 29.0),
        (16, 29.0),
        (21, 0.0),
    ]  # (home, takeoff to 20 m, speed, the change at 20 m and at 29 m, the goal at 29 m, land)
