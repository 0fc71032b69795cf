"""End to end: the replanning stream (httpx-sse) and session (websockets) against uvicorn."""

from __future__ import annotations

import json
import re
import time
from collections.abc import Iterator

import httpx
import pytest
from httpx_sse import connect_sse
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from service.schemas import STREAM_EVENTS, PlanData, ReplanData

KEY = "e2e-key"
HEADERS = {"X-API-Key": KEY}
OPEN_MAP = {"bounds": [0, 0, 200, 100], "resolution_m": 1.0, "obstacles": []}
CROSSING = {
    "id": "heli-1",
    "radius_m": 3.0,
    "samples": [{"t": 0.0, "position": [100.0, 0.0]}, {"t": 25.0, "position": [100.0, 100.0]}],
}
BODY = {
    "map": OPEN_MAP,
    "start": [10.0, 50.0],
    "goal": [190.0, 50.0],
    "moving_obstacles": [CROSSING],
}


@pytest.fixture(scope="module")
def server(start_uvicorn) -> Iterator[str]:
    with start_uvicorn(SKYROUTE_API_KEYS=KEY) as base:
        yield base


def _metric(server: str, name: str) -> float:
    text = httpx.get(f"{server}/metrics", timeout=10).text
    found = re.search(rf"^{re.escape(name)} ([0-9.e+-]+)$", text, re.MULTILINE)
    return float(found.group(1)) if found else 0.0


def test_a_whole_flight_streams_as_well_formed_events(server):
    with httpx.Client(base_url=server, headers=HEADERS, timeout=60) as client:
        with connect_sse(client, "POST", "/v1/replan/stream", json=BODY) as source:
            assert source.response.headers["content-type"].startswith("text/event-stream")
            events = [(e.event, e.id, e.json()) for e in source.iter_sse()]
    assert events[0][0] == "plan" and events[-1][0] == "done"
    assert [event_id for _, event_id, _ in events] == [str(i) for i in range(len(events))]
    for name, _, data in events:
        STREAM_EVENTS[name].model_validate(data)
    assert events[-1][2]["status"] == "reached"


def test_without_the_key_the_stream_is_refused(server):
    response = httpx.post(f"{server}/v1/replan/stream", json=BODY, timeout=30)
    assert response.status_code == 401
    assert response.json()["code"] == "unauthorized"


def test_a_client_that_goes_away_stops_the_simulation(server):
    """A flight of hours (0.1 m/s, 0.05 s steps): the client reads the first plan and leaves."""
    body = {
        **BODY,
        "moving_obstacles": [],
        "uav": {"speed_mps": 0.1},
        "simulation": {"dt_s": 0.05, "progress_every": 1, "max_steps": 100_000},
    }
    events = "skyroute_replan_events_total"
    before = _metric(server, f'{events}{{event="progress"}}')
    with httpx.Client(base_url=server, headers=HEADERS, timeout=60) as client:
        with connect_sse(client, "POST", "/v1/replan/stream", json=body) as source:
            first = next(source.iter_sse())
            assert first.event == "plan"
    disconnected = 'skyroute_replan_streams_total{outcome="disconnected"}'
    deadline = time.monotonic() + 30  # a generous bound on the wait, not a measured time
    # Stopped, not paused: the stream has ended as disconnected and none is open, so nothing
    # is left that could pull another step; and no step is running or holding a place.
    while (
        _metric(server, disconnected) < 1
        or _metric(server, "skyroute_replan_streams_open")
        or _metric(server, "skyroute_replan_work_in_progress")
        or _metric(server, "skyroute_planning_in_flight")
    ):
        assert time.monotonic() < deadline, "the stream went on after the client left"
        time.sleep(0.05)
    settled = _metric(server, f'{events}{{event="progress"}}')
    assert settled - before < 100_000  # it stopped long before the flight's end
    assert _metric(server, 'skyroute_replan_events_total{event="done"}') <= 1  # only test 1's


def _ws_url(server: str, query: str = "") -> str:
    return server.replace("http://", "ws://") + "/v1/replan/ws" + query


def _receive(ws) -> dict:
    return json.loads(ws.recv(timeout=60))


def test_a_live_session_over_a_real_websocket(server):
    start = {"type": "start", **{k: v for k, v in BODY.items() if k != "moving_obstacles"}}
    with connect(_ws_url(server), subprotocols=["skyroute.v1", f"key.{KEY}"]) as ws:
        assert ws.subprotocol == "skyroute.v1"
        ws.send(json.dumps(start))
        plan = _receive(ws)
        assert plan["type"] == "plan"
        PlanData.model_validate({k: v for k, v in plan.items() if k != "type"})
        ws.send("this is not json")
        assert _receive(ws)["problem"]["code"] == "malformed_json"
        for t, x in ((0.0, 150.0), (1.0, 146.0)):
            observation = {
                "type": "observation",
                "obstacle_id": "uav-9",
                "radius_m": 1.0,
                "t": t,
                "position": [x, 50.0],
            }
            ws.send(json.dumps(observation))
        ws.send(json.dumps({"type": "ping"}))
        replies = []
        while (reply := _receive(ws))["type"] != "pong":
            replies.append(reply)
        assert replies[-1]["type"] == "replan"
        replan = ReplanData.model_validate({k: v for k, v in replies[-1].items() if k != "type"})
        assert replan.reason.obstacle_id == "uav-9"


def test_a_websocket_without_the_key_is_closed_with_4401(server):
    with connect(_ws_url(server)) as ws:
        with pytest.raises(ConnectionClosed) as closed:
            ws.recv(timeout=30)
    assert closed.value.rcvd is not None and closed.value.rcvd.code == 4401
    with connect(_ws_url(server, f"?api_key={KEY}")) as ws:
        ws.send(json.dumps({"type": "ping"}))
        assert _receive(ws) == {"type": "pong"}
