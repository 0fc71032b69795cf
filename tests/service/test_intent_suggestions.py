"""A conflict answered with a plan: the 409's suggestion, and deconflict plans' volumes.

The oracles are the service's own acceptance (a suggestion or a deconflicted plan posted at
once is 201: the store's exact 4D check said so), uas-standards' F3548 types, and geometry by
hand (how far a path stays from a square).
"""

from __future__ import annotations

import threading

import implicitdict
import numpy as np
import pytest
import shapely
from uas_standards.astm.f3548.v21.api import Volume4D as StandardVolume4D

from planner import LocalFrame
from service.app.suggestion_lane import SuggestionLane
from service.flows import suggestions
from service.flows.suggestions import BUSY_REASON, EXTENTS_REASON
from service.schemas.utm import Volume4D

NOW = 1_800_000_000.0  # 2027-01-15T08:00:00Z on the manual clock
LON0, LAT0 = 9.9937, 53.5511
SQUARE = [(80.0, 80.0), (120.0, 80.0), (120.0, 120.0), (80.0, 120.0)]  # on the straight line


@pytest.fixture
def airspace(make_client, manual_clock, tmp_path):
    """A client on the manual clock, and a 200 m georeferenced map without obstacles."""
    with make_client(state_dir=tmp_path, clock=manual_clock.clock()) as client:
        body = {"bounds": [0, 0, 200, 200], "obstacles": [], "origin": {"lon": LON0, "lat": LAT0}}
        map_id = client.post("/v1/maps", json=body).json()["map_id"]
        yield client, map_id


def _waypoints(path):
    return [{"x": x, "y": y, "t": t} for x, y, t in path]


def _post(client, map_id, body):
    return client.post(f"/v1/airspace/{map_id}/intents", json=body)


def _square_extent(start_s, end_s, outline=SQUARE, band=(0.0, 120.0)):
    """An F3548 volume (by default the square from 0 to 120 m W84: the map's ground is 0)."""
    lon, lat = LocalFrame(LON0, LAT0).to_lonlat(*np.array(outline, dtype=float).T)
    corners = [{"lng": float(a), "lat": float(b)} for a, b in zip(lon, lat, strict=True)]
    iso = "2027-01-15T08:{:02d}:{:02d}Z"
    return {
        "volume": {
            "outline_polygon": {"vertices": corners},
            "altitude_lower": {"value": band[0], "reference": "W84", "units": "M"},
            "altitude_upper": {"value": band[1], "reference": "W84", "units": "M"},
        },
        "time_start": {"value": iso.format(*divmod(int(start_s), 60)), "format": "RFC3339"},
        "time_end": {"value": iso.format(*divmod(int(end_s), 60)), "format": "RFC3339"},
    }


def _deconflict(client, map_id, start, goal, **extra):
    body = {"map_id": map_id, "start": start, "goal": goal, "deconflict": True, **extra}
    answer = client.post("/v1/plan", json=body)
    assert answer.status_code == 200, answer.text
    return answer.json()


def test_a_refused_intents_suggestion_posted_at_once_is_accepted(airspace):
    client, map_id = airspace
    east = _post(client, map_id, {"waypoints": _waypoints([(5, 100, 0), (195, 100, 19)])})
    assert east.status_code == 201, east.text
    north = {"waypoints": _waypoints([(100, 5, 0), (100, 195, 19)]), "departure_at": NOW}
    refused = _post(client, map_id, north)
    assert refused.status_code == 409 and refused.json()["code"] == "intent_conflict"
    suggestion = refused.json()["suggestion"]
    assert "suggestion_reason" not in refused.json()
    body = suggestion["body"]
    # the same mission: the first waypoint to the last, not earlier; at the level above, where
    # no intent is (30 m + 15 m: the bands 25-35 m and 40-50 m do not meet)
    assert (body["waypoints"][0]["x"], body["waypoints"][0]["y"]) == (100, 5)
    assert (body["waypoints"][-1]["x"], body["waypoints"][-1]["y"]) == (100, 195)
    assert {point["z"] for point in body["waypoints"]} == {45.0}
    assert body["uav"]["cruise_altitude_m"] == 45.0
    assert body["departure_at"] == NOW
    arrival = body["departure_at"] + body["waypoints"][-1]["t"]
    assert suggestion["arrival_at"] == pytest.approx(arrival, abs=1e-6)
    assert suggestion["later_s"] == pytest.approx(arrival - (NOW + 19), abs=1e-6)
    for volume in suggestion["extents"]:
        implicitdict.ImplicitDict.parse(volume, StandardVolume4D)
    accepted = _post(client, map_id, body)
    assert accepted.status_code == 201, accepted.text
    took = [Volume4D.model_validate(volume) for volume in accepted.json()["volumes"]]
    assert took == [Volume4D.model_validate(volume) for volume in suggestion["extents"]]


def test_with_every_other_level_taken_the_suggestion_waits_its_turn_at_its_own(airspace):
    client, map_id = airspace
    east = {"waypoints": _waypoints([(5, 100, 0), (195, 100, 47.5)]), "departure_at": NOW}
    assert _post(client, map_id, east).status_code == 201
    # the whole map from 36 m up, for ten minutes: every level above 30 m is taken
    above = _square_extent(0, 600, [(0, 0), (200, 0), (200, 200), (0, 200)], (36.0, 130.0))
    assert _post(client, map_id, {"extents": [above]}).status_code == 201
    north = {"waypoints": _waypoints([(100, 5, 0), (100, 195, 47.5)]), "departure_at": NOW}
    refused = _post(client, map_id, north)
    assert refused.status_code == 409
    suggestion = refused.json()["suggestion"]
    body = suggestion["body"]
    assert {point["z"] for point in body["waypoints"]} == {30.0}
    # at 4 m/s it reaches y = 100 when east (4 m/s too) does: it must give way, later
    assert suggestion["later_s"] > 0
    assert _post(client, map_id, body).status_code == 201


def test_an_intent_sent_as_extents_gets_a_null_suggestion_with_the_reason(airspace):
    client, map_id = airspace
    square = _square_extent(60, 600)
    assert _post(client, map_id, {"extents": [square]}).status_code == 201
    refused = _post(client, map_id, {"extents": [square]})
    assert refused.status_code == 409
    problem = refused.json()
    assert problem["suggestion"] is None and problem["suggestion_reason"] == EXTENTS_REASON


def test_the_suggestion_keeps_to_the_deadline(make_client, manual_clock, tmp_path):
    settings = {"state_dir": tmp_path, "intent_suggestion_deadline_s": 1e-9}
    with make_client(clock=manual_clock.clock(), **settings) as client:
        map_id = client.post("/v1/maps", json={"bounds": [0, 0, 200, 200]}).json()["map_id"]
        east = {"waypoints": _waypoints([(5, 100, 0), (195, 100, 19)]), "departure_at": NOW}
        assert _post(client, map_id, east).status_code == 201
        north = {"waypoints": _waypoints([(100, 5, 0), (100, 195, 19)]), "departure_at": NOW}
        refused = _post(client, map_id, north)
    assert refused.status_code == 409 and refused.json()["code"] == "intent_conflict"
    assert refused.json()["suggestion"] is None
    assert refused.json()["suggestion_reason"].startswith("no suggestion (planning_timeout)")


def _distance_to_square(waypoints):
    line = shapely.LineString([(point["x"], point["y"]) for point in waypoints])
    return line.distance(shapely.Polygon(SQUARE))


def test_a_deconflict_plan_flies_round_an_intent_sent_as_extents_while_it_is_open(airspace):
    client, map_id = airspace
    # the square is open from now on: the straight line through it is not flown
    accepted = _post(client, map_id, {"extents": [_square_extent(0, 600)]})
    assert accepted.status_code == 201, accepted.text
    plan = _deconflict(client, map_id, [10, 100], [190, 100], departure_at=NOW)
    assert plan["departure_at"] == NOW  # round it, not after it
    # kept off by its radius, safety distance and the position uncertainty (0.5 + 0.6 + 2)
    assert _distance_to_square(plan["waypoints"]) >= 3.1 - 1e-6
    for volume in plan["volumes"]:
        implicitdict.ImplicitDict.parse(volume, StandardVolume4D)
    body = {"waypoints": plan["waypoints"], "departure_at": plan["departure_at"]}
    assert _post(client, map_id, body).status_code == 201


def test_an_intent_sent_as_extents_is_in_no_plans_way_before_it_opens(airspace):
    client, map_id = airspace
    later = _square_extent(300, 600)  # opens 5 minutes from now
    assert _post(client, map_id, {"extents": [later]}).status_code == 201
    plan = _deconflict(client, map_id, [10, 100], [190, 100], departure_at=NOW)
    assert plan["departure_at"] == NOW
    assert plan["metrics"]["length_m"] == pytest.approx(180.0, abs=0.5)  # straight through
    assert plan["reserved_area_time_m2s"] > 0


def test_a_deconflict_plan_gives_way_where_its_volumes_would_meet_an_intents(airspace):
    client, map_id = airspace
    # a path across the route: a plan among paths keeps its separation at every instant, but
    # volumes (10 s stretches, windows 5 s wider) that cross seconds apart still meet
    east = {"waypoints": _waypoints([(5, 100, 0), (195, 100, 47.5)]), "departure_at": NOW}
    assert _post(client, map_id, east).status_code == 201
    request = {"map_id": map_id, "start": [100, 5], "goal": [100, 195], "departure_at": NOW}
    blind = client.post("/v1/plan", json=request).json()
    assert _post(client, map_id, _intent_of(blind, NOW)).status_code == 409  # it must give way
    plan = _deconflict(client, map_id, [100, 5], [100, 195], departure_at=NOW)
    assert plan["metrics"]["wait_s"] > 0 or plan["departure_at"] > NOW
    assert plan["metrics"]["arrival_s"] + plan["departure_at"] > blind["metrics"]["arrival_s"] + NOW
    assert _post(client, map_id, _intent_of(plan, plan["departure_at"])).status_code == 201


def _intent_of(plan, departure_at):
    return {"waypoints": plan["waypoints"], "departure_at": departure_at}


def test_a_plan_whose_start_is_taken_as_it_departs_departs_later(airspace):
    client, map_id = airspace
    taken = _post(client, map_id, {"extents": [_square_extent(0, 40)]})  # over the start
    assert taken.status_code == 201, taken.text
    plan = _deconflict(client, map_id, [100, 100], [190, 100], departure_at=NOW)
    assert plan["departure_at"] >= NOW + 40  # the square is open until 40 s: no way out before
    body = {"waypoints": plan["waypoints"], "departure_at": plan["departure_at"]}
    assert _post(client, map_id, body).status_code == 201


def test_a_refusal_that_finds_the_suggestion_lane_taken_is_answered_at_once(airspace):
    client, map_id = airspace
    east = _post(client, map_id, {"waypoints": _waypoints([(5, 100, 0), (195, 100, 19)])})
    assert east.status_code == 201, east.text
    north = {"waypoints": _waypoints([(100, 5, 0), (100, 195, 19)]), "departure_at": NOW}
    lane = SuggestionLane(0.25, clock=lambda: 0.0)  # held still: a run of 0 s rests 0 s
    client.app.state.runtime.suggestion_lane = lane
    assert lane.enter()  # another refusal's suggestion is being planned
    try:
        busy = _post(client, map_id, north)
    finally:
        lane.leave()
    assert busy.status_code == 409 and busy.json()["code"] == "intent_conflict"
    assert busy.json()["suggestion"] is None
    assert busy.json()["suggestion_reason"] == BUSY_REASON
    again = _post(client, map_id, north)  # the lane is free again
    assert again.status_code == 409 and again.json()["suggestion"] is not None


def test_a_fleet_flies_round_an_intent_sent_as_extents_while_it_is_open(airspace):
    client, map_id = airspace
    assert _post(client, map_id, {"extents": [_square_extent(0, 600)]}).status_code == 201
    mission = {"id": "east", "start": [10, 100], "goal": [190, 100]}
    request = {"map_id": map_id, "missions": [mission], "departure_at": NOW}
    answer = client.post("/v1/fleet/plan", json=request)
    assert answer.status_code == 200, answer.text
    (item,) = answer.json()["plans"]
    # kept off the square's discs: at least its radius, safety distance and the position
    # uncertainty (0.5 + 0.6 + 2) from the square itself
    assert _distance_to_square(item["waypoints"]) >= 3.1 - 1e-6
    ignoring = client.post("/v1/fleet/plan", json={**request, "avoid_intents": False}).json()
    assert _distance_to_square(ignoring["plans"][0]["waypoints"]) == 0.0  # straight through


def test_a_refusal_planning_its_suggestion_holds_no_check_thread(
    make_client, manual_clock, tmp_path, monkeypatch
):
    # One check thread. While a refusal's suggestion is being planned (held here on an event),
    # a new clear intent is still checked and accepted: before, the refusal kept the thread
    # until its suggestion was planned, so every check on the process waited for it
    entered, release = threading.Event(), threading.Event()
    real = suggestions.planned

    def held(*args, **kwargs):
        entered.set()
        release.wait(60)
        return real(*args, **kwargs)

    monkeypatch.setattr(suggestions, "planned", held)
    clock = manual_clock.clock()
    with make_client(state_dir=tmp_path, clock=clock, planning_threads=1) as client:
        body = {"bounds": [0, 0, 200, 200], "obstacles": [], "origin": {"lon": LON0, "lat": LAT0}}
        map_id = client.post("/v1/maps", json=body).json()["map_id"]
        east = _post(client, map_id, {"waypoints": _waypoints([(5, 100, 0), (195, 100, 19)])})
        assert east.status_code == 201, east.text
        north = {"waypoints": _waypoints([(100, 5, 0), (100, 195, 19)]), "departure_at": NOW}
        answers = {}

        def post(name, sent):
            answers[name] = _post(client, map_id, sent)

        refusal = threading.Thread(target=post, args=("refused", north))
        refusal.start()
        try:
            assert entered.wait(30)  # the suggestion is being planned
            later = {"waypoints": _waypoints([(5, 50, 0), (195, 50, 19)]), "departure_at": NOW}
            clear = threading.Thread(target=post, args=("clear", later))
            clear.start()
            clear.join(30)
            assert not clear.is_alive()  # answered while the suggestion still plans
            assert answers["clear"].status_code == 201, answers["clear"].text
            assert "refused" not in answers
        finally:
            release.set()
            refusal.join(60)
        refused = answers["refused"]
        assert refused.status_code == 409 and refused.json()["suggestion"] is not None


def test_a_suggestion_reads_only_the_intents_it_could_meet(airspace, monkeypatch):
    # The way out departs at most one horizon (3,600 s) later and arrives at most one more
    # after that: an intent three hours on cannot refuse it, and is not read for it
    client, map_id = airspace
    runtime = client.app.state.runtime
    east = {"waypoints": _waypoints([(5, 100, 0), (195, 100, 19)]), "departure_at": NOW}
    soon = {"waypoints": _waypoints([(5, 50, 0), (195, 50, 19)]), "departure_at": NOW + 3_600}
    later = {"waypoints": _waypoints([(5, 150, 0), (195, 150, 19)]), "departure_at": NOW + 10_800}
    ids = {}
    for name, body in (("east", east), ("soon", soon), ("later", later)):
        answer = _post(client, map_id, body)
        assert answer.status_code == 201, answer.text
        ids[name] = answer.json()["intent_id"]
    seen = {}
    real = suggestions.planned

    def watching(runtime_, entry, refusal, view, deadline):
        seen["ids"] = {intent.intent_id for intent in (*view.own, *view.others)}
        return real(runtime_, entry, refusal, view, deadline)

    monkeypatch.setattr(suggestions, "planned", watching)
    start, end = suggestions.reach_of(runtime, NOW)
    assert start < NOW and NOW + 7_200 + runtime.settings.intent_margin_s < end < NOW + 10_800
    north = {"waypoints": _waypoints([(100, 5, 0), (100, 195, 19)]), "departure_at": NOW}
    refused = _post(client, map_id, north)
    assert refused.status_code == 409 and refused.json()["suggestion"] is not None
    assert seen["ids"] == {ids["east"], ids["soon"]}
    body = refused.json()["suggestion"]["body"]
    assert _post(client, map_id, body).status_code == 201  # still clear of all three
