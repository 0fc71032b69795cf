"""A refused change answered with a plan: the 409 of ``PUT .../intents/{id}`` carries a suggestion.

The oracles are the service's own acceptance (the suggested body PUT at once is 200: the store's
exact 4D check said so, and its compare-and-set took the ovn the body carries), the intent as
``GET`` reads it (its ovn, unchanged by the refusal), and the heights of the volume bands by
hand (a level 15 m above: the bands 25-35 m and 40-50 m do not meet).
"""

from __future__ import annotations

import threading
import time
import uuid

import pytest

from service.app.suggestion_lane import SuggestionLane
from service.flows.suggestions import BUSY_REASON, EXTENTS_REASON, NO_WAYPOINTS_REASON
from service.schemas.utm import Volume4D
from tests.service.intent_airspace import held_planner

NOW = 1_800_000_000.0  # the manual clock's UNIX time
EAST = [(5, 100, 0), (195, 100, 19)]  # 10 m/s along y = 100
NORTH = [(100, 5, 0), (100, 195, 19)]  # crosses EAST at (100, 100) as EAST passes


def _map():
    """200 m georeferenced, a 1 m box in a corner under a fresh id (an airspace of its own)."""
    corner = [[0, 199], [1, 199], [1, 200], [0, 200]]
    return {
        "bounds": [0, 0, 200, 200],
        "obstacles": [{"id": uuid.uuid4().hex, "polygon": corner}],
        "origin": {"lon": 9.9937, "lat": 53.5511},
    }


def _flight(path, cruise_m=None):
    body = {"waypoints": [{"x": x, "y": y, "t": t} for x, y, t in path], "departure_at": NOW}
    return body if cruise_m is None else {**body, "uav": {"cruise_altitude_m": cruise_m}}


def _post(client, map_id, body):
    answer = client.post(f"/v1/airspace/{map_id}/intents", json=body)
    assert answer.status_code == 201, answer.text
    return answer.json()


def _put(client, map_id, intent_id, body):
    return client.put(f"/v1/airspace/{map_id}/intents/{intent_id}", json=body)


@pytest.fixture
def crossing(make_client, manual_clock, store_settings):
    """EAST at 30 m, and the caller's own NORTH at 45 m (clear of it): the client and both."""
    with make_client(clock=manual_clock.clock(), **store_settings) as client:
        map_id = client.post("/v1/maps", json=_map()).json()["map_id"]
        _post(client, map_id, _flight(EAST))
        mine = _post(client, map_id, _flight(NORTH, cruise_m=45.0))
        yield client, map_id, mine


def test_a_refused_changes_suggestion_put_at_once_is_accepted(crossing):
    client, map_id, mine = crossing
    # down to 30 m, EAST's level: refused, with the way out
    refused = _put(client, map_id, mine["intent_id"], {"ovn": mine["ovn"], **_flight(NORTH)})
    assert refused.status_code == 409 and refused.json()["code"] == "intent_conflict"
    problem = refused.json()
    assert problem.get("suggestion") is not None, problem.get("suggestion_reason")
    assert "suggestion_reason" not in problem
    suggestion = problem["suggestion"]
    assert suggestion["intent_id"] == mine["intent_id"]  # PUT it there
    body = suggestion["body"]
    current = client.get(f"/v1/airspace/{map_id}/intents/{mine['intent_id']}").json()
    assert body["ovn"] == mine["ovn"] == current["ovn"] and current["version"] == mine["version"]
    ends = body["waypoints"][0], body["waypoints"][-1]
    assert [(point["x"], point["y"]) for point in ends] == [(100, 5), (100, 195)]
    # 45 m, where its own version is: being replaced, that one is in nobody's way (counted,
    # 45 m would be as crowded as 30 m and the suggestion would climb to 60 m, the free one)
    assert {point["z"] for point in body["waypoints"]} == {45.0}
    assert body["departure_at"] == NOW
    changed = _put(client, map_id, mine["intent_id"], body)
    assert changed.status_code == 200, changed.text
    answer = changed.json()
    assert answer["version"] == mine["version"] + 1 and answer["ovn"] != mine["ovn"]
    took = [Volume4D.model_validate(volume) for volume in answer["volumes"]]
    assert took == [Volume4D.model_validate(volume) for volume in suggestion["extents"]]


def test_a_suggestion_put_after_the_airspace_changed_is_refused_with_a_new_one(crossing):
    client, map_id, mine = crossing
    refused = _put(client, map_id, mine["intent_id"], {"ovn": mine["ovn"], **_flight(NORTH)})
    body = refused.json()["suggestion"]["body"]
    # meanwhile a higher priority intent takes that way at that level (accepted over its own)
    _post(client, map_id, {**_flight(NORTH, cruise_m=45.0), "priority": 1})
    again = _put(client, map_id, mine["intent_id"], body)
    assert again.status_code == 409 and again.json()["code"] == "intent_conflict"
    second = again.json()["suggestion"]
    assert second is not None and second["body"]["ovn"] == mine["ovn"]  # still the current one
    assert _put(client, map_id, mine["intent_id"], second["body"]).status_code == 200


def test_a_change_sent_as_extents_gets_a_null_suggestion_with_the_reason(crossing):
    client, map_id, mine = crossing
    east = client.get(f"/v1/airspace/{map_id}/intents").json()["intents"]
    (taken,) = [i for i in east if i["intent_id"] != mine["intent_id"]]
    change = {"ovn": mine["ovn"], "extents": taken["volumes"]}
    refused = _put(client, map_id, mine["intent_id"], change)
    assert refused.status_code == 409 and refused.json()["code"] == "intent_conflict"
    assert refused.json()["suggestion"] is None
    assert refused.json()["suggestion_reason"] == EXTENTS_REASON


def test_a_change_of_state_alone_gets_a_null_suggestion_with_the_reason(crossing):
    client, map_id, mine = crossing
    # a higher priority intent at 45 m is accepted over it: activating it is then refused
    _post(client, map_id, {**_flight(EAST, cruise_m=45.0), "priority": 1})
    change = {"ovn": mine["ovn"], "state": "Activated"}
    refused = _put(client, map_id, mine["intent_id"], change)
    assert refused.status_code == 409 and refused.json()["code"] == "intent_conflict"
    assert refused.json()["suggestion"] is None
    assert refused.json()["suggestion_reason"] == NO_WAYPOINTS_REASON


def test_a_refused_change_that_finds_the_lane_taken_is_answered_at_once(crossing):
    client, map_id, mine = crossing
    lane = SuggestionLane(0.25, clock=lambda: 0.0)  # held still: a run of 0 s rests 0 s
    client.app.state.runtime.suggestion_lane = lane
    change = {"ovn": mine["ovn"], **_flight(NORTH)}
    assert lane.enter()  # another refusal's suggestion is being planned
    try:
        busy = _put(client, map_id, mine["intent_id"], change)
    finally:
        lane.leave()
    assert busy.status_code == 409 and busy.json()["suggestion"] is None
    assert busy.json()["suggestion_reason"] == BUSY_REASON
    again = _put(client, map_id, mine["intent_id"], change)  # the lane is free again
    assert again.status_code == 409 and again.json()["suggestion"] is not None


def test_a_refused_changes_suggestion_keeps_to_the_deadline(make_client, manual_clock, tmp_path):
    settings = {"state_dir": tmp_path, "intent_suggestion_deadline_s": 1e-9}
    with make_client(clock=manual_clock.clock(), **settings) as client:
        map_id = client.post("/v1/maps", json=_map()).json()["map_id"]
        _post(client, map_id, _flight(EAST))
        mine = _post(client, map_id, _flight(NORTH, cruise_m=45.0))
        refused = _put(client, map_id, mine["intent_id"], {"ovn": mine["ovn"], **_flight(NORTH)})
    assert refused.status_code == 409 and refused.json()["suggestion"] is None
    assert refused.json()["suggestion_reason"].startswith("no suggestion (planning_timeout)")


def test_a_refused_changes_suggestion_handed_out_later_is_put_at_once(crossing, monkeypatch):
    # a check arriving while the change's suggestion plans has the refusal answered at once;
    # the suggestion read from its URL is PUT to the same intent with the same ovn, and taken
    client, map_id, mine = crossing
    entered, release = held_planner(monkeypatch)
    answers = {}
    change = {"ovn": mine["ovn"], **_flight(NORTH)}
    refusal = threading.Thread(
        target=lambda: answers.update(refused=_put(client, map_id, mine["intent_id"], change))
    )
    refusal.start()
    try:
        assert entered.wait(30)
        _post(client, map_id, {**_flight([(5, 50, 0), (195, 50, 19)]), "departure_at": NOW + 3e3})
        refusal.join(30)
        assert not refusal.is_alive()
    finally:
        release.set()
        refusal.join(60)
    url = answers["refused"].json()["suggestion_url"]
    deadline = time.monotonic() + 30
    while (kept := client.get(url)).status_code == 202 and time.monotonic() < deadline:
        time.sleep(0.05)
    suggestion = kept.json()["suggestion"]
    assert suggestion["intent_id"] == mine["intent_id"] and suggestion["body"]["ovn"] == mine["ovn"]
    changed = _put(client, map_id, mine["intent_id"], suggestion["body"])
    assert changed.status_code == 200, changed.text
