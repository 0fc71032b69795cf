"""City maps over HTTP: a map past max_cells is a city, planned in windows; what it refuses."""

from __future__ import annotations

import time

import pytest

from planner import Motion, TimedPath, build_map, conflicting_pairs, plan

# 600 x 400 m of 30 m blocks (15 m streets): 240,000 cells, a city under max_cells of 40,000.
BLOCKS = [
    [[x, y], [x + 30, y], [x + 30, y + 30], [x, y + 30]]
    for x in range(10, 580, 45)
    for y in range(10, 380, 45)
    if (x // 45 + 2 * (y // 45)) % 7 != 3
]
TOWN = {"bounds": [0, 0, 600, 400], "obstacles": [{"polygon": ring} for ring in BLOCKS]}
START, GOAL = [5, 5], [595, 395]


@pytest.fixture(scope="module")
def city_client(tmp_path_factory):
    from tests.service.conftest import running

    state = tmp_path_factory.mktemp("city")
    with running(max_cells=40_000, state_dir=state, intent_margin_s=5.0) as client:
        yield client


@pytest.fixture(scope="module")
def city_id(city_client):
    answer = city_client.post("/v1/maps", json=TOWN)
    assert answer.status_code == 201, answer.text
    summary = answer.json()
    assert summary["kind"] == "city"
    assert summary["grid"] == {"rows": 400, "cols": 600, "resolution_m": 1.0}
    return summary["map_id"]


def test_a_plan_on_a_city_map_is_as_good_as_the_plan_on_the_whole_grid(city_client, city_id):
    answer = city_client.post("/v1/plan", json={"map_id": city_id, "start": START, "goal": GOAL})
    assert answer.status_code == 200, answer.text
    body = answer.json()
    whole = plan(
        build_map([[tuple(p) for p in ring] for ring in BLOCKS], bounds=(0, 0, 600, 400)),
        tuple(START),
        tuple(GOAL),
    )
    assert body["reached"] and body["metrics"]["length_m"] <= whole.metrics.length_m * 1.01
    assert body["waypoints"][0]["x"] == 5 and body["waypoints"][-1]["y"] == 395
    assert body["metrics"]["min_clearance_m"] >= 1.1


def test_every_output_format_and_baselines_work_on_a_city(city_client, city_id):
    body = {"map_id": city_id, "start": START, "goal": GOAL, "compare": ["astar"]}
    answer = city_client.post("/v1/plan", json=body)
    assert answer.status_code == 200, answer.text
    assert answer.json()["baselines"]["astar"]["reached"]
    batch = city_client.post(
        "/v1/plan/batch", json={"map_id": city_id, "pairs": [{"start": START, "goal": GOAL}]}
    )
    assert batch.status_code == 200 and batch.json()["results"][0]["reached"], batch.text


MOVER = {"id": "m", "radius_m": 1.0, "position": [300, 200], "velocity": [1, 0]}


@pytest.mark.parametrize(
    ("route", "body"),
    [
        ("/v1/replan/stream", {"start": START, "goal": GOAL}),
        ("/v1/plan", {"start": START, "goal": GOAL, "moving_obstacles": [MOVER]}),
    ],
)
def test_single_map_work_runs_in_one_window_round_the_route(city_client, city_id, route, body):
    answer = city_client.post(route, json={"map_id": city_id, **body})
    assert answer.status_code == 200, answer.text
    if route == "/v1/replan/stream":
        assert "event: done" in answer.text and "event: error" not in answer.text
    else:
        assert answer.json()["reached"] and answer.json()["metrics"]["separations"]


def test_single_map_work_farther_than_a_window_is_refused_by_name(city_client):
    # 3 x 2 km, nothing in it: a city (6,000,000 cells); corner to corner is past one window
    wide = city_client.post("/v1/maps", json={"bounds": [0, 0, 3000, 2000], "obstacles": []})
    assert wide.status_code == 201 and wide.json()["kind"] == "city", wide.text
    body = {"start": [5, 5], "goal": [2995, 1995], "moving_obstacles": [MOVER]}
    answer = city_client.post("/v1/plan", json={"map_id": wide.json()["map_id"], **body})
    assert answer.status_code == 422, answer.text
    assert answer.json()["code"] == "not_on_city_map"
    assert "farther than one window" in answer.json()["detail"]
    static = {key: value for key, value in body.items() if key != "moving_obstacles"}
    across = city_client.post("/v1/plan", json={"map_id": wide.json()["map_id"], **static})
    assert across.status_code == 200 and across.json()["reached"], across.text


def test_a_fleet_on_a_city_plans_around_the_intents_given_with_it(city_client, city_id):
    # the mission flies the street y 175-190 east and passes x = 272 about 67 s after take-off,
    # as the intent flies north along the street x 265-280 through it
    now = time.time() + 30
    crossing = [{"x": 272, "y": 110, "t": 48.75}, {"x": 272, "y": 254, "t": 84.75}]
    intent = {"waypoints": crossing, "departure_at": now}
    posted = city_client.post(f"/v1/airspace/{city_id}/intents", json=intent)
    assert posted.status_code == 201, posted.text
    mission = {"id": "east", "start": [5, 182], "goal": [595, 182]}
    request = {"map_id": city_id, "missions": [mission], "departure_at": now}
    body = city_client.post("/v1/fleet/plan", json=request).json()
    assert (body["intents_avoided"], body["solo_conflicts"], body["conflicts"]) == (1, 1, 0)
    (east,) = body["plans"]
    assert east["method"] == "time_aware" and east["reached"]  # the town fits one window
    path = TimedPath(
        [[w["x"], w["y"]] for w in east["waypoints"]], [w["t"] for w in east["waypoints"]]
    )
    flown = Motion("east", 0.5, 0.6, path.held_until(path.times_s[-1] + 5.0))
    other = Motion("i", 0.5, 0.6, TimedPath([[272, 110], [272, 254]], [48.75, 84.75]))
    assert conflicting_pairs([flown, other]) == []
    ignoring = city_client.post("/v1/fleet/plan", json={**request, "avoid_intents": False})
    assert ignoring.json()["plans"][0]["method"] == "solo"


def test_intents_are_kept_on_a_city_map(city_client, city_id):
    path = [{"x": 5, "y": 5, "t": 0}, {"x": 5, "y": 395, "t": 100}]
    first = city_client.post(f"/v1/airspace/{city_id}/intents", json={"waypoints": path})
    assert first.status_code == 201, first.text
    again = city_client.post(f"/v1/airspace/{city_id}/intents", json={"waypoints": path})
    assert again.status_code == 409


def test_a_map_past_the_city_side_is_too_large(make_client):
    with make_client(max_cells=40_000, max_city_side_m=500) as client:
        answer = client.post("/v1/maps", json=TOWN)
    assert answer.status_code == 422 and answer.json()["code"] == "map_too_large"
    assert "max_city_side_m" in answer.json()["detail"]


def test_a_geojson_map_past_the_city_side_says_so_in_lon_lat(make_client):
    """The typed error keeps its side figures through the GeoJSON restatement."""
    ring = [[9.99, 53.5], [10.0, 53.5], [10.0, 53.51], [9.99, 53.51], [9.99, 53.5]]
    geometry = {"type": "Polygon", "coordinates": [ring]}
    feature = {"type": "Feature", "properties": {}, "geometry": geometry}
    wide = {"type": "FeatureCollection", "bbox": [9.9, 53.45, 10.1, 53.55], "features": [feature]}
    with make_client(max_cells=40_000, max_city_side_m=5_000) as client:
        answer = client.post("/v1/maps", json=wide)  # about 13 km by 11 km
    assert answer.status_code == 422 and answer.json()["code"] == "map_too_large"
    detail = answer.json()["detail"]
    assert "max_city_side_m" in detail and "5 km" in detail and "9.9" in detail


def test_a_city_plan_gives_the_memory_it_freed_back_to_the_system(
    city_client, city_id, monkeypatch
):
    import service.flows.planning
    from service.app.allocator import give_back_freed_memory

    calls = []
    monkeypatch.setattr(
        service.flows.planning, "give_back_freed_memory", lambda: calls.append(1) or True
    )
    answer = city_client.post("/v1/plan", json={"map_id": city_id, "start": START, "goal": GOAL})
    assert answer.status_code == 200, answer.text
    assert calls == [1]  # once, after the windowed plan
    assert give_back_freed_memory()  # glibc (the image's libc): the trim is there to call
