"""City maps over HTTP: a map past max_cells is a city, planned in windows; what it refuses."""

from __future__ import annotations

import time

import numpy as np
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


@pytest.fixture(scope="module")
def wide_id(city_client):
    # 3 x 2 km, nothing in it: a city (6,000,000 cells); corner to corner is past one window
    wide = city_client.post("/v1/maps", json={"bounds": [0, 0, 3000, 2000], "obstacles": []})
    assert wide.status_code == 201 and wide.json()["kind"] == "city", wide.text
    return wide.json()["map_id"]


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


def closest_to_linear_mover(waypoints, start, velocity) -> float:
    """The closest a timed path comes to a mover at ``start + velocity * t`` (closed form).

    The test's own check: both move linearly between the path's times; after its last time
    the path holds its end while the mover goes on.
    """
    points = np.array([[w["x"], w["y"]] for w in waypoints])
    times = np.array([w["t"] for w in waypoints])
    offsets = points - (np.asarray(start) + np.outer(times, velocity))
    steps = np.diff(offsets, axis=0)
    squared = np.einsum("ij,ij->i", steps, steps)
    along = -np.einsum("ij,ij->i", offsets[:-1], steps) / np.where(squared > 0, squared, 1)
    nearest = offsets[:-1] + np.clip(along, 0, 1)[:, None] * steps
    last, away = offsets[-1], -np.asarray(velocity, dtype=float)
    after = last + max(-float(last @ away) / float(away @ away), 0.0) * away
    return float(min(np.hypot(*nearest.T).min(), np.hypot(*after)))


def test_a_flight_past_one_window_keeps_its_separation_from_a_mover_that_crosses_it(
    city_client, wide_id
):
    # 422 not_on_city_map before: tracks on a city planned only in one window round the route
    start, goal = np.array([5.0, 5.0]), np.array([2995.0, 1995.0])
    crossing_s = 0.6 * float(np.hypot(*(goal - start))) / 4.0  # straight, at 4 m/s
    velocity = np.array([0.0, 3.0])
    mover_start = start + 0.6 * (goal - start) - velocity * crossing_s
    required = 1.1 + 2.0
    arrival_s = crossing_s / 0.6
    straight = [
        {"x": start[0], "y": start[1], "t": 0.0},
        {"x": goal[0], "y": goal[1], "t": arrival_s},
    ]
    assert closest_to_linear_mover(straight, mover_start, velocity) < required  # it is in the way
    mover = {
        "id": "crossing",
        "radius_m": 2.0,
        "position": mover_start.tolist(),
        "velocity": velocity.tolist(),
    }
    body = {"map_id": wide_id, "start": start.tolist(), "goal": goal.tolist()}
    answer = city_client.post("/v1/plan", json={**body, "moving_obstacles": [mover]})
    assert answer.status_code == 200, answer.text
    plan_body = answer.json()
    waypoints = plan_body["waypoints"]
    assert plan_body["reached"] and [waypoints[-1]["x"], waypoints[-1]["y"]] == goal.tolist()
    assert closest_to_linear_mover(waypoints, mover_start, velocity) >= required - 1e-6
    times = np.array([w["t"] for w in waypoints])
    flown = np.hypot(*np.diff([[w["x"], w["y"]] for w in waypoints], axis=0).T)
    assert times[0] == 0 and np.all(np.diff(times) >= 0)
    assert np.all(flown <= 4.0 * np.diff(times) + 1e-6)  # no jump across a cut
    assert plan_body["metrics"]["separations"][0]["distance_m"] >= required - 1e-6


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
    import service.flows.plan_job
    from service.app.allocator import give_back_freed_memory

    calls = []
    monkeypatch.setattr(
        service.flows.plan_job, "give_back_freed_memory", lambda: calls.append(1) or True
    )
    answer = city_client.post("/v1/plan", json={"map_id": city_id, "start": START, "goal": GOAL})
    assert answer.status_code == 200, answer.text
    assert calls == [1]  # once, after the windowed plan
    assert give_back_freed_memory()  # glibc (the image's libc): the trim is there to call


def test_a_deconflicted_flight_past_one_window_is_planned_and_accepted(city_client, wide_id):
    # 422 not_on_city_map before: intents, as movers, were planned only in one window round
    # the route
    departure = time.time() + 60.0
    url = f"/v1/airspace/{wide_id}/intents"
    # northwards along x = 1800, at y = 1200 when the straight flight is there (539 s, 4 m/s)
    crossing = [{"x": 1800, "y": 0, "t": 0}, {"x": 1800, "y": 2000, "t": 500}]
    first = city_client.post(url, json={"waypoints": crossing, "departure_at": departure + 239})
    assert first.status_code == 201, first.text
    straight_s = float(np.hypot(2990, 1990)) / 4.0
    straight = [{"x": 5, "y": 5, "t": 0}, {"x": 2995, "y": 1995, "t": straight_s}]
    refused = city_client.post(url, json={"waypoints": straight, "departure_at": departure})
    assert refused.status_code == 409, refused.text  # the intent is in the straight flight's way
    # (its suggestion flies at a level free of intents: planned without movers, as before)
    assert refused.json()["suggestion"] is not None, refused.text
    body = {"map_id": wide_id, "start": [5, 5], "goal": [2995, 1995], "deconflict": True}
    answer = city_client.post("/v1/plan", json={**body, "departure_at": departure})
    assert answer.status_code == 200, answer.text
    planned = answer.json()
    assert planned["reached"] and len(planned["metrics"]["separations"]) == 1
    # the store's exact 4D check is the oracle: the plan posted as answered is accepted
    waypoints = [{"x": w["x"], "y": w["y"], "t": w["t"]} for w in planned["waypoints"]]
    posted = {"waypoints": waypoints, "departure_at": planned["departure_at"]}
    accepted = city_client.post(url, json=posted)
    assert accepted.status_code == 201, accepted.text
