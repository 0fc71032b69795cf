"""POST /v1/replan/stream on the real app, read with a real SSE client (httpx-sse)."""

from __future__ import annotations

import itertools
import json
import re
from contextlib import aclosing
from pathlib import Path
from typing import Any

import anyio
import pytest
from httpx_sse import connect_sse

from planner import Deadline
from service.flows import streaming
from service.schemas import STREAM_EVENTS, ReplanStreamRequest

OPEN_MAP = {"bounds": [0, 0, 200, 100], "resolution_m": 1.0, "obstacles": []}
START, GOAL = [10.0, 50.0], [190.0, 50.0]
# Stands still 30 m beside the line until t = 19 s, then crosses it northwards at 5 m/s, right
# where the UAV (4 m/s) is at t = 25 s: a UAV that sees only the history learns of the motion
# at 19 s and must replan.
LURKER = {
    "id": "lurker",
    "radius_m": 2.0,
    "samples": [
        {"t": 0.0, "position": [110.0, 20.0]},
        {"t": 19.0, "position": [110.0, 20.0]},
        {"t": 35.0, "position": [110.0, 100.0]},
    ],
}
REQUIRED_M = 0.5 + 2.0 + 0.6
TIMING_KEYS = {"took_ms", "planning_ms"}


def _body(**extra: Any) -> dict[str, Any]:
    return {
        "map": OPEN_MAP,
        "start": START,
        "goal": GOAL,
        "moving_obstacles": [LURKER],
        "simulation": {"dt_s": 0.5, "progress_every": 4},
        **extra,
    }


def _events(client, body, headers=None) -> list[tuple[str, str, dict[str, Any]]]:
    with connect_sse(
        client, "POST", "/v1/replan/stream", json=body, headers=dict(headers or {})
    ) as source:
        assert source.response.status_code == 200, source.response.read()
        assert source.response.headers["content-type"].startswith("text/event-stream")
        return [(event.event, event.id, event.json()) for event in source.iter_sse()]


def _untimed(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _untimed(v) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list | tuple):
        return [_untimed(v) for v in value]
    return value


@pytest.fixture(scope="module")
def history_events(client):
    return _events(client, _body())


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
    events = _events(client, _body(simulation={"observe": "full", "progress_every": 50}))
    name, _, done = events[-1]
    assert name == "done" and done["status"] == "reached"
    assert done["metrics"]["min_separation_m"] >= REQUIRED_M - 1e-6


def test_the_same_request_is_the_same_flight_and_resumes_after_last_event_id(
    client, history_events
):
    again = _events(client, _body())
    assert _untimed(again) == _untimed(history_events)
    resumed = _events(client, _body(), headers={"Last-Event-ID": "2"})
    assert _untimed(resumed) == _untimed(history_events[3:])
    assert resumed[0][1] == "3"


def _simulation_time(name: str, data: dict[str, Any]) -> float:
    if name == "done":
        return data["waypoints"][-1]["t"] if data["waypoints"] else 0.0
    return data.get("time_s", 0.0)


def test_realtime_paces_the_events_at_the_simulation_clock(make_client, manual_clock):
    body = _body(
        start=[100.0, 50.0],
        goal=[106.0, 50.0],  # 6 m at 4 m/s: a 1.5 s flight
        moving_obstacles=[],
        simulation={"realtime": True, "progress_every": 1},
    )
    with make_client(clock=manual_clock.clock()) as paced:
        events = _events(paced, body)
    times = [_simulation_time(name, data) for name, _, data in events]
    assert times[-1] == pytest.approx(1.5, abs=0.5) and times == sorted(times)
    # each event waits on the service's clock for the simulation time since the one before
    # (the clock moves only by those waits; the first event starts the pace and does not wait)
    gaps = [later - earlier for earlier, later in itertools.pairwise(times)]
    assert manual_clock.sleeps == pytest.approx([gap for gap in gaps if gap > 0])
    assert sum(manual_clock.sleeps) == pytest.approx(times[-1] - times[0])
    assert len(manual_clock.sleeps) >= 3  # progress every step: a paced flight, not one wait


def test_a_stream_whose_deadline_passes_before_it_starts_is_a_problem(make_client):
    with make_client(stream_deadline_s=1e-9) as hurried:
        response = hurried.post("/v1/replan/stream", json=_body())
    assert response.status_code == 422 and response.json()["code"] == "planning_timeout"


def test_the_preparation_makes_the_first_plan_so_it_leaves_with_the_headers(client):
    """One thread hop makes the flight and its first plan; the stream starts with that plan."""
    runtime = client.app.state.runtime
    request = ReplanStreamRequest.model_validate(_body())
    flight = streaming.prepare_flight(runtime, request, Deadline.after(60.0), "anonymous")
    assert isinstance(flight.first, tuple) and flight.first[0] == "plan"
    first_plan = flight.first[1]

    async def first_event():
        async with aclosing(streaming.flight_events(runtime, flight)) as events:
            return await anext(events)

    event = anyio.run(first_event)
    assert (event.event, event.id) == ("plan", "0") and event.data is first_plan


def test_a_planning_error_mid_flight_ends_the_stream_with_an_error_event(client):
    """The flight is cancelled (as a client that goes away does) after its first plan."""
    runtime = client.app.state.runtime
    request = ReplanStreamRequest.model_validate(_body())
    deadline = Deadline.after(60.0)
    flight = streaming.prepare_flight(runtime, request, deadline, "anonymous")
    deadline.cancel()

    async def collect():
        return [event async for event in streaming.flight_events(runtime, flight)]

    events = anyio.run(collect)
    assert [(e.event, e.id) for e in events] == [("plan", "0"), ("error", "1")]
    assert (events[1].data.code, events[1].data.status) == ("cancelled", 503)
    assert runtime.work.in_flight == 0


def test_a_goal_no_plan_can_reach_ends_the_stream_as_goal_unreachable(client):
    """The goal sits in a closed courtyard: no mover is to blame, and no waiting helps.

    The stream says what POST /v1/plan says of the same problem (goal_unreachable, between
    the points as sent), not no_safe_plan.
    """
    ring = {
        "id": "ring",
        "polygon": [[150, 30], [180, 30], [180, 70], [150, 70]],
        "holes": [[[155, 35], [175, 35], [175, 65], [155, 65]]],
    }
    body = _body(map={**OPEN_MAP, "obstacles": [ring]}, goal=[165.0, 50.0], moving_obstacles=[])
    events = _events(client, body)
    assert [name for name, _, _ in events] == ["error"]
    problem = events[0][2]
    assert problem["code"] == "goal_unreachable"
    assert "start (10, 50) to goal (165, 50)" in problem["detail"]
    plan_body = {key: body[key] for key in ("map", "start", "goal")}
    assert client.post("/v1/plan", json=plan_body).json()["code"] == "goal_unreachable"


def test_a_slow_uav_with_nothing_moving_reaches_the_goal_as_the_plan_does(client):
    """At 0.13 m/s the demo's diagonal takes about 4,200 s, past the time-aware horizon: with
    no mover there is nothing to keep the separation from, so the flight is not bound by it."""
    body = {"map_id": "demo", "start": [8, 8], "goal": [392, 388], "uav": {"speed_mps": 0.13}}
    planned = client.post("/v1/plan", json=body).json()
    assert planned["reached"] and planned["metrics"]["arrival_s"] > 3_600
    flown = _events(client, {**body, "simulation": {"dt_s": 2.0, "progress_every": 10_000}})
    assert [name for name, _, _ in flown] == ["plan", "done"]
    done = flown[-1][2]
    assert done["status"] == "reached", done
    assert done["metrics"]["arrival_s"] == pytest.approx(planned["metrics"]["arrival_s"], rel=0.05)


@pytest.mark.parametrize(
    ("change", "status", "code"),
    [
        ({"map_id": "f" * 64, "map": None}, 404, "unknown_map"),
        ({"start": [-5.0, 50.0]}, 422, "start_out_of_bounds"),
        ({"moving_obstacles": [{**LURKER, "radius_m": 0.0}]}, 422, "track_radius_not_positive"),
        ({"simulation": {"dt_s": 0.0}}, 422, "validation_error"),
        ({"simulation": {"observe": "psychic"}}, 422, "validation_error"),
    ],
)
def test_a_bad_request_is_a_problem_before_any_event(client, change, status, code):
    body = {key: value for key, value in {**_body(), **change}.items() if value is not None}
    response = client.post("/v1/replan/stream", json=body)
    assert response.status_code == status, response.text
    assert response.headers["content-type"] == "application/problem+json"
    assert response.json()["code"] == code


def test_a_stream_gives_its_planning_place_back_when_it_ends(client):
    work = client.app.state.runtime.work
    _events(client, _body(simulation={"progress_every": 100}))
    client.post("/v1/replan/stream", json={**_body(), "start": [-5.0, 50.0]})
    assert work.in_flight == 0


def test_a_full_service_refuses_a_stream_with_503(make_client):
    with make_client(planning_threads=1, planning_queue=0) as small:
        work = small.app.state.runtime.work
        with work.admitted():  # the one place is taken
            response = small.post("/v1/replan/stream", json=_body())
    assert response.status_code == 503 and response.json()["code"] == "overloaded"


def test_a_last_event_id_that_is_not_a_number_is_refused(client):
    response = client.post("/v1/replan/stream", json=_body(), headers={"Last-Event-ID": "x"})
    assert response.status_code == 422
    assert response.json()["code"] == "validation_error"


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
    events = _events(client, _readme_example())
    assert events[0][0] == "plan" and events[-1][0] == "done"
    assert events[-1][2]["status"] == "reached"


def test_a_stream_s_steps_wait_for_a_planning_thread(make_client, monkeypatch):
    """Steps run on the planning threads: while the only one is taken, no step starts."""
    steps: list[int] = []
    real_pull = streaming._pull

    def counted(*args):
        steps.append(1)
        return real_pull(*args)

    monkeypatch.setattr(streaming, "_pull", counted)
    with make_client(planning_threads=1) as small:
        runtime = small.app.state.runtime
        request = ReplanStreamRequest.model_validate(_body())
        flight = streaming.prepare_flight(runtime, request, Deadline.after(60.0), "anonymous")
        steps.clear()  # the first event was made by the preparation

        async def two_events(hold: bool) -> list[str]:
            names = []
            async with aclosing(streaming.flight_events(runtime, flight)) as events:
                holder = object()  # what a plan running on the only thread does
                if hold:
                    await runtime.work._threads.acquire_on_behalf_of(holder)
                with anyio.move_on_after(1.0):
                    async for event in events:
                        names.append(event.event)
                        if len(names) == 2:
                            break
                if hold:
                    runtime.work._threads.release_on_behalf_of(holder)
            return names

        assert anyio.run(two_events, True) == ["plan"] and steps == []
        flight = streaming.prepare_flight(runtime, request, Deadline.after(60.0), "anonymous")
        assert len(anyio.run(two_events, False)) == 2 and steps


def _at_the_stop(make_client, simulation: dict[str, Any], before_stop: int) -> list[Any]:
    """The events of a flight whose service stops after ``before_stop`` events were sent."""
    with make_client() as fresh:
        runtime = fresh.app.state.runtime
        request = ReplanStreamRequest.model_validate(_body(simulation=simulation))
        flight = streaming.prepare_flight(runtime, request, Deadline.after(600.0), "anonymous")
        registry = runtime.metrics.registry

        def progress() -> float | None:
            return registry.get_sample_value("skyroute_replan_events_total", {"event": "progress"})

        async def collect() -> list[Any]:
            async with aclosing(streaming.flight_events(runtime, flight)) as events:
                sent = [await anext(events) for _ in range(before_stop)]
                made = progress()
                async with anyio.create_task_group() as group:
                    group.start_soon(_append_rest, events, sent)
                    while progress() == made:  # the next event is made (paced: it waits)
                        await anyio.sleep(0.01)
                    runtime.work.stop(grace_s=600.0)
            return sent

        return anyio.run(collect)


async def _append_rest(events: Any, sent: list[Any]) -> None:
    sent.extend([event async for event in events])


@pytest.mark.parametrize(
    ("simulation", "before_stop"),
    [({"realtime": True, "dt_s": 10.0, "progress_every": 1}, 1), ({"progress_every": 1}, 3)],
    ids=["paced", "unpaced"],
)
def test_at_a_shutdown_a_stream_ends_with_shutting_down_and_the_id_to_resume_after(
    make_client, simulation, before_stop
):
    """Paced: the stop cuts the 10 s wait for the next event. Unpaced: the next step."""
    events = _at_the_stop(make_client, simulation, before_stop)
    assert "done" not in [event.event for event in events]  # the stop ended it, not the flight
    last, before = events[-1], events[-2]
    assert (last.event, last.data.code, last.data.status) == ("error", "shutting_down", 503)
    assert last.id == before.id and f"Last-Event-ID: {before.id}" in last.data.detail


def test_a_flight_with_a_vertical_envelope_carries_z_on_its_plans_waypoints(client, history_events):
    envelope = {"altitude": {"min_m": 20, "max_m": 60, "cruise_m": 40}}
    at_level = _events(client, _body(uav=envelope))
    plans = [(n, d) for n, _, d in at_level if n in ("plan", "replan")]
    flat = [(n, d) for n, _, d in history_events if n in ("plan", "replan")]
    assert [n for n, _ in plans] == [n for n, _ in flat] == ["plan", "replan"]
    for (_, level), (_, plain) in zip(plans, flat, strict=True):
        waypoints = level["plan"]["waypoints"]
        assert {w["z"] for w in waypoints} == {40.0} and level["plan"]["metrics"]["cruise_m"] == 40
        assert [{k: w[k] for k in "xyt"} for w in waypoints] == plain["plan"]["waypoints"]
        assert all("z" not in w for w in plain["plan"]["waypoints"])  # flat: as before
        STREAM_EVENTS["plan"].model_validate(level)
    shed = {"id": "shed", "polygon": [[60, 70], [80, 70], [80, 90], [60, 90]], "height_m": 8}
    heights = {**OPEN_MAP, "obstacles": [shed]}  # a map with heights: the default envelope
    first = _events(client, _body(map=heights, moving_obstacles=[]))[0]
    assert first[0] == "plan" and {w["z"] for w in first[2]["plan"]["waypoints"]} == {30.0}
