"""POST /v1/plan on the real app: frames, settings, baselines and every output format."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely
from pymavlink import mavwp

from planner import (
    DEMO_BOUNDS,
    DEMO_GOAL,
    DEMO_START,
    LocalFrame,
    PlannerConfig,
    build_map,
    demo_city,
    plan,
)

ORIGIN = {"lon": 9.99, "lat": 53.55}
TOWER = shapely.box(40, 40, 60, 60)


def _plan(client, **body):
    response = client.post("/v1/plan", json=body)
    assert response.status_code == 200, response.text
    return response


def test_inline_local_map_gives_a_safe_timed_path_in_metres(client, square_map):
    answer = _plan(client, map=square_map(), start=[10, 10], goal=[90, 90]).json()
    assert answer["frame"] == "local" and answer["status"] == "reached" and answer["reached"]
    assert len(answer["map_id"]) == 64
    points = np.array([[w["x"], w["y"]] for w in answer["waypoints"]])
    times = np.array([w["t"] for w in answer["waypoints"]])
    assert points[0].tolist() == [10, 10] and points[-1].tolist() == [90, 90]
    assert times[0] == 0 and np.all(np.diff(times) > 0)
    metrics = answer["metrics"]
    assert metrics["waypoint_count"] == len(points)
    assert times[-1] * 4.0 == pytest.approx(metrics["length_m"])
    line = shapely.LineString(points)
    assert shapely.distance(line, TOWER) == pytest.approx(metrics["min_clearance_m"])
    assert metrics["min_clearance_m"] >= 1.1
    assert answer["baselines"] == {}


def test_the_answer_is_the_planners_own(client):
    answer = _plan(client, map_id="demo", start=list(DEMO_START), goal=list(DEMO_GOAL)).json()
    direct = plan(build_map(demo_city(), bounds=DEMO_BOUNDS), DEMO_START, DEMO_GOAL)
    points = [[w["x"], w["y"]] for w in answer["waypoints"]]
    assert points == direct.waypoints.tolist()
    assert answer["metrics"]["length_m"] == direct.metrics.length_m
    assert answer["map_id"] == "demo"


def test_the_shortcut_cap_reaches_the_planner_and_is_checked(client):
    body = {"map_id": "demo", "start": list(DEMO_START), "goal": list(DEMO_GOAL)}
    default = _plan(client, **body).json()
    body["planner"] = {"shortcut_cap_m": 2.5}
    capped = _plan(client, **body).json()
    city = build_map(demo_city(), bounds=DEMO_BOUNDS)
    direct = plan(city, DEMO_START, DEMO_GOAL, config=PlannerConfig(shortcut_cap_m=2.5))
    assert [[w["x"], w["y"]] for w in capped["waypoints"]] == direct.waypoints.tolist()
    assert capped["metrics"]["length_m"] < default["metrics"]["length_m"]
    for bad in (0, -1, "wide"):
        body["planner"] = {"shortcut_cap_m": bad}
        answer = client.post("/v1/plan", json=body)
        assert answer.status_code == 422, answer.text
        assert "shortcut_cap_m" in answer.text


def test_vehicle_and_planner_settings_reach_the_planner(client, square_map):
    body = {
        "map": square_map(),
        "start": [10, 10],
        "goal": [90, 90],
        "uav": {"radius_m": 2.0, "safety_distance_m": 1.5, "speed_mps": 10.0},
        "planner": {"algorithm": "astar_apf", "smoothing": False, "local_detours": False},
    }
    answer = _plan(client, **body).json()
    assert answer["algorithm"] == "astar_apf"
    assert answer["metrics"]["min_clearance_m"] >= 3.5
    assert answer["waypoints"][-1]["t"] * 10.0 == pytest.approx(answer["metrics"]["length_m"])
    unsmoothed = answer["metrics"]["waypoint_count"]
    body["planner"]["smoothing"] = True
    assert _plan(client, **body).json()["metrics"]["waypoint_count"] < unsmoothed
    body["planner"]["algorithm"] = "astar"
    assert _plan(client, **body).json()["algorithm"] == "astar"


def test_compare_adds_each_baselines_metrics(client):
    body = {"map_id": "demo", "start": list(DEMO_START), "goal": list(DEMO_GOAL)}
    answer = _plan(client, **body, compare=["astar", "apf"]).json()
    assert set(answer["baselines"]) == {"astar", "apf"}
    city = build_map(demo_city(), bounds=DEMO_BOUNDS)
    for name, baseline in answer["baselines"].items():
        direct = plan(city, DEMO_START, DEMO_GOAL, algorithm=name)
        assert baseline["algorithm"] == name
        assert baseline["status"] == direct.status.value
        assert baseline["metrics"]["length_m"] == direct.metrics.length_m
        assert baseline["error"] is None


def test_a_run_that_stops_short_is_an_answer_not_an_error(client):
    body = {"map_id": "demo", "start": list(DEMO_START), "goal": list(DEMO_GOAL)}
    answer = _plan(client, **body, planner={"algorithm": "apf"}).json()
    assert answer["status"] == "local_minimum" and answer["reached"] is False


def test_a_run_that_stops_short_claims_no_arrival(client):
    # apf stops in a local minimum on the demo: its figures are of the part it flew, and
    # nothing says it arrived (arrival_s is null, as in a stream's flight that did not reach)
    body = {"map_id": "demo", "start": list(DEMO_START), "goal": list(DEMO_GOAL)}
    answer = _plan(client, **body, planner={"algorithm": "apf"}, compare=["apf", "astar"]).json()
    points = np.array([[w["x"], w["y"]] for w in answer["waypoints"]])
    flown = float(np.hypot(*np.diff(points, axis=0).T).sum())
    assert np.hypot(*(points[-1] - DEMO_GOAL)) > 1.0  # it stopped short
    metrics = answer["metrics"]
    assert metrics["length_m"] == pytest.approx(flown, abs=1e-6)
    assert metrics["flight_time_s"] == pytest.approx(answer["waypoints"][-1]["t"])
    assert metrics["arrival_s"] is None
    assert answer["baselines"]["apf"]["reached"] is False
    assert answer["baselines"]["apf"]["metrics"]["arrival_s"] is None
    reached = answer["baselines"]["astar"]["metrics"]
    assert reached["arrival_s"] == pytest.approx(reached["flight_time_s"])


def test_server_timing_gives_the_planners_time(client, square_map):
    response = _plan(client, map=square_map(), start=[10, 10], goal=[90, 90])
    timings = {}
    for entry in response.headers["server-timing"].split(", "):
        name, duration, _ = entry.split(";")
        timings[name] = float(duration.removeprefix("dur="))
    assert set(timings) == {"plan", "search"}
    assert timings["search"] == pytest.approx(response.json()["metrics"]["planning_ms"], abs=1e-3)
    assert timings["plan"] >= timings["search"]


def test_geojson_format_is_a_wgs84_linestring_feature_with_times(client, square_map):
    body = {"map": square_map(origin=ORIGIN), "start": [10, 10], "goal": [90, 90]}
    answer = _plan(client, **body).json()
    response = _plan(client, **body, format="geojson")
    assert response.headers["content-type"] == "application/geo+json"
    feature = response.json()
    assert feature["type"] == "Feature" and feature["geometry"]["type"] == "LineString"
    lon, lat = _expected_lonlat(answer)  # a local map's answer is georeferenced by its origin
    coordinates = np.array(feature["geometry"]["coordinates"])
    assert coordinates[:, :2] == pytest.approx(np.column_stack([lon, lat]))
    assert coordinates[:, 2].tolist() == [30.0] * len(coordinates)  # a flat plan at the cruise
    assert feature["properties"]["frame"] == "wgs84"
    assert feature["properties"]["times"] == [w["t"] for w in answer["waypoints"]]
    assert feature["properties"]["metrics"]["length_m"] == answer["metrics"]["length_m"]


def test_geojson_of_a_local_map_without_origin_is_refused_before_planning(client, square_map):
    body = {"map": square_map(), "start": [10, 10], "goal": [90, 90], "format": "geojson"}
    before = _plans_run(client)
    response = client.post("/v1/plan", json=body)
    assert response.status_code == 422
    assert response.headers["content-type"] == "application/problem+json"
    problem = response.json()
    assert (problem["code"], problem["field"]) == ("format_needs_georeference", "format")
    assert "RFC 7946" in problem["detail"] and "'origin'" in problem["detail"]
    assert _plans_run(client) == before  # refused before any planning


def _plans_run(client) -> float:
    lines = client.get("/metrics").text.splitlines()
    return sum(float(line.split()[-1]) for line in lines if line.startswith("skyroute_plans_total"))


def _expected_lonlat(answer):
    frame = LocalFrame(ORIGIN["lon"], ORIGIN["lat"])
    points = np.array([[w["x"], w["y"]] for w in answer["waypoints"]])
    return frame.to_lonlat(points[:, 0], points[:, 1])


def test_qgc_plan_flies_the_path_at_the_cruise_altitude(client, square_map):
    body = {"map": square_map(origin=ORIGIN), "start": [10, 10], "goal": [90, 90]}
    answer = _plan(client, **body).json()
    uav = {"cruise_altitude_m": 45.0, "speed_mps": 6.0}
    document = _plan(client, **body, uav=uav, format="qgc_plan").json()
    assert document["fileType"] == "Plan"
    items = document["mission"]["items"]
    lon, lat = _expected_lonlat(answer)
    positioned = [item for item in items if item["command"] in (22, 16, 21)]
    assert [item["params"][4] for item in positioned] == pytest.approx(lat.tolist(), abs=1e-12)
    assert [item["params"][5] for item in positioned] == pytest.approx(lon.tolist(), abs=1e-12)
    assert positioned[0]["params"][6] == 45.0
    assert document["mission"]["cruiseSpeed"] == 6.0


def test_wpl_loads_with_pymavlink(client, square_map, tmp_path):
    body = {"map": square_map(origin=ORIGIN), "start": [10, 10], "goal": [90, 90]}
    answer = _plan(client, **body).json()
    response = _plan(client, **body, format="wpl")
    assert response.headers["content-type"].startswith("text/plain")
    path = tmp_path / "mission.waypoints"
    path.write_text(response.text)
    loader = mavwp.MAVWPLoader()
    count = loader.load(str(path))
    waypoints = len(answer["waypoints"])
    assert count == loader.count() == waypoints + 2  # home, takeoff, speed, interior, land
    lon, lat = _expected_lonlat(answer)
    land = loader.wp(loader.count() - 1)
    assert land.command == 21
    assert (land.x, land.y) == pytest.approx((lat[-1], lon[-1]), abs=1e-7)


@pytest.mark.parametrize("output", ["qgc_plan", "wpl"])
def test_missions_need_a_georeference_and_fail_before_planning(client, square_map, output):
    before = _plans_run(client)
    body = {"map": square_map(), "start": [10, 10], "goal": [90, 90], "format": output}
    response = client.post("/v1/plan", json=body)
    assert response.status_code == 422
    assert response.headers["content-type"] == "application/problem+json"
    problem = response.json()
    assert (problem["code"], problem["field"]) == ("format_needs_georeference", "format")
    assert _plans_run(client) == before


def _lonlat_square(lon, lat, half_deg):
    ring = [
        [lon - half_deg, lat - half_deg],
        [lon + half_deg, lat - half_deg],
        [lon + half_deg, lat + half_deg],
        [lon - half_deg, lat + half_deg],
        [lon - half_deg, lat - half_deg],
    ]
    return {"type": "Polygon", "coordinates": [ring]}


def geojson_city():
    return {
        "type": "FeatureCollection",
        "bbox": [9.9890, 53.5490, 9.9910, 53.5510],
        "features": [
            {
                "type": "Feature",
                "id": "townhall",
                "properties": {"building": "yes"},
                "geometry": _lonlat_square(9.99, 53.55, 0.0002),
            }
        ],
    }


def test_geojson_maps_answer_in_lon_lat(client):
    start, goal = [9.9893, 53.5493], [9.9907, 53.5507]
    answer = _plan(client, map=geojson_city(), start=start, goal=goal).json()
    assert answer["frame"] == "wgs84" and answer["reached"]
    first, last = answer["waypoints"][0], answer["waypoints"][-1]
    assert [first["x"], first["y"]] == pytest.approx(start, abs=1e-9)
    assert [last["x"], last["y"]] == pytest.approx(goal, abs=1e-9)
    building = shapely.geometry.shape(_lonlat_square(9.99, 53.55, 0.0002))
    line = shapely.LineString([[w["x"], w["y"]] for w in answer["waypoints"]])
    assert not line.intersects(building)
    wpl = _plan(client, map=geojson_city(), start=start, goal=goal, format="wpl").text
    assert wpl.startswith("QGC WPL 110\n")
    feature = _plan(client, map=geojson_city(), start=start, goal=goal, format="geojson").json()
    assert feature["geometry"]["coordinates"][0] == pytest.approx([*start, 30.0], abs=1e-9)


def test_json_body_round_trips_through_the_openapi_example(client):
    schema = client.get("/openapi.json").json()
    request = schema["components"]["schemas"]["PlanRequest"]
    example = request["examples"][0]
    headers = {"content-type": "application/json"}
    response = client.post("/v1/plan", content=json.dumps(example), headers=headers)
    assert response.status_code == 200, response.text


@pytest.mark.parametrize(
    ("output", "filename"),
    [("qgc_plan", "skyroute.plan"), ("wpl", "skyroute.waypoints"), ("geojson", "skyroute.geojson")],
)
def test_every_format_works_on_the_demo_map_and_downloads_name_a_file(client, output, filename):
    body = {"map_id": "demo", "start": [8, 8], "goal": [392, 388], "format": output}
    response = client.post("/v1/plan", json=body)
    assert response.status_code == 200, response.text
    assert response.headers["Content-Disposition"] == f'attachment; filename="{filename}"'
