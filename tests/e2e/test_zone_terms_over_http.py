"""End to end: a stream (SSE) and a session (WebSocket) in their zone terms, over uvicorn.

On :mod:`tests.service.zone_terms_map`'s map, registered once: the stream's first plan and
flown path, and the session's first plan, cross exactly the boxes each case says, and they fly
at the level /v1/plan chooses (the zone file gives the map heights): up from the ground, at
that level, down to it.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any

import httpx
import pytest
from httpx_sse import connect_sse
from websockets.sync.client import connect

from tests.service.zone_terms_map import CASE_IDS, CASES, GOAL, START, crossings, zone_map

# inside the period, authorised; outside it, not authorised: each field moves one zone
PICKED = [CASES[CASE_IDS.index(name)] for name in ("inside-authorised", "outside")]
LEVEL_M = 20.0  # the default envelope's bottom (20-120 m): the least climb, as /v1/plan flies


@pytest.fixture(scope="module")
def client(server) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=server, timeout=60) as http:
        yield http


@pytest.fixture(scope="module")
def ends(client) -> dict[str, Any]:
    registered = client.post("/v1/maps", json=zone_map())
    assert registered.status_code == 201, registered.text
    return {"map_id": registered.json()["map_id"], "start": START, "goal": GOAL}


def _at_level(waypoints: list[dict[str, Any]]) -> bool:
    heights = [w["z"] for w in waypoints]
    between = all(0.0 <= z <= LEVEL_M for z in heights)
    return heights[0] == heights[-1] == 0.0 and max(heights) == LEVEL_M and between


@pytest.mark.parametrize(("terms", "crossed"), PICKED)
def test_a_stream_flies_in_its_zone_terms(client, ends, terms, crossed):
    with connect_sse(client, "POST", "/v1/replan/stream", json={**ends, **terms}) as source:
        assert source.response.status_code == 200, source.response.read()
        events = [(event.event, event.json()) for event in source.iter_sse()]
    (first, plan), (last, done) = events[0], events[-1]
    assert (first, last, done["status"]) == ("plan", "done", "reached")
    assert crossings(plan["plan"]["waypoints"]) == crossed
    assert crossings(done["waypoints"]) == crossed
    assert _at_level(plan["plan"]["waypoints"]) and _at_level(done["waypoints"])


@pytest.mark.parametrize(("terms", "crossed"), PICKED)
def test_a_session_plans_in_the_zone_terms_of_its_start(server, ends, terms, crossed):
    url = server.replace("http://", "ws://") + "/v1/replan/ws"
    with connect(url) as ws:
        ws.send(json.dumps({"type": "start", **ends, **terms}))
        reply = json.loads(ws.recv(timeout=60))
    assert reply["type"] == "plan", reply
    assert crossings(reply["plan"]["waypoints"]) == crossed
    assert _at_level(reply["plan"]["waypoints"])
