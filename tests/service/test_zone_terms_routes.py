"""departure_at and authorizations on every planning route: batches, fleets, streams, sessions.

Each route plans on :mod:`tests.service.zone_terms_map`'s map for each of its cases and must
cross exactly the boxes the case says (through the zone needing authorisation when the request
names it, round it when not; through the timed zone when the departure is outside its period).
``POST /v1/plan`` answers the same, and the routes refuse a bad value as it does.
"""

from __future__ import annotations

from typing import Any

import pytest

from tests.service.conftest import ManualClock, running
from tests.service.replan_requests import stream_events
from tests.service.zone_terms_map import (
    AUTH_ZONE,
    CASE_IDS,
    CASES,
    GOAL,
    INSIDE,
    START,
    crossings,
    reaches_goal,
    zone_map,
)


@pytest.fixture(scope="module")
def app():
    with running(clock=ManualClock().clock()) as client:
        yield client


@pytest.fixture(scope="module")
def map_id(app) -> str:
    response = app.post("/v1/maps", json=zone_map())
    assert response.status_code == 201, response.text
    assert response.json()["ignored"] == []  # the zone file's zone is read, not left out
    return response.json()["map_id"]


def _ok(response) -> dict[str, Any]:
    assert response.status_code == 200, response.text
    return response.json()


def _ends(map_id: str) -> dict[str, Any]:
    return {"map_id": map_id, "start": START, "goal": GOAL}


cases = pytest.mark.parametrize(("terms", "crossed"), CASES, ids=CASE_IDS)


@cases
def test_the_plan_route_crosses_what_the_case_says(app, map_id, terms, crossed):
    waypoints = _ok(app.post("/v1/plan", json={**_ends(map_id), **terms}))["waypoints"]
    assert crossings(waypoints) == crossed and reaches_goal(waypoints)


@cases
def test_a_batch_takes_one_set_of_terms_for_every_pair(app, map_id, terms, crossed):
    pair = {"start": START, "goal": GOAL}
    body = {"map_id": map_id, "pairs": [{**pair, "id": "a"}, {**pair, "id": "b"}], **terms}
    answer = _ok(app.post("/v1/plan/batch", json=body))
    assert answer["succeeded"] == 2
    for result in answer["results"]:
        assert crossings(result["waypoints"]) == crossed and reaches_goal(result["waypoints"])


@cases
def test_a_fleet_mission_takes_its_authorisations_and_the_fleets_departure(
    app, map_id, terms, crossed
):
    mission = {"id": "m", "start": START, "goal": GOAL}
    if "authorizations" in terms:
        mission["authorizations"] = terms["authorizations"]
    body = {"map_id": map_id, "missions": [mission], "departure_at": terms["departure_at"]}
    (plan,) = _ok(app.post("/v1/fleet/plan", json=body))["plans"]
    assert crossings(plan["waypoints"]) == crossed and reaches_goal(plan["waypoints"])


@pytest.mark.parametrize("reserve", [False, True], ids=["planned", "reserved"])
def test_each_mission_has_the_zones_of_its_own_departure_and_authorisations(map_id, reserve):
    # a: departs in the timed zone's period, authorised for the other zone; b: four hours later
    # (after the period), not authorised. A fresh app whose now is the fleet's departure (an
    # intent departs within a week), the reserved intents staying in its store.
    early = {"id": "a", "start": START, "goal": GOAL, "authorizations": [AUTH_ZONE]}
    late = {"id": "b", "start": START, "goal": GOAL, "departure_s": 4 * 3600}
    body = {"map_id": map_id, "missions": [early, late], "departure_at": INSIDE}
    with running(clock=ManualClock(INSIDE).clock()) as app:
        assert app.post("/v1/maps", json=zone_map()).json()["map_id"] == map_id
        answer = _ok(app.post("/v1/fleet/plan", json={**body, "reserve": reserve}))
    assert answer["planned"] == 2, answer
    a, b = answer["plans"]
    assert crossings(a["waypoints"]) == (True, False)
    assert crossings(b["waypoints"]) == (False, True)
    if reserve:
        assert answer["reservation"]["reserved"] is True


@cases
def test_a_stream_takes_the_terms_for_its_plan_and_its_flight(app, map_id, terms, crossed):
    events = stream_events(app, {**_ends(map_id), **terms})
    names = [name for name, _, _ in events]
    assert names[0] == "plan" and names[-1] == "done" and "replan" not in names
    plan, done = events[0][2]["plan"], events[-1][2]
    assert done["status"] == "reached"
    assert crossings(plan["waypoints"]) == crossed and reaches_goal(plan["waypoints"])
    assert crossings(done["waypoints"]) == crossed and reaches_goal(done["waypoints"])


@cases
def test_a_session_takes_the_terms_in_its_start_message(app, map_id, terms, crossed):
    with app.websocket_connect("/v1/replan/ws") as ws:
        ws.send_json({"type": "start", **_ends(map_id), **terms})
        reply = ws.receive_json()
    assert reply["type"] == "plan", reply
    waypoints = reply["plan"]["waypoints"]
    assert crossings(waypoints) == crossed and reaches_goal(waypoints)


BAD_TERMS = [
    {"departure_at": -1},
    {"departure_at": "soon"},
    {"authorizations": [""]},
    {"authorizations": ["x" * 201]},
    {"authorizations": ["x"] * 1_001},
    {"authorizations": "HH-AUTH-1"},
]


def _errors(problem: dict[str, Any], prefix: str = "") -> list[dict[str, Any]]:
    assert problem["code"] == "validation_error", problem
    return [{**e, "field": e["field"].removeprefix(prefix)} for e in problem["errors"]]


@pytest.mark.parametrize("bad", BAD_TERMS)
def test_a_bad_value_is_refused_everywhere_as_a_plan_refuses_it(app, map_id, bad):
    refused = app.post("/v1/plan", json={**_ends(map_id), **bad})
    assert refused.status_code == 422
    expected = _errors(refused.json())
    pair = {"start": START, "goal": GOAL}
    batch = app.post("/v1/plan/batch", json={"map_id": map_id, "pairs": [pair], **bad})
    assert (batch.status_code, _errors(batch.json())) == (422, expected)
    stream = app.post("/v1/replan/stream", json={**_ends(map_id), **bad})
    assert (stream.status_code, _errors(stream.json())) == (422, expected)
    with app.websocket_connect("/v1/replan/ws") as ws:
        ws.send_json({"type": "start", **_ends(map_id), **bad})
        reply = ws.receive_json()
    assert reply["type"] == "error" and _errors(reply["problem"]) == expected
    if "authorizations" in bad:  # a fleet's are its missions'
        mission = {"id": "m", **pair, **bad}
        fleet = app.post("/v1/fleet/plan", json={"map_id": map_id, "missions": [mission]})
        assert fleet.status_code == 422
        assert _errors(fleet.json(), prefix="missions[0].") == expected
