"""POST /v1/fleet/plan: deconflicted plans over HTTP, per-mission problems, intents avoided."""

from __future__ import annotations

import time

import pytest

from planner import TimedPath
from planner.fleet.airspace import Motion, conflicting_pairs
from service.schemas.fleet import FleetRequest

OPEN = {"bounds": [0, 0, 100, 100], "obstacles": []}
EAST = {"id": "east", "start": [10, 50], "goal": [90, 50]}
NORTH = {"id": "north", "start": [50, 10], "goal": [50, 90]}


@pytest.fixture
def fleet_client(make_client, tmp_path):
    with make_client(state_dir=tmp_path, intent_margin_s=10.0) as client:
        yield client


def _motions(answer, hold_s):
    """The answer's plans as motions on the fleet clock, held at the goal for ``hold_s``."""
    motions = []
    for item in answer["plans"]:
        if item["waypoints"] is None:
            continue
        times = [item["departure_s"] + w["t"] for w in item["waypoints"]]
        points = [[w["x"], w["y"]] for w in item["waypoints"]]
        held = TimedPath(points, times).held_until(times[-1] + hold_s)
        motions.append(Motion(item["id"], 0.5, 0.6, held))
    return motions


def test_crossing_missions_come_back_deconflicted(fleet_client):
    answer = fleet_client.post("/v1/fleet/plan", json={"map": OPEN, "missions": [EAST, NORTH]})
    assert answer.status_code == 200, answer.text
    body = answer.json()
    assert (body["planned"], body["failed"], body["conflicts"]) == (2, 0, 0)
    assert body["solo_conflicts"] == 1
    east, north = body["plans"]
    assert (east["id"], east["method"], east["delay_s"]) == ("east", "solo", 0)
    assert north["method"] == "time_aware" and north["delay_s"] > 0
    assert north["waypoints"][0] == {"x": 50, "y": 10, "t": 0}
    assert north["waypoints"][-1]["x"] == 50 and north["waypoints"][-1]["y"] == 90
    assert north["metrics"]["length_m"] >= 80
    assert body["makespan_s"] == pytest.approx(north["waypoints"][-1]["t"])
    assert conflicting_pairs(_motions(body, hold_s=10.0)) == []


def test_active_intents_are_planned_around(fleet_client):
    map_id = fleet_client.post("/v1/maps", json=OPEN).json()["map_id"]
    now = time.time() + 30
    crossing = {
        "waypoints": [{"x": 50, "y": 90, "t": 0}, {"x": 50, "y": 10, "t": 20}],
        "departure_at": now,
    }
    assert fleet_client.post(f"/v1/airspace/{map_id}/intents", json=crossing).status_code == 201
    request = {"map_id": map_id, "missions": [EAST], "departure_at": now}
    body = fleet_client.post("/v1/fleet/plan", json=request).json()
    assert body["intents_avoided"] == 1 and body["solo_conflicts"] == 1
    (east,) = body["plans"]
    assert east["method"] != "solo" and body["conflicts"] == 0
    intent = Motion("i", 0.5, 0.6, TimedPath([[50, 90], [50, 10], [50, 10]], [0.0, 20.0, 30.0]))
    assert conflicting_pairs([*_motions(body, hold_s=10.0), intent]) == []
    ignoring = fleet_client.post("/v1/fleet/plan", json={**request, "avoid_intents": False})
    assert ignoring.json()["intents_avoided"] == 0
    assert ignoring.json()["plans"][0]["method"] == "solo"


def test_a_mission_that_cannot_plan_has_its_problem_and_the_others_plan(fleet_client):
    tower = {"id": "tower", "polygon": [[40, 40], [60, 40], [60, 60], [40, 60]]}
    city = {"bounds": [0, 0, 100, 100], "obstacles": [tower]}
    bad = {"id": "bad", "start": [50, 50], "goal": [90, 90]}
    ok = {"id": "ok", "start": [10, 20], "goal": [90, 20]}
    body = fleet_client.post("/v1/fleet/plan", json={"map": city, "missions": [ok, bad]}).json()
    assert (body["planned"], body["failed"]) == (1, 1)
    problem = body["plans"][1]["error"]
    assert (problem["code"], problem["field"]) == ("start_in_obstacle", "missions[1].start")
    assert body["plans"][0]["reached"]


def test_limits_and_validation(make_client, tmp_path):
    with make_client(state_dir=tmp_path, max_batch_size=2) as client:
        many = [{**EAST, "id": f"m{k}"} for k in range(3)]
        too_many = client.post("/v1/fleet/plan", json={"map": OPEN, "missions": many})
        assert too_many.status_code == 422 and too_many.json()["code"] == "batch_too_large"
        twins = client.post("/v1/fleet/plan", json={"map": OPEN, "missions": [EAST, EAST]})
        assert twins.status_code == 422 and twins.json()["code"] == "validation_error"


def test_the_documented_example_plans(client):
    example = FleetRequest.model_config["json_schema_extra"]["examples"][0]
    body = client.post("/v1/fleet/plan", json=example).json()
    assert body["planned"] == len(example["missions"]) and body["conflicts"] == 0
