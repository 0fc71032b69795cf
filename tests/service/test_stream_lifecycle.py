"""A replanning stream's life: its preparation, its refusals, its errors, its thread, its stop.

A bad request or a full service is a problem before any event; the preparation makes the first
plan; an error mid flight ends the stream with an error event; steps wait for a planning
thread; a shutdown ends a stream with the id to resume after.
"""

from __future__ import annotations

from contextlib import aclosing
from typing import Any

import anyio
import pytest

from planner import Deadline
from service.flows import streaming
from service.schemas import ReplanStreamRequest
from tests.service.replan_requests import LURKER, OPEN_MAP, flight_body, stream_events


def test_a_stream_whose_deadline_passes_before_it_starts_is_a_problem(make_client):
    with make_client(stream_deadline_s=1e-9) as hurried:
        response = hurried.post("/v1/replan/stream", json=flight_body())
    assert response.status_code == 422 and response.json()["code"] == "planning_timeout"


def test_the_preparation_makes_the_first_plan_so_it_leaves_with_the_headers(client):
    """One thread hop makes the flight and its first plan; the stream starts with that plan."""
    runtime = client.app.state.runtime
    request = ReplanStreamRequest.model_validate(flight_body())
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
    request = ReplanStreamRequest.model_validate(flight_body())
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
    body = flight_body(
        map={**OPEN_MAP, "obstacles": [ring]}, goal=[165.0, 50.0], moving_obstacles=[]
    )
    events = stream_events(client, body)
    assert [name for name, _, _ in events] == ["error"]
    problem = events[0][2]
    assert problem["code"] == "goal_unreachable"
    assert "start (10, 50) to goal (165, 50)" in problem["detail"]
    plan_body = {key: body[key] for key in ("map", "start", "goal")}
    assert client.post("/v1/plan", json=plan_body).json()["code"] == "goal_unreachable"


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
    body = {key: value for key, value in {**flight_body(), **change}.items() if value is not None}
    response = client.post("/v1/replan/stream", json=body)
    assert response.status_code == status, response.text
    assert response.headers["content-type"] == "application/problem+json"
    assert response.json()["code"] == code


def test_a_stream_gives_its_planning_place_back_when_it_ends(client):
    work = client.app.state.runtime.work
    stream_events(client, flight_body(simulation={"progress_every": 100}))
    client.post("/v1/replan/stream", json={**flight_body(), "start": [-5.0, 50.0]})
    assert work.in_flight == 0


def test_a_full_service_refuses_a_stream_with_503(make_client):
    with make_client(planning_threads=1, planning_queue=0) as small:
        work = small.app.state.runtime.work
        with work.admitted():  # the one place is taken
            response = small.post("/v1/replan/stream", json=flight_body())
    assert response.status_code == 503 and response.json()["code"] == "overloaded"


def test_a_last_event_id_that_is_not_a_number_is_refused(client):
    response = client.post("/v1/replan/stream", json=flight_body(), headers={"Last-Event-ID": "x"})
    assert response.status_code == 422
    assert response.json()["code"] == "validation_error"


def test_a_stream_s_steps_wait_for_a_planning_thread(make_client, monkeypatch):
    """Steps run on the planning threads: while the only one is taken, the next step waits.

    The wait is observed, not timed: the step is seen queued on the thread limiter with no step
    made, and once the thread is given back it makes the next event.
    """
    steps: list[int] = []
    real_pull = streaming._pull

    def counted(*args):
        steps.append(1)
        return real_pull(*args)

    monkeypatch.setattr(streaming, "_pull", counted)
    with make_client(planning_threads=1) as small:
        runtime = small.app.state.runtime
        threads = runtime.work._threads
        request = ReplanStreamRequest.model_validate(flight_body())
        flight = streaming.prepare_flight(runtime, request, Deadline.after(60.0), "anonymous")
        steps.clear()  # the first event was made by the preparation
        names: list[str] = []

        async def read_two(events) -> None:
            async for event in events:
                names.append(event.event)
                if len(names) == 2:
                    return

        async def held_then_given_back() -> tuple[list[str], int]:
            holder = object()  # what a plan running on the only thread does
            await threads.acquire_on_behalf_of(holder)
            async with aclosing(streaming.flight_events(runtime, flight)) as events:
                with anyio.fail_after(60):  # a bound on the scenario, not a measured time
                    async with anyio.create_task_group() as group:
                        group.start_soon(read_two, events)
                        while threads.statistics().tasks_waiting == 0:
                            await anyio.sleep(0.01)
                        while_held = (list(names), len(steps))
                        threads.release_on_behalf_of(holder)
            return while_held

        assert anyio.run(held_then_given_back) == (["plan"], 0)  # queued, and no step made
        assert len(names) == 2 and steps  # the thread given back: the step ran


def _at_the_stop(make_client, simulation: dict[str, Any], before_stop: int) -> list[Any]:
    """The events of a flight whose service stops after ``before_stop`` events were sent."""
    with make_client() as fresh:
        runtime = fresh.app.state.runtime
        request = ReplanStreamRequest.model_validate(flight_body(simulation=simulation))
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
