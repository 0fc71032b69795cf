"""Airspace intents over HTTP: accept or refuse (naming the conflict), list, release, expire.

Since issue 20 the conflict rule is F3548's: volumes made from each path (buffered by its own
radius, safety distance and the position uncertainty; windows widened by the time
uncertainty) meet, instead of the closest approach of the two motions.
"""

from __future__ import annotations

import time

import pytest

from planner import Motion, TimedPath, conflict_between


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
    assert intent["arrival_at"] == pytest.approx(now + 60 + 22.5, abs=1e-6)
    # held 5 s (the margin) at the end: the last volume's end
    assert intent["expires_at"] == pytest.approx(now + 60 + 22.5 + 5.0, abs=1e-6)
    assert [(w["x"], w["y"], w["t"]) for w in intent["waypoints"]] == EAST
    assert {w["z"] for w in intent["waypoints"]} == {30.0}  # the default cruise height
    listed = client.get(f"/v1/airspace/{map_id}/intents").json()
    assert listed == {"map_id": map_id, "intents": [intent], "others": []}
    url = f"/v1/airspace/{map_id}/intents/{intent['intent_id']}"
    assert client.delete(url, params={"ovn": intent["ovn"]}).status_code == 204
    assert client.get(f"/v1/airspace/{map_id}/intents").json()["intents"] == []
    gone = client.delete(url, params={"ovn": intent["ovn"]})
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
    # when the two volumes that meet first overlap in time: no later than the crossing itself
    # (now + 3.75), no earlier than either window can start (departure less 5 s uncertainty)
    assert now - 1 - 5.0 <= problem["conflict_at"] <= now + 3.75  # UNIX seconds
    assert problem["time_s"] == pytest.approx(problem["conflict_at"] - (now - 1), abs=1e-6)
    # the same path a minute later, or a wide berth, is fine
    later = client.post(f"/v1/airspace/{map_id}/intents", json=_intent(NORTH, now + 60))
    assert later.status_code == 201
    far = [(5, 80, 0), (95, 80, 22.5)]  # 60 m north of EAST all along
    assert client.post(f"/v1/airspace/{map_id}/intents", json=_intent(far, now)).status_code == 201
    assert len(client.get(f"/v1/airspace/{map_id}/intents").json()["intents"]) == 3


@pytest.mark.parametrize(
    ("uncertainty_m", "gap_m", "safety_m", "status"),
    [
        (0.0, 4.0, 3.0, 409),  # 0.5 + 0.6 + 1 + 3 > 4
        (0.0, 4.0, 2.0, 409),  # 0.5 + 0.6 + 1 + 2 > 4: the motion check took the larger safety
        (0.0, 4.3, 1.8, 201),  # (0.5 + 0.6 + 1 + 1.8) x 1.05 < 4.3
        (2.0, 6.6, 0.6, 409),  # 0.5 + 0.6 + 2 and 1 + 0.6 + 2: 6.7 > 6.6
        (2.0, 7.1, 0.6, 201),  # 6.7 x 1.05 < 7.1
    ],
)
def test_the_separation_is_each_reach_and_each_uncertainty(
    make_client, square_map, tmp_path, uncertainty_m, gap_m, safety_m, status
):
    """Two volumes keep each path's radius, safety distance and the position uncertainty.

    Their outlines circumscribe those reaches with a few vertices: at most 5 % wider.
    """
    settings = {"intent_position_uncertainty_m": uncertainty_m, "state_dir": tmp_path}
    with make_client(**settings) as client:
        map_id = client.post("/v1/maps", json=square_map()).json()["map_id"]
        url = f"/v1/airspace/{map_id}/intents"
        now = time.time() + 60
        assert client.post(url, json=_intent([(5, 20, 0), (95, 20, 22.5)], now)).status_code == 201
        beside = [(5, 20 + gap_m, 0), (95, 20 + gap_m, 22.5)]
        sent = _intent(beside, now, radius_m=1.0, safety_distance_m=safety_m)
        assert client.post(url, json=sent).status_code == status


def test_intents_expire_after_arrival_and_margin(make_client, square_map, tmp_path, manual_clock):
    settings = {"intent_margin_s": 0.5, "intent_time_uncertainty_s": 0.0}
    with make_client(state_dir=tmp_path, clock=manual_clock.clock(), **settings) as client:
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


def test_deconflict_at_a_level_keeps_off_an_intent_at_that_level(airspace):
    client, map_id = airspace
    now = time.time() + 120
    # at 30 m, as the plan: along x = 50, at y = 20 when the plan gets there (10 s climbing)
    crossing = _intent([(50, 5, 0), (50, 95, 22.5)], now + 10 + 45 / 4 - 3.75)
    intent = client.post(f"/v1/airspace/{map_id}/intents", json=crossing).json()
    uav = {"altitude": {"min_m": 30, "cruise_m": 30}}
    request = {"map_id": map_id, "start": [5, 20], "goal": [95, 20], "departure_at": now}
    blind = client.post("/v1/plan", json={**request, "uav": uav}).json()
    seen = client.post("/v1/plan", json={**request, "uav": uav, "deconflict": True})
    assert seen.status_code == 200, seen.text
    answer = seen.json()
    assert [w["z"] for w in blind["waypoints"]] == [0, 30, 30, 0]
    heights = [w["z"] for w in answer["waypoints"]]
    assert heights[0] == 0 and heights[-1] == 0 and set(heights[1:-1]) == {30}  # one level
    assert answer["metrics"]["climb_m"] == 30  # its legs flown (a flat plan has none)
    waypoints = intent["waypoints"]
    offset = crossing["departure_at"] - now  # its times are from its own departure
    times = [offset + w["t"] for w in waypoints]
    flown = TimedPath([[w["x"], w["y"]] for w in waypoints], times)
    reserved = Motion(intent["intent_id"], 0.5, 0.6, flown.held_until(flown.end_s + 5.0))
    assert conflict_between(_motion_of(blind), reserved) is not None  # the level stretch meets it
    later = answer["departure_at"] - now
    assert conflict_between(_motion_of(answer, later), reserved) is None
    assert [s["obstacle_id"] for s in answer["metrics"]["separations"]] == [intent["intent_id"]]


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
    # the plan departs when its volumes clear the intent's (later than asked, if it must)
    assert answer["departure_at"] >= now
    assert conflict_between(_motion_of(answer, answer["departure_at"] - now), reserved) is None
    assert [s["obstacle_id"] for s in answer["metrics"]["separations"]] == [intent["intent_id"]]
    assert answer["metrics"]["min_separation_m"] >= 1.6
    later = client.post("/v1/plan", json={**request, "departure_at": now + 600, "deconflict": True})
    assert later.json()["metrics"]["separations"] == []  # that intent is long gone by then
