"""POST /v1/replan/stream on the real app, read with a real SSE client (httpx-sse).

A flight's events: their names, ids and schemas, the replan a late mover causes, the flown path
at the end, the same flight again and resumed, realtime pacing on the service's clock, the
OpenAPI document and the README's example. How a stream is refused or ends early is
test_stream_lifecycle.py's.
"""

from __future__ import annotations

import itertools
import json
import re
from pathlib import Path
from typing import Any

import pytest

from service.schemas import STREAM_EVENTS
from tests.service.replan_requests import (
    GOAL,
    OPEN_MAP,
    REQUIRED_M,
    START,
    flight_body,
    stream_events,
    untimed,
)


@pytest.fixture(scope="module")
def history_events(client):
    return stream_events(client, flight_body())


def test_every_event_has_a_name_an_id_and_data_of_its_schema(history_events):
    names = [name for name, _, _ in history_events]
    assert names[0] == "plan" and names[-1] == "done"
    assert set(names) <= set(STREAM_EVENTS) and "error" not in names
    assert [event_id for _, event_id, _ in history_events] == [
        str(i) for i in range(len(history_events))
    ]
    for name, _, data in history_events:
        STREAM_EVENTS[name].model_validate(data)
    progress = [data for name, _, data in history_events if name == "progress"]
    assert progress and all(b["time_s"] > a["time_s"] for a, b in itertools.pairwise(progress))
    assert all(b["step"] - a["step"] == 4 for a, b in itertools.pairwise(progress))


def test_a_mover_that_starts_late_is_met_with_a_replan_that_says_why(history_events):
    replans = [data for name, _, data in history_events if name == "replan"]
    assert replans, "the history-only UAV never replanned for the lurker"
    reason = replans[0]["reason"]
    assert reason["obstacle_id"] == "lurker"
    assert reason["method"] in ("apf_detour", "replan")
    assert reason["conflict_time_s"] >= replans[0]["time_s"]
    assert replans[0]["time_s"] >= 19.0  # it could not know before the lurker moved
    first = replans[0]["plan"]["waypoints"][0]
    assert first["t"] == pytest.approx(replans[0]["time_s"])


def test_done_gives_the_flown_path_and_its_figures(history_events):
    name, _, done = history_events[-1]
    assert name == "done" and done["status"] == "reached"
    path = done["waypoints"]
    assert [path[0]["x"], path[0]["y"]] == pytest.approx(START)
    assert [path[-1]["x"], path[-1]["y"]] == pytest.approx(GOAL, abs=1e-6)
    assert all(b["t"] >= a["t"] for a, b in itertools.pairwise(path))
    metrics = done["metrics"]
    assert metrics["collisions"] == 0
    assert metrics["replans"] == sum(n == "replan" for n, _, _ in history_events)
    assert metrics["arrival_s"] == pytest.approx(path[-1]["t"])
    assert metrics["length_m"] >= 180.0
    (separation,) = metrics["separations"]
    assert separation["obstacle_id"] == "lurker" and separation["distance_m"] > 2.5
    assert metrics["min_separation_m"] == pytest.approx(separation["distance_m"])


def test_full_knowledge_keeps_the_required_separation(client):
    events = stream_events(
        client, flight_body(simulation={"observe": "full", "progress_every": 50})
    )
    name, _, done = events[-1]
    assert name == "done" and done["status"] == "reached"
    assert done["metrics"]["min_separation_m"] >= REQUIRED_M - 1e-6


def test_the_same_request_is_the_same_flight_and_resumes_after_last_event_id(
    client, history_events
):
    again = stream_events(client, flight_body())
    assert untimed(again) == untimed(history_events)
    resumed = stream_events(client, flight_body(), headers={"Last-Event-ID": "2"})
    assert untimed(resumed) == untimed(history_events[3:])
    assert resumed[0][1] == "3"


def _simulation_time(name: str, data: dict[str, Any]) -> float:
    if name == "done":
        return data["waypoints"][-1]["t"] if data["waypoints"] else 0.0
    return data.get("time_s", 0.0)


def test_realtime_paces_the_events_at_the_simulation_clock(make_client, manual_clock):
    body = flight_body(
        start=[100.0, 50.0],
        goal=[106.0, 50.0],  # 6 m at 4 m/s: a 1.5 s flight
        moving_obstacles=[],
        simulation={"realtime": True, "progress_every": 1},
    )
    with make_client(clock=manual_clock.clock()) as paced:
        events = stream_events(paced, body)
    times = [_simulation_time(name, data) for name, _, data in events]
    assert times[-1] == pytest.approx(1.5, abs=0.5) and times == sorted(times)
    # each event waits on the service's clock for the simulation time since the one before
    # (the clock moves only by those waits; the first event starts the pace and does not wait)
    gaps = [later - earlier for earlier, later in itertools.pairwise(times)]
    assert manual_clock.sleeps == pytest.approx([gap for gap in gaps if gap > 0])
    assert sum(manual_clock.sleeps) == pytest.approx(times[-1] - times[0])
    assert len(manual_clock.sleeps) >= 3  # progress every step: a paced flight, not one wait


def test_a_slow_uav_with_nothing_moving_reaches_the_goal_as_the_plan_does(client):
    """At 0.13 m/s the demo's diagonal takes about 4,200 s, past the time-aware horizon: with
    no mover there is nothing to keep the separation from, so the flight is not bound by it."""
    body = {"map_id": "demo", "start": [8, 8], "goal": [392, 388], "uav": {"speed_mps": 0.13}}
    planned = client.post("/v1/plan", json=body).json()
    assert planned["reached"] and planned["metrics"]["arrival_s"] > 3_600
    flown = stream_events(client, {**body, "simulation": {"dt_s": 2.0, "progress_every": 10_000}})
    assert [name for name, _, _ in flown] == ["plan", "done"]
    done = flown[-1][2]
    assert done["status"] == "reached", done
    assert done["metrics"]["arrival_s"] == pytest.approx(planned["metrics"]["arrival_s"], rel=0.05)


def test_the_openapi_documents_every_event_and_its_schema(client):
    spec = client.get("/openapi.json").json()
    operation = spec["paths"]["/v1/replan/stream"]["post"]
    stream = operation["responses"]["200"]["content"]["text/event-stream"]
    variants = stream["itemSchema"]["oneOf"]
    names = [v["properties"]["event"]["const"] for v in variants]
    assert names == ["plan", "replan", "progress", "done", "error"]
    schemas = spec["components"]["schemas"]
    for variant in variants:
        reference = variant["properties"]["data"]["contentSchema"]["$ref"]
        assert reference.split("/")[-1] in schemas
    assert "Last-Event-ID" in [p["name"] for p in operation["parameters"]]
    assert "422" in operation["responses"] and "404" in operation["responses"]


def _readme_example() -> dict[str, Any]:
    text = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    block = re.search(r"curl -N [^\n]*/v1/replan/stream.*?-d '(\{.*?\})'", text, re.S)
    assert block, "the README has no curl -N example of /v1/replan/stream"
    return json.loads(block.group(1))


def test_the_readme_curl_example_streams_a_whole_flight(client):
    events = stream_events(client, _readme_example())
    assert events[0][0] == "plan" and events[-1][0] == "done"
    assert events[-1][2]["status"] == "reached"


def test_a_flight_with_a_vertical_envelope_carries_z_on_its_plans_waypoints(client, history_events):
    envelope = {"altitude": {"min_m": 20, "max_m": 60, "cruise_m": 40}}
    at_level = stream_events(client, flight_body(uav=envelope))
    plans = [(n, d) for n, _, d in at_level if n in ("plan", "replan")]
    flat = [(n, d) for n, _, d in history_events if n in ("plan", "replan")]
    assert [n for n, _ in flat] == ["plan", "replan"]
    # the climb to its level takes 20 / 3 s: the lurker has crossed when the UAV gets there
    assert [n for n, _ in plans] == ["plan"]
    level_m = plans[0][1]["plan"]["metrics"]["cruise_m"]
    assert level_m == 20  # the band's bottom: the least climb on an open map, as /v1/plan
    for name, level in plans:
        heights = [w["z"] for w in level["plan"]["waypoints"]]
        assert heights[-1] == 0.0 and set(heights[1:-1]) == {level_m}  # one level, landing
        assert heights[0] == (0.0 if name == "plan" else level_m)  # a replan: in the air
        assert level["plan"]["metrics"]["cruise_m"] == level_m
        STREAM_EVENTS[name].model_validate(level)
    assert all("z" not in w for _, plain in flat for w in plain["plan"]["waypoints"])  # flat
    shed = {"id": "shed", "polygon": [[60, 70], [80, 70], [80, 90], [60, 90]], "height_m": 8}
    heights = {**OPEN_MAP, "obstacles": [shed]}  # a map with heights: the default envelope
    first = stream_events(client, flight_body(map=heights, moving_obstacles=[]))[0]
    assert first[0] == "plan" and {w["z"] for w in first[2]["plan"]["waypoints"]} == {0.0, 20.0}


def test_the_done_event_carries_z_on_the_flown_path_as_the_plans_do(client, history_events):
    envelope = {"altitude": {"min_m": 20, "max_m": 60, "cruise_m": 40}}
    at_level = stream_events(client, flight_body(uav=envelope))
    (name, _, done), (_, _, plain) = at_level[-1], history_events[-1]
    assert name == "done" and done["status"] == plain["status"] == "reached"
    heights = [w["z"] for w in done["waypoints"]]
    assert heights[0] == heights[-1] == 0.0 and max(heights) == 20.0  # climb, level, descent
    assert done["metrics"]["cruise_m"] == 20.0
    assert done["metrics"]["climb_m"] == done["metrics"]["descent_m"] == 20.0
    assert all("z" not in w for w in plain["waypoints"])  # flat: as before
    assert "cruise_m" not in plain["metrics"]  # a flat flight's figures: as before
    STREAM_EVENTS["done"].model_validate(done)
    shed = {"id": "shed", "polygon": [[60, 70], [80, 70], [80, 90], [60, 90]], "height_m": 8}
    heights_map = {**OPEN_MAP, "obstacles": [shed]}  # a map with heights: the default envelope
    last = stream_events(client, flight_body(map=heights_map, moving_obstacles=[]))[-1]
    assert last[0] == "done" and max(w["z"] for w in last[2]["waypoints"]) == 20.0
