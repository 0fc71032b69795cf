"""End to end: the replanning stream and session across a city map, past one window, on uvicorn.

A flight farther than one fine window holds used to be refused (422 ``not_on_city_map``). The
city is 3 x 2 km with nothing in it (6,000,000 cells: a city under the default ``max_cells``);
the mover crosses the flight's first plan where the UAV will be, after standing still, so a UAV
that sees only the history replans; the separation is checked by the service tests' own
closed form.
"""

from __future__ import annotations

import json

import httpx
from httpx_sse import connect_sse
from websockets.sync.client import connect

from service.schemas import STREAM_EVENTS, PlanData
from tests.service.test_city_maps import closest_to_linear_mover
from tests.service.test_city_streams import (
    AT_REST,
    GOAL,
    REQUIRED_M,
    START,
    VELOCITY,
    lurker,
    position_at,
)

WIDE = {"bounds": [0, 0, 3000, 2000], "obstacles": []}


def test_a_stream_and_a_session_fly_across_a_city(start_uvicorn):
    ends = {"start": START.tolist(), "goal": GOAL.tolist()}
    with start_uvicorn() as base, httpx.Client(base_url=base, timeout=120) as client:
        registered = client.post("/v1/maps", json=WIDE)
        assert registered.status_code == 201 and registered.json()["kind"] == "city"
        body = {"map_id": registered.json()["map_id"], **ends}
        first = client.post("/v1/plan", json={**body, "moving_obstacles": [AT_REST]})
        assert first.status_code == 200, first.text
        unhindered = first.json()["waypoints"]
        crossing_s = 0.6 * unhindered[-1]["t"]
        point = position_at(unhindered, crossing_s)
        mover = lurker(point, crossing_s, crossing_s - 20.0)
        flight = {**body, "moving_obstacles": [mover], "simulation": {"dt_s": 1.0}}
        with connect_sse(client, "POST", "/v1/replan/stream", json=flight) as source:
            assert source.response.status_code == 200, source.response.read()
            events = [(e.event, e.id, e.json()) for e in source.iter_sse()]
        with connect(base.replace("http", "ws", 1) + "/v1/replan/ws") as ws:
            ws.send(json.dumps({"type": "start", **body}))
            opened = json.loads(ws.recv(timeout=120))
    assert [event_id for _, event_id, _ in events] == [str(i) for i in range(len(events))]
    for name, _, data in events:
        STREAM_EVENTS[name].model_validate(data)
    names = [name for name, _, _ in events]
    assert names[0] == "plan" and "replan" in names and names[-1] == "done"
    done = events[-1][2]
    assert done["status"] == "reached" and done["metrics"]["separation_losses"] == 0
    flown = [w for w in done["waypoints"] if w["t"] >= crossing_s - 20.0]
    assert closest_to_linear_mover(flown, point - VELOCITY * crossing_s, VELOCITY) >= (
        REQUIRED_M - 1e-6
    )
    assert opened["type"] == "plan", opened
    plan = PlanData.model_validate({k: v for k, v in opened.items() if k != "type"}).plan
    assert [plan.waypoints[-1].x, plan.waypoints[-1].y] == GOAL.tolist()
