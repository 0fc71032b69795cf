"""Heights on maps, uav.altitude and plans at a level through the API, in every output format."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from planner import build_map, plan

ROOT = Path(__file__).resolve().parents[2]
ORIGIN = {"lon": 9.99, "lat": 53.55}
BLOCK = [[40, 20], [60, 20], [60, 80], [40, 80]]
START, GOAL = [10, 50], [90, 50]

# The ids these maps had before heights (computed on the revision before them): a map without
# heights keeps its canonical JSON, so its id, its place in every store, its cached grids.
IDS_BEFORE_HEIGHTS = {
    "yard.json": "cc5ca0e3dc95934f02ae11d1e8339eaac0814c2f8afd6301ea0cfa3790207218",
    "harbour.geojson": "0f7407f5661af0d081cbe142d6e427f2daaa5871d667f2a289a92ccbf15d79e7",
}


def _map(obstacle: dict, **extra) -> dict:
    return {"bounds": [0, 0, 100, 100], "obstacles": [obstacle], "origin": ORIGIN, **extra}


def _shed(**heights) -> dict:
    return {"id": "shed", "polygon": BLOCK, **heights}


def _post(client, path: str, body: dict, status: int | tuple[int, ...] = 200):
    response = client.post(path, json=body)
    expected = status if isinstance(status, tuple) else (status,)
    assert response.status_code in expected, response.text
    return response


@pytest.mark.parametrize("name", sorted(IDS_BEFORE_HEIGHTS))
def test_a_map_without_heights_keeps_its_map_id(client, name):
    document = json.loads((ROOT / "examples" / "maps" / name).read_text())
    summary = _post(client, "/v1/maps", document, (200, 201)).json()
    assert summary["map_id"] == IDS_BEFORE_HEIGHTS[name]
    assert summary["heights"] is False


@pytest.mark.parametrize(
    ("obstacle", "extra", "says"),
    [
        (_shed(floor_m=3), {}, "obstacle 'shed': a building takes height_m and min_height_m"),
        ({**_shed(), "kind": "no_fly", "height_m": 9}, {}, "a no_fly takes floor_m and ceiling_m"),
        (_shed(height_m=6, min_height_m=6), {}, "obstacle 'shed': its underside \\(6 m\\)"),
        (_shed(height_m=0), {}, "greater than 0"),
        (_shed(min_height_m=20), {"default_height_m": 12}, "obstacle 'shed': its underside"),
    ],
)
def test_heights_that_are_no_extent_are_refused_naming_the_obstacle(client, obstacle, extra, says):
    problem = _post(client, "/v1/maps", _map(obstacle, **extra), 422).json()
    assert problem["code"] in {"validation_error", "invalid_map"}
    assert re.search(says, json.dumps(problem))


@pytest.mark.parametrize(
    ("altitude", "extra"),
    [
        ({"min_m": 60, "max_m": 40}, {}),
        ({"min_m": 20, "max_m": 40, "cruise_m": 50}, {}),
        ({"climb_mps": 0}, {}),
        ({"cruise_m": 30}, {"cruise_altitude_m": 30}),  # one cruise, not two
    ],
)
def test_the_vertical_envelope_is_validated(client, altitude, extra):
    body = {"map": _map(_shed()), "start": START, "goal": GOAL}
    body["uav"] = {"altitude": altitude, **extra}
    assert _post(client, "/v1/plan", body, 422).json()["code"] == "validation_error"


def test_a_shed_is_flown_over_with_vertical_legs_in_the_waypoints(client):
    body = {"map": _map(_shed(height_m=8)), "start": START, "goal": GOAL}
    answer = _post(client, "/v1/plan", body).json()
    waypoints = answer["waypoints"]
    assert [(w["x"], w["y"], w["z"]) for w in waypoints] == [
        (10, 50, 0),
        (10, 50, 20),
        (90, 50, 20),
        (90, 50, 0),
    ]  # (the default band's bottom: 8 m + 5 m is below it)
    times = [w["t"] for w in waypoints]
    assert times == pytest.approx([0, 20 / 3, 20 / 3 + 20, 20 / 3 + 20 + 20 / 1.5])
    metrics = answer["metrics"]
    assert metrics["flight_time_s"] == pytest.approx(times[-1]) == metrics["arrival_s"]
    assert (metrics["cruise_m"], metrics["climb_m"], metrics["descent_m"]) == (20, 20, 20)
    assert metrics["length_m"] == pytest.approx(80.0)
    # in 3D the nearest is the roof, 12 m below the UAV; nothing reaches the level
    assert (metrics["min_clearance_m"], metrics["nearest_obstacle"]) == (12.0, "below")
    assert metrics["min_clearance_horizontal_m"] is None
    assert metrics["clearance_3d_m"] == metrics["min_clearance_m"]  # kept for compatibility
    # the mean in 3D over the 120 m flown: 12 m over the roof (x 40-60), hypot(dx, 12) beside
    # it at the level, and on both legs 30 m beside it up to its top, hypot(30, z - 8) above
    level = quad(lambda x: math.hypot(max(40 - x, x - 60, 0), 12), 10, 90, points=[40, 60])[0]
    leg = quad(lambda z: math.hypot(30, max(z - 8, 0)), 0, 20, points=[8])[0]
    assert metrics["mean_clearance_m"] == pytest.approx((level + 2 * leg) / 120, abs=1e-3)
    assert metrics["danger_share"] == 0.0  # nothing within 6 m


def test_a_map_without_heights_and_no_altitude_plans_as_before_at_the_cruise_height(client):
    body = {"map": _map(_shed()), "start": START, "goal": GOAL, "uav": {"cruise_altitude_m": 45}}
    answer = _post(client, "/v1/plan", body).json()
    flat = plan(build_map([BLOCK], bounds=(0, 0, 100, 100)), START, GOAL)
    assert [[w["x"], w["y"]] for w in answer["waypoints"]] == pytest.approx(flat.waypoints)
    assert [w["t"] for w in answer["waypoints"]] == pytest.approx(flat.times_s)
    assert {w["z"] for w in answer["waypoints"]} == {45.0}
    metrics = answer["metrics"]
    assert (metrics["cruise_m"], metrics["climb_m"], metrics["descent_m"]) == (45, None, None)
    assert metrics["length_m"] == pytest.approx(flat.metrics.length_m)
    assert (metrics["clearance_3d_m"], metrics["nearest_obstacle"]) == (None, None)  # flat
    assert metrics["min_clearance_horizontal_m"] is None  # min_clearance_m is horizontal
    assert metrics["min_clearance_m"] == pytest.approx(flat.metrics.min_clearance_m)


def test_uav_altitude_on_a_flat_map_keeps_the_flat_path_and_adds_the_legs(client):
    body = {"map": _map(_shed()), "start": START, "goal": GOAL}
    flat = _post(client, "/v1/plan", body).json()["waypoints"]
    body["uav"] = {"altitude": {"min_m": 40, "max_m": 60}}
    level = _post(client, "/v1/plan", body).json()["waypoints"]
    assert [(w["x"], w["y"]) for w in level[1:-1]] == [(w["x"], w["y"]) for w in flat]
    assert [w["z"] for w in level] == [0.0] + [40.0] * len(flat) + [0.0]


def test_every_output_format_carries_the_heights(client):
    body = {"map": _map(_shed(height_m=8)), "start": START, "goal": GOAL}
    feature = _post(client, "/v1/plan", {**body, "format": "geojson"}).json()
    assert [c[2] for c in feature["geometry"]["coordinates"]] == [0, 20, 20, 0]
    document = _post(client, "/v1/plan", {**body, "format": "qgc_plan"}).json()
    items = document["mission"]["items"]
    assert [item["command"] for item in items] == [22, 178, 16, 21]  # takeoff, speed, wp, land
    assert [item["params"][6] for item in items] == [20, 0, 20, 0]
    assert [item.get("Altitude") for item in items] == [20, None, 20, 0]
    text = _post(client, "/v1/plan", {**body, "format": "wpl"}).text
    rows = [line.split("\t") for line in text.splitlines()[1:]]
    assert [(int(row[3]), float(row[10])) for row in rows] == [
        (16, 0.0),
        (22, 20.0),
        (178, 0.0),
        (16, 20.0),
        (21, 0.0),
    ]  # (home, takeoff to the level, speed, waypoint, land)


def test_a_goal_in_the_air_over_a_roof_is_reached_and_one_on_the_roof_is_refused(client):
    body = {"map": _map(_shed(height_m=8)), "start": START, "goal": [50, 50, 16]}
    answer = _post(client, "/v1/plan", body).json()
    assert (answer["waypoints"][-1]["x"], answer["waypoints"][-1]["z"]) == (50, 16)
    items = _post(client, "/v1/plan", {**body, "format": "qgc_plan"}).json()["mission"]["items"]
    assert items[-1]["command"] == 16 and items[-1]["Altitude"] == 16  # no landing in the air
    problem = _post(client, "/v1/plan", {**body, "goal": [50, 50]}, 422).json()
    assert problem["code"] == "goal_in_obstacle" and "'shed'" in problem["detail"]


def test_a_batch_plans_its_pairs_at_a_level(client):
    body = {
        "map": _map(_shed(height_m=8)),
        "pairs": [{"start": START, "goal": GOAL}, {"start": [10, 10, 30], "goal": [90, 90]}],
        "uav": {"altitude": {"min_m": 30, "max_m": 60}},
    }
    results = _post(client, "/v1/plan/batch", body).json()["results"]
    assert [w["z"] for w in results[0]["waypoints"]] == [0, 30, 30, 0]
    heights = [w["z"] for w in results[1]["waypoints"]]
    assert heights[0] == 30 and heights[-1] == 0 and set(heights[1:-1]) == {30}


def _three_levels() -> dict:
    """A GeoJSON building of 3 levels, about 66 m x 111 m, in Hamburg."""
    square = [[9.9895, 53.5495], [9.9905, 53.5495], [9.9905, 53.5505], [9.9895, 53.5505]]
    return {
        "type": "Feature",
        "id": "way/1",
        "properties": {"building": "yes", "building:levels": "3"},
        "geometry": {"type": "Polygon", "coordinates": [[*square, square[0]]]},
    }


def test_geojson_building_levels_give_heights_and_the_level_height_is_the_maps(client):
    feature = _three_levels()
    city = {"type": "FeatureCollection", "features": [feature], "margin_m": 40.0}
    start, goal = [9.9890, 53.55], [9.9910, 53.55]
    body = {"map": city, "start": start, "goal": goal, "uav": {"altitude": {"min_m": 20}}}
    over = _post(client, "/v1/plan", body).json()  # 9 m + 5 m: flown over at 20 m
    assert over["metrics"]["cruise_m"] == 20 and len(over["waypoints"]) == 4
    tall = {**body, "map": {**city, "level_height_m": 10.0}}  # 30 m: over it at 30 m + 5 m
    higher = _post(client, "/v1/plan", tall).json()  # (quicker than round its 111 m at 20 m)
    assert higher["metrics"]["cruise_m"] == 35 and len(higher["waypoints"]) == 4
    summary = _post(client, "/v1/maps", city, (200, 201)).json()
    assert summary["heights"] is True
    bad = {**feature, "properties": {"building": "yes", "height": "tall"}}
    problem = _post(client, "/v1/maps", {**city, "features": [bad]}, 422).json()
    assert problem["code"] == "invalid_map" and "'way/1'" in problem["detail"]


def test_a_geojson_city_takes_building_levels_as_a_grid_map_does(client, make_client):
    feature = _three_levels()
    town = {"type": "FeatureCollection", "features": [feature], "margin_m": 40.0}
    start, goal = [9.9890, 53.55], [9.9910, 53.55]
    with make_client(max_cells=5_000) as small:
        summary = _post(small, "/v1/maps", town, (200, 201)).json()
        assert summary["kind"] == "city" and summary["heights"] is True
        for level_height_m, cruise_m in ((3.0, 20), (10.0, 35)):  # 9 m or 30 m, and 5 m over
            body = {
                "map": {**town, "level_height_m": level_height_m},
                "start": start,
                "goal": goal,
                "uav": {"altitude": {"min_m": 20}},
            }
            on_city = _post(small, "/v1/plan", body).json()
            alone = _post(client, "/v1/plan", body).json()
            assert [w["z"] for w in on_city["waypoints"]] == [0, cruise_m, cruise_m, 0]
            assert on_city["metrics"]["cruise_m"] == alone["metrics"]["cruise_m"] == cruise_m
            assert on_city["metrics"]["length_m"] == pytest.approx(alone["metrics"]["length_m"])


def _crossing(**band) -> dict:
    """Northwards along x = 50 from t = 40/3 s (the climb to 40 m): at y = 50 when the UAV is."""
    start = {"t": 40 / 3, "position": [50, 0], "velocity": [0, 5]}
    return {"id": "heli", "radius_m": 1.0, **start, **band}


def test_heights_are_planned_among_moving_obstacles_at_one_level(client):
    # 422 invalid_goal before ("among moving obstacles plans are flat so far")
    uav = {"altitude": {"min_m": 40, "max_m": 200, "cruise_m": 40}}
    base = {"map": _map(_shed(height_m=8)), "start": START, "goal": [90, 50, 20], "uav": uav}
    alone = _post(client, "/v1/plan", base).json()
    above = {**base, "moving_obstacles": [_crossing(z_min_m=150, z_max_m=300)]}
    ignored = _post(client, "/v1/plan", above).json()  # 150-300 m: far over a UAV at 40 m
    assert ignored["waypoints"] == alone["waypoints"]
    assert [w["z"] for w in ignored["waypoints"]] == [0, 40, 40, 20]  # over the 8 m shed
    assert ignored["metrics"]["separations"] == [] and ignored["metrics"]["cruise_m"] == 40
    met = {**base, "moving_obstacles": [_crossing(z_min_m=30, z_max_m=60)]}
    avoided = _post(client, "/v1/plan", met).json()  # 30-60 m meets 40 m: kept off, in time
    metrics = avoided["metrics"]
    assert [s["obstacle_id"] for s in metrics["separations"]] == ["heli"]
    assert metrics["min_separation_m"] >= 1.1 + 1.0 - 1e-6
    assert metrics["arrival_s"] > alone["metrics"]["arrival_s"]  # it waited or went round
    heights = [w["z"] for w in avoided["waypoints"]]
    assert heights[0] == 0 and heights[-1] == 20 and set(heights[1:-1]) == {40}
    assert avoided["waypoints"][1]["t"] == pytest.approx(40 / 3)  # the climb, timed
    assert metrics["cruise_m"] == 40 and metrics["clearance_3d_m"] is not None


def test_a_climb_that_no_ground_wait_clears_is_refused(client):
    parked = {"id": "crane", "radius_m": 2.0, "t": 0.0, "position": START, "velocity": [0, 0]}
    body = {
        "map": _map(_shed(height_m=8)),
        "start": START,
        "goal": GOAL,
        "uav": {"altitude": {"min_m": 40, "cruise_m": 40}},
        "moving_obstacles": [{**parked, "z_max_m": 30}],
    }
    problem = _post(client, "/v1/plan", body, 422).json()
    assert problem["code"] == "no_safe_plan" and "take-off climb" in problem["detail"]


def test_a_city_plans_at_a_level_round_what_reaches_it_as_the_grid_map_does(client, make_client):
    # a city keeps heights (walls at every height before): over the 8 m shed where the level
    # is at least 13 m, round it below, as the same map planned as a grid
    raised = _map(_shed(height_m=8))
    body = {"map": raised, "start": START, "goal": [90, 50, 25]}
    with make_client(max_cells=5_000) as small:
        summary = _post(small, "/v1/maps", raised, (200, 201)).json()
        assert summary["kind"] == "city" and summary["heights"] is True
        cases = [
            ({"altitude": {}}, [90, 50, 25], False),
            ({}, [90, 50, 25], False),  # a map with heights: at a level by default
            ({"altitude": {"min_m": 10, "max_m": 10}}, GOAL, True),  # round the shed at 10 m
        ]
        for uav, goal, low in cases:
            on_city = _post(small, "/v1/plan", {**body, "goal": goal, "uav": uav}).json()
            alone = _post(client, "/v1/plan", {**body, "goal": goal, "uav": uav}).json()
            names = ("cruise_m", "length_m", "min_clearance_m", "min_clearance_horizontal_m")
            for name in (*names, "mean_clearance_m", "danger_share", "clearance_3d_m"):
                assert on_city["metrics"][name] == pytest.approx(alone["metrics"][name])
            assert [w["z"] for w in on_city["waypoints"]] == [w["z"] for w in alone["waypoints"]]
            assert on_city["metrics"]["nearest_obstacle"] == alone["metrics"]["nearest_obstacle"]
            assert (on_city["metrics"]["length_m"] > 100) is low
        forty = {"altitude": {"min_m": 40, "max_m": 40}}
        over = _post(small, "/v1/plan", {**body, "uav": forty}).json()
        assert [w["z"] for w in over["waypoints"]] == [0, 40, 40, 25]
        assert over["metrics"]["length_m"] == pytest.approx(80.0)
        # nearest at the take-off, 30 m beside the shed (its roof is 32 m under the level)
        assert over["metrics"]["min_clearance_m"] == pytest.approx(30.0)
        assert over["metrics"]["nearest_obstacle"] == "beside"


def test_flat_waypoint_heights_and_levels_agree_with_numpy(client):
    body = {"map": _map(_shed(height_m=8)), "start": START, "goal": GOAL}
    waypoints = _post(client, "/v1/plan", body).json()["waypoints"]
    steps = np.diff([[w["x"], w["y"], w["z"]] for w in waypoints], axis=0)
    horizontal = np.hypot(steps[:, 0], steps[:, 1])
    assert np.all((horizontal == 0) | (steps[:, 2] == 0))  # vertical legs, level flight
