"""Admission of streams: between its steps one holds no place; streams have a bound, a share.

The app is called as ASGI (:mod:`tests.service.asgi_exchange`), inside one event loop with a
bound on the whole scenario.
"""

from __future__ import annotations

import json
import threading
from typing import Any

import anyio
import pytest

from service.flows import streaming
from tests.service.asgi_exchange import (
    PLAN,
    SCENARIO_BOUND_S,
    Exchange,
    call,
    run_bounded,
    start,
    until,
)

OPEN_MAP = {"bounds": [0, 0, 200, 100], "resolution_m": 1.0, "obstacles": []}
# A flight of half an hour (180 m at 0.1 m/s), paced: between its events it only waits.
SLOW_FLIGHT = {
    "map": OPEN_MAP,
    "start": [10.0, 50.0],
    "goal": [190.0, 50.0],
    "uav": {"speed_mps": 0.1},
    "simulation": {"realtime": True, "progress_every": 1},
}


def _stream() -> Exchange:
    return Exchange([json.dumps(SLOW_FLIGHT).encode()])


def test_a_stream_that_paces_its_events_holds_no_planning_place(make_client):
    """One place in all: a realtime stream has made its first plan and waits; a plan goes."""
    with make_client(planning_threads=1, planning_queue=0) as client:
        app, work = client.app, client.app.state.runtime.work
        stream = _stream()
        seen: dict[str, Any] = {}

        async def scenario() -> None:
            async with anyio.create_task_group() as group:
                start(group, app, stream, "/v1/replan/stream")
                await until(lambda: b"event: plan" in stream.body)
                seen["plan"] = await call(app, "POST", "/v1/plan", PLAN)
                seen["metrics"] = (await call(app, "GET", "/metrics")).body.decode()
                stream.leave.set()

        run_bounded(scenario)
        assert seen["plan"].status == 200, seen["plan"].body[:300]
        assert "skyroute_planning_in_flight 0.0" in seen["metrics"]
        assert "skyroute_replan_streams_open 1.0" in seen["metrics"]
        assert work.streams_open == 0


def test_streams_have_their_own_bound(make_client):
    with make_client(max_streams=1) as client:
        app = client.app
        first, second = _stream(), _stream()
        seen: dict[str, Any] = {}

        async def scenario() -> None:
            async with anyio.create_task_group() as group:
                start(group, app, first, "/v1/replan/stream")
                await until(lambda: b"event: plan" in first.body)
                start(group, app, second, "/v1/replan/stream")
                await until(lambda: second.status is not None)
                seen["plan"] = await call(app, "POST", "/v1/plan", PLAN)
                first.leave.set()
                second.leave.set()

        run_bounded(scenario)
        assert second.status == 503, second.body[:300]
        assert second.problem_code() == "overloaded" and b"replanning streams" in second.body
        assert seen["plan"].status == 200


@pytest.fixture
def held_steps(monkeypatch):
    """Every stream step (not a first plan) after ``hold`` waits in its thread until ``go``."""
    hold, go = threading.Event(), threading.Event()
    held: list[int] = []
    real_pull = streaming._pull

    def pull(*args: Any) -> Any:
        flight = args[1]
        if hold.is_set() and flight.first is not streaming._END:  # not the preparation's
            held.append(1)
            assert go.wait(SCENARIO_BOUND_S)
        return real_pull(*args)

    monkeypatch.setattr(streaming, "_pull", pull)
    return hold, go, held


def test_the_steps_of_streams_leave_plans_their_share_of_the_threads(make_client, held_steps):
    """Two threads, half for streams: two streams stepping at once take one; a plan the other."""
    hold, go, held = held_steps
    with make_client(planning_threads=2, planning_deadline_s=5.0) as client:
        app, work = client.app, client.app.state.runtime.work
        body = {**SLOW_FLIGHT, "simulation": {"progress_every": 1}, "uav": {"speed_mps": 1.0}}
        streams = [Exchange([json.dumps(body).encode()]) for _ in range(2)]
        seen: dict[str, Any] = {}
        real_run_step, entered = work.run_step, []

        async def counted_step(*args: Any) -> Any:
            entered.append(1)
            return await real_run_step(*args)

        work.run_step = counted_step

        async def scenario() -> None:
            hold.set()
            async with anyio.create_task_group() as group:
                for stream in streams:
                    start(group, app, stream, "/v1/replan/stream")
                await until(lambda: len(entered) >= 2 and held)  # both streams want a thread
                seen["plan"] = await call(app, "POST", "/v1/plan", PLAN)
                seen["held"] = len(held)
                go.set()
                for stream in streams:
                    stream.leave.set()

        try:
            run_bounded(scenario)
        finally:
            go.set()
        assert seen["plan"].status == 200, seen["plan"].body[:300]
        assert seen["held"] == 1  # the other stream's step waited for the streams' share
