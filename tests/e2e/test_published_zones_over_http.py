"""End to end: zones published during a flight, over the stream and a session (uvicorn).

The stream's published_zones and the session's zone message replan at the zone's time round it
(the new path checked against the zone with shapely); hostile zones (lon 392, NaN, far outside
the map) are refused naming the field, by a server under the hostile tests' memory limit, and
the session goes on.
"""

from __future__ import annotations

import json
from typing import Any

import httpx
import pytest
import shapely
from httpx_sse import connect_sse
from websockets.sync.client import connect

from clients import SkyrouteClient
from clients.events import ReplanEvent

OPEN_MAP = {"bounds": [0, 0, 200, 100], "resolution_m": 1.0, "obstacles": []}
START, GOAL = [10.0, 50.0], [190.0, 50.0]
ACROSS = [[100.0, 20.0], [106.0, 20.0], [106.0, 80.0], [100.0, 80.0]]  # ahead of the UAV at 5 s
CLEARANCE_M = 0.5 + 0.6  # the UAV's radius and safety distance
LON0, LAT0 = 9.99, 53.55
GEO_MAP = {
    "type": "FeatureCollection",
    "bbox": [LON0, LAT0, LON0 + 0.0015, LAT0 + 0.0009],
    "features": [],
}


def _zone(polygon: list[list[float]] = ACROSS) -> dict[str, Any]:
    return {"id": "fire", "kind": "no_fly", "polygon": polygon}


def _ws_url(base: str) -> str:
    return base.replace("http://", "ws://") + "/v1/replan/ws"


def _replies_until_pong(ws) -> list[dict[str, Any]]:
    ws.send(json.dumps({"type": "ping"}))
    replies = []
    while (reply := json.loads(ws.recv(timeout=60)))["type"] != "pong":
        replies.append(reply)
    return replies


def _started(ws, map_body: dict[str, Any], start: list[float], goal: list[float]) -> None:
    ws.send(json.dumps({"type": "start", "map": map_body, "start": start, "goal": goal}))
    assert json.loads(ws.recv(timeout=120))["type"] == "plan"


def test_the_stream_replans_at_a_published_zones_time(server):
    body = {
        "map": OPEN_MAP,
        "start": START,
        "goal": GOAL,
        "published_zones": [{"at_s": 5.0, "zone": _zone()}],
    }
    with httpx.Client(base_url=server, timeout=120) as client:
        with connect_sse(client, "POST", "/v1/replan/stream", json=body) as source:
            assert source.response.status_code == 200
            events = [(event.event, event.json()) for event in source.iter_sse()]
    replans = [data for name, data in events if name == "replan"]
    assert [(r["time_s"], r["reason"]["cause"]) for r in replans] == [(5.0, "zone_published")]
    done = events[-1][1]
    assert done["status"] == "reached"
    after = [(w["x"], w["y"]) for w in done["waypoints"] if w["t"] >= 5.0]
    assert shapely.LineString(after).distance(shapely.Polygon(ACROSS)) >= CLEARANCE_M - 1e-6


def test_a_session_replans_round_a_zone_message(server):
    with connect(_ws_url(server)) as ws:
        _started(ws, OPEN_MAP, START, GOAL)
        ws.send(json.dumps({"type": "zone", "t": 5.0, "zone": _zone()}))
        (reply,) = _replies_until_pong(ws)
        assert reply["type"] == "replan" and reply["reason"]["cause"] == "zone_published"
        assert reply["time_s"] == pytest.approx(5.0)
        path = shapely.LineString([(w["x"], w["y"]) for w in reply["plan"]["waypoints"]])
        assert path.distance(shapely.Polygon(ACROSS)) >= CLEARANCE_M - 1e-6


def _geo(fx: float, fy: float) -> list[float]:
    return [LON0 + fx * 0.0015, LAT0 + fy * 0.0009]


@pytest.mark.parametrize(
    ("corner", "code"),
    [
        ([392.0, 388.0], "position_out_of_range"),
        ([float("nan"), 53.55], "non_finite_number"),
        ([LON0 + 1.0, LAT0], "position_outside_map"),  # about 66 km east of the map
    ],
)
def test_a_hostile_zone_is_refused_naming_the_field_and_the_session_goes_on(
    limited_server, corner, code
):
    base, process = limited_server
    with connect(_ws_url(base)) as ws:
        _started(ws, GEO_MAP, _geo(0.05, 0.5), _geo(0.95, 0.5))
        polygon = [_geo(0.5, 0.2), corner, _geo(0.55, 0.8)]
        ws.send(json.dumps({"type": "zone", "t": 2.0, "zone": _zone(polygon)}))
        (error,) = _replies_until_pong(ws)
        problem = error["problem"]
        assert error["type"] == "error" and problem["code"] == code
        named = problem.get("field") or json.dumps(problem.get("errors"))
        assert "zone" in named and "polygon" in named
        across = [_geo(0.5, 0.2), _geo(0.55, 0.2), _geo(0.55, 0.8), _geo(0.5, 0.8)]
        ws.send(json.dumps({"type": "zone", "t": 2.0, "zone": _zone(across)}))
        assert [reply["type"] for reply in _replies_until_pong(ws)] == ["replan"]
    assert process.poll() is None  # the server lives on


def test_the_python_client_publishes_a_zone_on_a_stream_and_in_a_session(server):
    published = [{"at_s": 5.0, "zone": _zone()}]
    with SkyrouteClient(server, timeout=120) as client:
        events = list(client.replan_stream(START, GOAL, map=OPEN_MAP, published_zones=published))
        replans = [e for e in events if isinstance(e, ReplanEvent)]
        assert [round(e.time_s, 3) for e in replans] == [5.0]
        with client.replan_session(START, GOAL, map=OPEN_MAP) as session:
            session.publish_zone(5.0, _zone())
            (replan,) = session.sync()
    path = shapely.LineString(replan.plan.points)
    assert path.distance(shapely.Polygon(ACROSS)) >= CLEARANCE_M - 1e-6
