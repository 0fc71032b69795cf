"""A conflict answered with a plan: the 409's suggestion, posted at once, within its limits.

The oracles are the service's own acceptance (a suggestion posted at once is 201: the store's
exact 4D check said so) and uas-standards' F3548 types. Deconflict plans' and fleets' volumes
are :mod:`tests.service.test_deconflict_intents`; what each reads, ``test_intent_windows``.
"""

from __future__ import annotations

import implicitdict
import numpy as np
import pytest
from uas_standards.astm.f3548.v21.api import Volume4D as StandardVolume4D

from planner import LocalFrame
from service.app.suggestion_lane import SuggestionLane
from service.flows.suggestions import BUSY_REASON, EXTENTS_REASON
from service.schemas.utm import Volume4D
from tests.service.intent_airspace import (
    NOW,
    post,
    square_extent,
    waypoints,
)


def test_a_refused_intents_suggestion_posted_at_once_is_accepted(empty_airspace):
    client, map_id = empty_airspace
    east = post(client, map_id, {"waypoints": waypoints([(5, 100, 0), (195, 100, 19)])})
    assert east.status_code == 201, east.text
    north = {"waypoints": waypoints([(100, 5, 0), (100, 195, 19)]), "departure_at": NOW}
    refused = post(client, map_id, north)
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
    accepted = post(client, map_id, body)
    assert accepted.status_code == 201, accepted.text
    took = [Volume4D.model_validate(volume) for volume in accepted.json()["volumes"]]
    assert took == [Volume4D.model_validate(volume) for volume in suggestion["extents"]]


def test_with_every_other_level_taken_the_suggestion_waits_its_turn_at_its_own(empty_airspace):
    client, map_id = empty_airspace
    east = {"waypoints": waypoints([(5, 100, 0), (195, 100, 47.5)]), "departure_at": NOW}
    assert post(client, map_id, east).status_code == 201
    # the whole map from 36 m up, for ten minutes: every level above 30 m is taken
    above = square_extent(0, 600, [(0, 0), (200, 0), (200, 200), (0, 200)], (36.0, 130.0))
    assert post(client, map_id, {"extents": [above]}).status_code == 201
    north = {"waypoints": waypoints([(100, 5, 0), (100, 195, 47.5)]), "departure_at": NOW}
    refused = post(client, map_id, north)
    assert refused.status_code == 409
    suggestion = refused.json()["suggestion"]
    body = suggestion["body"]
    assert {point["z"] for point in body["waypoints"]} == {30.0}
    # at 4 m/s it reaches y = 100 when east (4 m/s too) does: it must give way, later
    assert suggestion["later_s"] > 0
    assert post(client, map_id, body).status_code == 201


def test_an_intent_sent_as_extents_gets_a_null_suggestion_with_the_reason(empty_airspace):
    client, map_id = empty_airspace
    square = square_extent(60, 600)
    assert post(client, map_id, {"extents": [square]}).status_code == 201
    refused = post(client, map_id, {"extents": [square]})
    assert refused.status_code == 409
    problem = refused.json()
    assert problem["suggestion"] is None and problem["suggestion_reason"] == EXTENTS_REASON


def test_the_suggestion_keeps_to_the_deadline(make_client, manual_clock, tmp_path):
    settings = {"state_dir": tmp_path, "intent_suggestion_deadline_s": 1e-9}
    with make_client(clock=manual_clock.clock(), **settings) as client:
        map_id = client.post("/v1/maps", json={"bounds": [0, 0, 200, 200]}).json()["map_id"]
        east = {"waypoints": waypoints([(5, 100, 0), (195, 100, 19)]), "departure_at": NOW}
        assert post(client, map_id, east).status_code == 201
        north = {"waypoints": waypoints([(100, 5, 0), (100, 195, 19)]), "departure_at": NOW}
        refused = post(client, map_id, north)
    assert refused.status_code == 409 and refused.json()["code"] == "intent_conflict"
    assert refused.json()["suggestion"] is None
    assert refused.json()["suggestion_reason"].startswith("no suggestion (planning_timeout)")


def test_a_refusal_that_finds_the_suggestion_lane_taken_is_answered_at_once(empty_airspace):
    client, map_id = empty_airspace
    east = post(client, map_id, {"waypoints": waypoints([(5, 100, 0), (195, 100, 19)])})
    assert east.status_code == 201, east.text
    north = {"waypoints": waypoints([(100, 5, 0), (100, 195, 19)]), "departure_at": NOW}
    lane = SuggestionLane(0.25, clock=lambda: 0.0)  # held still: a run of 0 s rests 0 s
    client.app.state.runtime.suggestion_lane = lane
    assert lane.enter()  # another refusal's suggestion is being planned
    try:
        busy = post(client, map_id, north)
    finally:
        lane.leave()
    assert busy.status_code == 409 and busy.json()["code"] == "intent_conflict"
    assert busy.json()["suggestion"] is None
    assert busy.json()["suggestion_reason"] == BUSY_REASON
    again = post(client, map_id, north)  # the lane is free again
    assert again.status_code == 409 and again.json()["suggestion"] is not None


def test_a_refusal_that_ends_in_a_building_is_answered_before_the_lane(
    make_client, manual_clock, tmp_path, monkeypatch
):
    # the endpoints do not depend on the airspace: no lane, no airspace read, no planning place
    shed = {"id": "shed", "polygon": [[150, 90], [170, 90], [170, 110], [150, 110]]}
    map_body = {"bounds": [0, 0, 200, 200], "obstacles": [shed]}
    with make_client(state_dir=tmp_path, clock=manual_clock.clock()) as client:
        map_id = client.post("/v1/maps", json=map_body).json()["map_id"]
        into = {"waypoints": waypoints([(5, 100, 0), (160, 100, 16)]), "departure_at": NOW}
        assert post(client, map_id, into).status_code == 201  # an intent is not a plan
        runtime = client.app.state.runtime
        monkeypatch.setattr(runtime.suggestion_lane, "enter", _never_asked)
        again = post(client, map_id, into)
    assert again.status_code == 409 and again.json()["suggestion"] is None
    assert again.json()["suggestion_reason"].startswith(_UNUSABLE_GOAL)


_UNUSABLE_GOAL = "no suggestion from these ends (goal_in_obstacle)"  # answered before the lane


def _never_asked() -> bool:
    raise AssertionError("the suggestion lane was asked")


def _lane_busy() -> bool:
    return False  # the lane turns it away: the refusal reached the lane


_GOAL_BLOCK = [[150, 90], [170, 90], [170, 110], [150, 110]]


@pytest.mark.parametrize(
    ("block", "asked"),
    [
        ({"id": "shed", "polygon": _GOAL_BLOCK, "height_m": 8}, False),  # every climb passes it
        ({"id": "roof", "polygon": _GOAL_BLOCK, "height_m": 40, "min_height_m": 30}, True),
        (
            {
                "id": "zone",
                "kind": "no_fly",
                "polygon": _GOAL_BLOCK,
                "active": [{"start": 0, "end": 1}],
            },
            True,
        ),
    ],
    ids=["shed_on_the_ground", "underside_over_the_band_bottom", "zone_of_periods"],
)
def test_on_a_map_with_heights_only_a_goal_every_climb_fails_is_answered_before_the_lane(
    make_client, manual_clock, tmp_path, monkeypatch, block, asked
):
    # a shed at the goal fails every level's landing leg; a roof from 30 m (over 20 m plus 5 m)
    # and a zone that holds at times may leave a way, so the lane is asked for those
    tower = {"id": "tower", "polygon": [[90, 0], [100, 0], [100, 10], [90, 10]], "height_m": 60}
    map_body = {"bounds": [0, 0, 200, 200], "obstacles": [tower, block]}
    with make_client(state_dir=tmp_path, clock=manual_clock.clock()) as client:
        map_id = client.post("/v1/maps", json=map_body).json()["map_id"]
        into = {"waypoints": waypoints([(5, 100, 0), (160, 100, 16)]), "departure_at": NOW}
        assert post(client, map_id, into).status_code == 201  # an intent is not a plan
        runtime = client.app.state.runtime
        monkeypatch.setattr(runtime.suggestion_lane, "enter", _lane_busy if asked else _never_asked)
        again = post(client, map_id, into)
    assert again.status_code == 409 and again.json()["suggestion"] is None
    reason = again.json()["suggestion_reason"]
    assert reason == BUSY_REASON if asked else reason.startswith(_UNUSABLE_GOAL)


_GEO_BBOX = (9.99, 53.55, 9.993, 53.552)  # about 200 m x 220 m in Hamburg
_GEO_FRAME = LocalFrame.centred_on(_GEO_BBOX)


def _geo_waypoints(path):
    """Waypoints in lon/lat from local ``(x, y, t)`` points of the GeoJSON map's frame."""
    out = []
    for x, y, t in path:
        lon, lat = _GEO_FRAME.to_lonlat(np.array(float(x)), np.array(float(y)))
        out.append({"x": float(lon), "y": float(lat), "t": t})
    return out


@pytest.mark.parametrize("levels", [None, "3"], ids=["walls", "heights"])
def test_on_a_geojson_map_a_goal_in_a_building_is_answered_before_the_lane(
    make_client, manual_clock, tmp_path, monkeypatch, levels
):
    # the check reads the waypoints in lon/lat (in the map's frame) in local metres: before,
    # it took the degrees for metres, far outside the map, and sent every refusal to the lane
    corners = [(-10.0, 20.0), (10.0, 20.0), (10.0, 40.0), (-10.0, 40.0), (-10.0, 20.0)]
    lon, lat = _GEO_FRAME.to_lonlat(*np.array(corners).T)
    properties = {"building": "yes"} | ({"building:levels": levels} if levels else {})
    shed = {
        "type": "Feature",
        "geometry": {"type": "Polygon", "coordinates": [list(zip(lon, lat, strict=True))]},
        "properties": properties,
    }
    collection = {"type": "FeatureCollection", "bbox": list(_GEO_BBOX), "features": [shed]}
    with make_client(state_dir=tmp_path, clock=manual_clock.clock()) as client:
        map_id = client.post("/v1/maps", json=collection).json()["map_id"]
        into = {"waypoints": _geo_waypoints([(0, -80, 0), (0, 30, 20)]), "departure_at": NOW}
        assert post(client, map_id, into).status_code == 201  # an intent is not a plan
        runtime = client.app.state.runtime
        monkeypatch.setattr(runtime.suggestion_lane, "enter", _never_asked)
        again = post(client, map_id, into)
        assert again.status_code == 409
        assert again.json()["suggestion_reason"].startswith(_UNUSABLE_GOAL)
        clear = {"waypoints": _geo_waypoints([(0, -80, 100), (0, -20, 110)]), "departure_at": NOW}
        assert post(client, map_id, clear).status_code == 201
        monkeypatch.setattr(runtime.suggestion_lane, "enter", _lane_busy)
        usable = post(client, map_id, clear)  # its ends are usable: the lane is asked
    assert usable.status_code == 409 and usable.json()["suggestion_reason"] == BUSY_REASON
