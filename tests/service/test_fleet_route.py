"""POST /v1/fleet/plan: deconflicted plans over HTTP, per-mission problems, intents avoided."""

from __future__ import annotations

import threading
import time

import pytest

import planner.fleet.maps as fleet_maps
from planner import Motion, TimedPath, conflicting_pairs
from service.flows import fleet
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
    assert north["waypoints"][0] == {"x": 50, "y": 10, "z": 30, "t": 0}  # at its cruise height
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


def test_a_mission_over_its_budget_fails_alone_with_planning_timeout(make_client, monkeypatch):
    """The east mission's plan holds until its deadline (20 s at most): the mission budget ends
    it, not the per-plan deadline nor the fleet's, and the north mission still plans."""
    real = fleet_maps.plan

    def held_for_east(city, start, goal, **options):
        if tuple(start) == (10.0, 50.0):
            for _ in range(2_000):
                options["deadline"].check("held")
                threading.Event().wait(0.01)
        return real(city, start, goal, **options)

    monkeypatch.setattr(fleet_maps, "plan", held_for_east)
    with make_client(fleet_mission_budget_s=0.2, planning_deadline_s=30) as client:
        answer = client.post("/v1/fleet/plan", json={"map": OPEN, "missions": [EAST, NORTH]})
    east, north = answer.json()["plans"]
    assert east["error"]["code"] == "planning_timeout", east
    assert "deadline of 0.2 s" in east["error"]["detail"]
    assert north["reached"] and north["method"] == "solo"


def test_fleets_use_at_most_their_share_of_the_threads(make_client, monkeypatch):
    """Two planning threads, half for fleets: while two fleets are held, a plan gets a thread."""
    started, release = [], threading.Event()
    real = fleet.run_fleet

    def held(*args):
        started.append(1)
        assert release.wait(30)
        return real(*args)

    monkeypatch.setattr(fleet, "run_fleet", held)
    settings = {"planning_threads": 2, "fleet_thread_share": 0.5, "planning_deadline_s": 3}
    with make_client(**settings) as client:
        request = {"map": OPEN, "missions": [EAST]}
        answers: list = []
        fleets = [
            threading.Thread(
                target=lambda: answers.append(client.post("/v1/fleet/plan", json=request))
            )
            for _ in range(2)
        ]
        for thread in fleets:
            thread.start()
        try:
            work = client.app.state.runtime.work
            for _ in range(3_000):  # both admitted, one running: 30 s at most
                if work.in_flight == 2 and started:
                    break
                threading.Event().wait(0.01)
            assert work.in_flight == 2 and started
            ends = {k: EAST[k] for k in ("start", "goal")}
            plan = client.post("/v1/plan", json={"map": OPEN, **ends})
            assert plan.status_code == 200, plan.text
            assert len(started) == 1  # the second fleet waits for the fleets' thread
        finally:
            release.set()
            for thread in fleets:
                thread.join(60)
    assert [answer.status_code for answer in answers] == [200, 200]
