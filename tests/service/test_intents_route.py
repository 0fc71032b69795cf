"""Airspace intents over HTTP: accept or refuse (naming the conflict), list, release, expire."""

from __future__ import annotations

import time

import pytest

from planner import TimedPath
from planner.fleet.airspace import Motion, conflict_between


@pytest.fixture
def airspace(make_client, square_map, tmp_path):
    """A client on a fresh state folder, and the id of a 100 m map with a tower."""
    with make_client(state_dir=tmp_path, intent_margin_s=5.0) as client:
        map_id = client.post("/v1/maps", json=square_map()).json()["map_id"]
        yield client, map_id


def _intent(path, departure_at, **uav):
    points = [{"x": x, "y": y, "t": t} for x, y, t in path]
    return {"waypoints": points, "departure_at": departure_at, "uav": uav}


EAST = [(5, 20, 0), (95, 20, 22.5)]  # 4 m/s along y = 20
NORTH = [(20, 5, 0), (20, 95, 22.5)]  # crosses EAST at (20, 20) when both are 3.75 s out


def test_accept_list_and_release(airspace):
    client, map_id = airspace
    now = time.time()
    accepted = client.post(f"/v1/airspace/{map_id}/intents", json=_intent(EAST, now + 60))
    assert accepted.status_code == 201, accepted.text
    intent = accepted.json()
    assert accepted.headers["location"] == f"/v1/airspace/{map_id}/intents/{intent['intent_id']}"
    assert intent["arrival_at"] == pytest.approx(now + 60 + 22.5)
    assert intent["expires_at"] == pytest.approx(now + 60 + 22.5 + 5.0)
    assert [(w["x"], w["y"], w["t"]) for w in intent["waypoints"]] == EAST
    listed = client.get(f"/v1/airspace/{map_id}/intents").json()
    assert listed == {"map_id": map_id, "intents": [intent], "others": []}
    url = f"/v1/airspace/{map_id}/intents/{intent['intent_id']}"
    assert client.delete(url).status_code == 204
    assert client.get(f"/v1/airspace/{map_id}/intents").json()["intents"] == []
    gone = client.delete(url)
    assert gone.status_code == 404 and gone.json()["code"] == "unknown_intent"


def test_a_conflicting_intent_is_refused_and_names_the_accepted_one(airspace):
    client, map_id = airspace
    now = time.time() + 60
    first = client.post(f"/v1/airspace/{map_id}/intents", json=_intent(EAST, now)).json()
    # NORTH from 4 m further back, departing 1 s earlier: it still crosses at now + 3.75
    earlier = [(20, 1, 0), (20, 95, 23.5)]
    refused = client.post(f"/v1/airspace/{map_id}/intents", json=_intent(earlier, now - 1))
    assert refused.status_code == 409
    problem = refused.json()
    assert problem["code"] == "intent_conflict"
    assert problem["intent_id"] == first["intent_id"] and "obstacle_id" not in problem
    assert problem["time_s"] == pytest.approx(4.75)  # the request's clock: after its departure
    assert problem["conflict_at"] == pytest.approx(now + 3.75)  # UNIX seconds, as departure_at
    # the same path a minute later, or a wide berth, is fine
    later = client.post(f"/v1/airspace/{map_id}/intents", json=_intent(NORTH, now + 60))
    assert later.status_code == 201
    far = [(80, 5, 0), (80, 95, 22.5)]
    assert client.post(f"/v1/airspace/{map_id}/intents", json=_intent(far, now)).status_code == 201
    assert len(client.get(f"/v1/airspace/{map_id}/intents").json()["intents"]) == 3


def test_the_separation_is_both_radii_and_the_larger_safety_distance(airspace):
    client, map_id = airspace
    now = time.time() + 60
    assert (
        client.post(
            f"/v1/airspace/{map_id}/intents", json=_intent([(5, 20, 0), (95, 20, 22.5)], now)
        ).status_code
        == 201
    )
    beside = [(5, 24, 0), (95, 24, 22.5)]  # 4 m apart all along
    wide = _intent(beside, now, radius_m=1.0, safety_distance_m=3.0)  # 0.5 + 1 + 3 > 4
    assert client.post(f"/v1/airspace/{map_id}/intents", json=wide).status_code == 409
    narrow = _intent(beside, now, radius_m=1.0, safety_distance_m=2.0)  # 0.5 + 1 + 2 < 4
    assert client.post(f"/v1/airspace/{map_id}/intents", json=narrow).status_code == 201


def test_intents_expire_after_arrival_and_margin(make_client, square_map, tmp_path, manual_clock):
    with make_client(state_dir=tmp_path, intent_margin_s=0.5, clock=manual_clock.clock()) as client:
        map_id = client.post("/v1/maps", json=square_map()).json()["map_id"]
        url = f"/v1/airspace/{map_id}/intents"
        short = [(5, 20, 0), (9, 20, 1.0)]  # arrives 1 s after departure: expires 1.5 s after
        now = manual_clock.unix  # the service's clock, far from the wall clock's
        accepted = client.post(url, json=_intent(short, now))
        assert accepted.status_code == 201
        assert accepted.json()["expires_at"] == now + 1.5
        assert client.post(url, json=_intent(short, now)).status_code == 409
        back = [(9, 20, 0), (5, 20, 1.0)]  # departs from where the first one holds
        manual_clock.advance(1.4)  # 1.4 s after departure: holding at its last waypoint
        assert client.post(url, json=_intent(back, manual_clock.unix)).status_code == 409
        assert len(client.get(url).json()["intents"]) == 1
        manual_clock.advance(0.2)  # 1.6 s after departure: expired
        assert client.get(url).json()["intents"] == []
        assert client.post(url, json=_intent(back, manual_clock.unix)).status_code == 201


def test_bad_intents_and_unknown_maps(airspace):
    client, map_id = airspace
    backwards = _intent([(5, 20, 5), (95, 20, 1)], time.time())
    assert client.post(f"/v1/airspace/{map_id}/intents", json=backwards).status_code == 422
    unknown = client.get(f"/v1/airspace/{'0' * 64}/intents")
    assert unknown.status_code == 404 and unknown.json()["code"] == "unknown_map"


def _motion_of(answer, departure_s=0.0):
    times = [departure_s + w["t"] for w in answer["waypoints"]]
    points = [[w["x"], w["y"]] for w in answer["waypoints"]]
    return Motion("plan", 0.5, 0.6, TimedPath(points, times))


def test_deconflict_plans_around_every_active_intent(airspace):
    client, map_id = airspace
    now = time.time() + 120
    intent = client.post(f"/v1/airspace/{map_id}/intents", json=_intent(NORTH, now)).json()
    request = {"map_id": map_id, "start": [5, 20], "goal": [95, 20], "departure_at": now}
    blind = client.post("/v1/plan", json=request).json()
    seen = client.post("/v1/plan", json={**request, "deconflict": True})
    assert seen.status_code == 200, seen.text
    answer = seen.json()
    waypoints = intent["waypoints"]
    flown = TimedPath([[w["x"], w["y"]] for w in waypoints], [w["t"] for w in waypoints])
    reserved = Motion(intent["intent_id"], 0.5, 0.6, flown.held_until(flown.end_s + 5.0))
    assert conflict_between(_motion_of(blind), reserved) is not None  # the straight line meets it
    assert conflict_between(_motion_of(answer), reserved) is None
    assert [s["obstacle_id"] for s in answer["metrics"]["separations"]] == [intent["intent_id"]]
    assert answer["metrics"]["min_separation_m"] >= 1.6
    later = client.post("/v1/plan", json={**request, "departure_at": now + 600, "deconflict": True})
    assert later.json()["metrics"]["separations"] == []  # that intent is long gone by then
