"""Zones published during a flight, on the real app: the stream's published_zones, a session's zone.

The stream replans at the zone's time with the cause zone_published and its flown path keeps
out of the zone from then on (checked with shapely against the zone as sent); a session's zone
message replans the same way; a zone with a coordinate the map cannot take is refused naming
the field, and the session goes on. The map with the zone is held in the map cache while the
session has it.
"""

from __future__ import annotations

import json
import math
from typing import Any

import pytest
import shapely

from service.schemas import ReplanData
from tests.service.conftest import running
from tests.service.replan_requests import OPEN_MAP, REQUIRED_M, flight_body, stream_events
from tests.service.ws_session import START_MESSAGE, start_session

ACROSS = [[100.0, 20.0], [106.0, 20.0], [106.0, 80.0], [100.0, 80.0]]  # ahead at t = 5 s
UAV_CLEARANCE_M = 0.5 + 0.6  # radius and safety distance: the static clearance


def _zone(polygon: list[list[float]] = ACROSS, **extra: Any) -> dict[str, Any]:
    return {"id": "fire", "kind": "no_fly", "polygon": polygon, **extra}


def _flown_after(waypoints: list[dict[str, float]], t_s: float) -> shapely.LineString:
    kept = [(w["x"], w["y"]) for w in waypoints if w["t"] >= t_s]
    return shapely.LineString(kept)


def _zone_body(*zones: dict[str, Any]) -> dict[str, Any]:
    return flight_body(moving_obstacles=[], published_zones=list(zones))


def test_a_published_zone_is_replanned_round_at_its_time(client):
    events = stream_events(client, _zone_body({"at_s": 5.0, "zone": _zone()}))
    replans = [data for name, _, data in events if name == "replan"]
    assert len(replans) == 1
    assert replans[0]["time_s"] == pytest.approx(5.0)
    reason = replans[0]["reason"]
    assert (reason["cause"], reason["obstacle_id"]) == ("zone_published", "fire")
    assert reason["conflict_time_s"] is None
    name, _, done = events[-1]
    assert name == "done" and done["status"] == "reached"
    flown = _flown_after(done["waypoints"], 5.0)
    assert flown.distance(shapely.Polygon(ACROSS)) >= UAV_CLEARANCE_M - 1e-6
    alone = stream_events(client, _zone_body())  # the oracle's premise: alone it crosses
    assert _flown_after(alone[-1][2]["waypoints"], 5.0).intersects(shapely.Polygon(ACROSS))
    assert REQUIRED_M > UAV_CLEARANCE_M  # (movers' separation, not the zone's clearance)


def test_a_zone_above_the_cruise_is_no_replan(client):
    uav = {"altitude": {"min_m": 20, "max_m": 50, "cruise_m": 40}}
    high = {"at_s": 5.0, "zone": _zone(floor_m=60.0)}
    events = stream_events(client, {**_zone_body(high), "uav": uav})
    assert [name for name, _, _ in events if name == "replan"] == []
    assert events[-1][2]["status"] == "reached"


def test_a_zone_round_the_uav_ends_the_flight_inside_zone(client):
    around = [[20.0, 40.0], [40.0, 40.0], [40.0, 60.0], [20.0, 60.0]]  # the UAV at x = 30 at 5 s
    events = stream_events(client, _zone_body({"at_s": 5.0, "zone": _zone(around)}))
    name, _, done = events[-1]
    assert name == "done" and done["status"] == "inside_zone" and "'fire'" in done["detail"]


@pytest.mark.parametrize(
    ("polygon", "code", "field"),
    [
        ([[100, 20], [106, 20], [5000, 80]], "position_outside_map", "polygon[2]"),
        ([[100, 20], [106, 20], [106, float("nan")]], "non_finite_number", "polygon"),
    ],
)
def test_a_stream_zone_the_map_cannot_take_is_refused_before_any_event(
    client, polygon, code, field
):
    body = _zone_body({"at_s": 5.0, "zone": _zone(polygon)})
    raw = json.dumps(body)  # NaN as JSON's extension, as a careless client sends it
    answer = client.post(
        "/v1/replan/stream", content=raw, headers={"Content-Type": "application/json"}
    )
    assert answer.status_code == 422, answer.text
    problem = answer.json()
    assert problem["code"] == code
    assert field in str(problem.get("field", "")) + str(problem.get("errors", ""))


def test_more_zones_than_the_setting_are_refused():
    zones = [{"at_s": float(i), "zone": _zone()} for i in range(3)]
    with running(max_published_zones=2) as limited:
        answer = limited.post("/v1/replan/stream", json=_zone_body(*zones))
    assert answer.status_code == 422 and answer.json()["code"] == "too_many_published_zones"
    assert answer.json()["field"] == "published_zones"


def _replies_until_pong(ws) -> list[dict[str, Any]]:
    ws.send_json({"type": "ping"})
    replies = []
    while (reply := ws.receive_json())["type"] != "pong":
        replies.append(reply)
    return replies


def test_a_session_zone_replans_and_its_map_is_held_until_the_session_closes(client):
    cache = client.app.state.runtime.cache
    held_before = cache.held_bytes
    with client.websocket_connect("/v1/replan/ws") as ws:
        start_session(ws)
        held_with_map = cache.held_bytes
        ws.send_json({"type": "zone", "t": 5.0, "zone": _zone()})
        (reply,) = _replies_until_pong(ws)
        assert reply["type"] == "replan", reply
        replan = ReplanData.model_validate({k: v for k, v in reply.items() if k != "type"})
        assert replan.reason.cause == "zone_published" and replan.time_s == pytest.approx(5.0)
        new_path = shapely.LineString([(w.x, w.y) for w in replan.plan.waypoints])
        assert new_path.distance(shapely.Polygon(ACROSS)) >= UAV_CLEARANCE_M - 1e-6
        assert cache.held_bytes > held_with_map  # the map with the zone, held in the budget
        behind = [[12.0, 20.0], [16.0, 20.0], [16.0, 80.0], [12.0, 80.0]]
        ws.send_json({"type": "zone", "t": 6.0, "zone": _zone(behind, id="old")})
        assert _replies_until_pong(ws) == []  # behind the UAV: nothing to answer
    assert cache.held_bytes == held_before
    assert not [key for key in cache.keys() if "~zones-" in key]


@pytest.mark.parametrize(
    ("polygon", "code", "field"),
    [
        ([[100, 20], [106, 20], [5000, 80]], "position_outside_map", "zone.polygon[2]"),
        ([[100, 20], [106, 20], [106, math.inf]], "non_finite_number", "zone.polygon"),
    ],
)
def test_a_session_zone_the_map_cannot_take_is_an_error_and_the_session_goes_on(
    client, polygon, code, field
):
    with client.websocket_connect("/v1/replan/ws") as ws:
        start_session(ws)
        ws.send_text(json.dumps({"type": "zone", "t": 5.0, "zone": _zone(polygon)}))
        (error,) = _replies_until_pong(ws)
        assert error["type"] == "error" and error["problem"]["code"] == code
        problem = error["problem"]
        assert field in str(problem.get("field", "")) + str(problem.get("errors", ""))
        ws.send_json({"type": "zone", "t": 5.0, "zone": _zone()})
        assert [reply["type"] for reply in _replies_until_pong(ws)] == ["replan"]


def test_a_session_zone_round_the_uav_is_the_error_inside_zone(client):
    with client.websocket_connect("/v1/replan/ws") as ws:
        start_session(ws)
        around = [[5.0, 40.0], [15.0, 40.0], [15.0, 60.0], [5.0, 60.0]]  # the start (10, 50)
        ws.send_json({"type": "zone", "t": 0.0, "zone": _zone(around)})
        (error,) = _replies_until_pong(ws)
        assert error["type"] == "error" and error["problem"]["code"] == "inside_zone"
        assert error["problem"]["obstacle_id"] == "fire"


def test_the_session_start_message_is_unchanged_by_zones():
    assert "published_zones" not in START_MESSAGE and OPEN_MAP["obstacles"] == []


LON0, LAT0, DLON, DLAT = 9.99, 53.55, 0.0015, 0.0009  # about 100 m by 100 m in Hamburg


def _at(fx: float, fy: float) -> list[float]:
    return [LON0 + fx * DLON, LAT0 + fy * DLAT]


def test_on_a_geojson_map_a_zone_speaks_lon_lat_and_lon_392_is_refused(client):
    geo_map = {"type": "FeatureCollection", "bbox": [*_at(0, 0), *_at(1, 1)], "features": []}
    start = {"type": "start", "map": geo_map, "start": _at(0.05, 0.5), "goal": _at(0.95, 0.5)}
    with client.websocket_connect("/v1/replan/ws") as ws:
        ws.send_json(start)
        assert ws.receive_json()["type"] == "plan"
        wrong = [_at(0.5, 0.2), [392.0, 388.0], _at(0.55, 0.8)]
        ws.send_json({"type": "zone", "t": 2.0, "zone": _zone(wrong)})
        (error,) = _replies_until_pong(ws)
        problem = error["problem"]
        assert problem["code"] == "position_out_of_range"
        assert problem["field"] == "zone.polygon[1]"
        across = [_at(0.5, 0.2), _at(0.55, 0.2), _at(0.55, 0.8), _at(0.5, 0.8)]
        ws.send_json({"type": "zone", "t": 2.0, "zone": _zone(across)})
        (reply,) = _replies_until_pong(ws)
        assert reply["type"] == "replan" and reply["reason"]["cause"] == "zone_published"
        lonlat = [(w["x"], w["y"]) for w in reply["plan"]["waypoints"]]
        assert not shapely.LineString(lonlat).intersects(shapely.Polygon(across))
