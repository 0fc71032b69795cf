"""Admission: a body still arriving holds no planning place, nor does a stream between its steps.

The app is called as ASGI (a receive channel the test controls: a body that trickles, a client
that stays), inside one event loop with a bound on the whole scenario, so that a request the
service keeps waiting fails the test instead of hanging it.
"""

from __future__ import annotations

import json
import threading
from collections.abc import Awaitable, Callable
from typing import Any

import anyio
import pytest

from service.flows import streaming

PLAN = {"map_id": "demo", "start": [8, 8], "goal": [392, 388]}
OPEN_MAP = {"bounds": [0, 0, 200, 100], "resolution_m": 1.0, "obstacles": []}
# A flight of half an hour (180 m at 0.1 m/s), paced: between its events it only waits.
SLOW_FLIGHT = {
    "map": OPEN_MAP,
    "start": [10.0, 50.0],
    "goal": [190.0, 50.0],
    "uav": {"speed_mps": 0.1},
    "simulation": {"realtime": True, "progress_every": 1},
}
SCENARIO_BOUND_S = 60.0

Message = dict[str, Any]


def _scope(method: str, path: str, length: int, client: str = "10.0.0.1") -> Message:
    headers = [(b"content-type", b"application/json"), (b"content-length", str(length).encode())]
    return {"type": "http", "asgi": {"version": "3.0"}, "method": method, "path": path,
            "raw_path": path.encode(), "query_string": b"", "headers": headers,
            "http_version": "1.1", "scheme": "http", "server": ("test", 80),
            "client": (client, 40000), "root_path": ""}  # fmt: skip


class Exchange:
    """One request to the app: its body in parts, the client's stay, and what came back."""

    def __init__(self, parts: list[bytes], declared: int | None = None) -> None:
        self.parts = list(parts)
        self.declared = sum(map(len, parts)) if declared is None else declared
        self.asked = 0  # receive() calls so far
        self.more = anyio.Event()  # the next part (or the disconnect) may go
        self.leave = anyio.Event()  # the client goes away once its body is sent
        self.status: int | None = None
        self.headers: dict[str, str] = {}
        self.body = b""

    async def receive(self) -> Message:
        self.asked += 1
        if self.parts:
            if self.asked > 1:
                await self.more.wait()
                self.more = anyio.Event()
            part = self.parts.pop(0)
            return {"type": "http.request", "body": part, "more_body": bool(self.parts)}
        await self.leave.wait()
        return {"type": "http.disconnect"}

    async def send(self, message: Message) -> None:
        if message["type"] == "http.response.start":
            self.status = message["status"]
            self.headers = {k.decode().lower(): v.decode() for k, v in message["headers"]}
        elif message["type"] == "http.response.body":
            self.body += message.get("body", b"")

    def problem_code(self) -> str:
        return str(json.loads(self.body)["code"])


async def _until(condition: Callable[[], bool]) -> None:
    while not condition():
        await anyio.sleep(0.01)


async def _call(app: Any, method: str, path: str, body: Any = None, client: str = "10.0.0.9"):
    """A whole request at once, the client staying until the answer is complete."""
    data = b"" if body is None else json.dumps(body).encode()
    exchange = Exchange([data])
    await app(_scope(method, path, len(data), client), exchange.receive, exchange.send)
    return exchange


def _run(scenario: Callable[[], Awaitable[None]]) -> None:
    async def bounded() -> None:
        with anyio.fail_after(SCENARIO_BOUND_S):
            await scenario()

    anyio.run(bounded)


def _start(group: Any, app: Any, exchange: Exchange, path: str, client: str = "10.0.0.1"):
    scope = _scope("POST", path, exchange.declared, client)
    group.start_soon(app, scope, exchange.receive, exchange.send)


# --- Bodies that are still arriving ---------------------------------------------------------


def test_a_request_whose_body_is_still_coming_holds_no_place(make_client):
    """One place in all: a body that trickles in leaves it to a plan whose body is whole."""
    with make_client(planning_threads=1, planning_queue=0) as client:
        app, runtime = client.app, client.app.state.runtime
        whole = json.dumps(PLAN).encode()
        slow = Exchange([whole[:1], whole[1:]])
        answers: dict[str, Exchange] = {}

        async def scenario() -> None:
            async with anyio.create_task_group() as group:
                _start(group, app, slow, "/v1/plan")
                await _until(lambda: slow.asked >= 2)  # its first byte is in, the rest is not
                answers["readyz"] = await _call(app, "GET", "/readyz")
                answers["plan"] = await _call(app, "POST", "/v1/plan", PLAN)
                answers["in_flight"] = runtime.work.in_flight
                slow.more.set()  # the rest of the body: now it is admitted and planned
                await _until(lambda: slow.status is not None and slow.body.endswith(b"}"))
                slow.leave.set()

        _run(scenario)
        assert answers["plan"].status == 200, answers["plan"].body[:300]
        assert answers["readyz"].status == 200, answers["readyz"].body
        assert answers["in_flight"] == 0
        assert slow.status == 200 and runtime.work.in_flight == 0


def test_the_deadline_starts_when_the_body_has_arrived(make_client, monkeypatch):
    """A body held back after its first byte: the plan's deadline counts from the last part."""
    import time

    from service.flows import planning

    seen = []
    real = planning.run_plan

    def recording(runtime, request, deadline, tenant):
        seen.append(deadline.expires_at - (deadline.budget_s or 0.0))
        return real(runtime, request, deadline, tenant)

    monkeypatch.setattr(planning, "run_plan", recording)
    with make_client(planning_deadline_s=30) as client:
        whole = json.dumps(PLAN).encode()
        slow = Exchange([whole[:1], whole[1:]])
        sent: list[float] = []

        async def scenario() -> None:
            async with anyio.create_task_group() as group:
                _start(group, client.app, slow, "/v1/plan")
                await _until(lambda: slow.asked >= 2)  # its headers and first byte are in
                sent.append(time.monotonic())
                slow.more.set()  # the rest of the body
                await _until(lambda: slow.status is not None and slow.body.endswith(b"}"))
                slow.leave.set()

        _run(scenario)
    assert slow.status == 200, slow.body[:300]
    assert seen and seen[0] >= sent[0]  # admitted after the last part was sent, not before


def test_a_body_that_does_not_arrive_in_time_is_answered_408(make_client):
    with make_client(body_read_timeout_s=0.2) as client:
        app, runtime = client.app, client.app.state.runtime
        stalled = Exchange([b"{", b"}"], declared=100_000)

        async def scenario() -> None:
            async with anyio.create_task_group() as group:
                _start(group, app, stalled, "/v1/plan")
                await _until(lambda: stalled.status is not None)
                stalled.leave.set()
                stalled.more.set()

        _run(scenario)
        assert (stalled.status, stalled.problem_code()) == (408, "body_timeout")
        assert stalled.headers["connection"] == "close"
        assert runtime.bodies.pending == 0 and runtime.work.in_flight == 0
        metrics = client.get("/metrics").text
        assert 'skyroute_rejections_total{code="body_timeout"} 1.0' in metrics


def test_bodies_still_arriving_are_bounded_per_client_and_in_all(make_client):
    """Two per client, three in all: a third of one client is 429, a fourth in all 503."""
    settings = {"max_pending_bodies_per_client": 2, "max_pending_bodies": 3}
    with make_client(**settings) as client:
        app = client.app
        pending = [Exchange([b"{", b"}"]) for _ in range(3)]
        third, fourth = Exchange([b"{", b"}"]), Exchange([b"{", b"}"])

        async def scenario() -> None:
            async with anyio.create_task_group() as group:
                for exchange, address in zip(pending, ("a", "a", "b"), strict=True):
                    _start(group, app, exchange, "/v1/plan", client=address)
                await _until(lambda: all(exchange.asked >= 2 for exchange in pending))
                _start(group, app, third, "/v1/plan", client="a")
                _start(group, app, fourth, "/v1/plan", client="c")
                await _until(lambda: third.status is not None and fourth.status is not None)
                for exchange in (*pending, third, fourth):
                    exchange.more.set()
                    exchange.leave.set()

        _run(scenario)
        assert (third.status, third.problem_code()) == (429, "too_many_requests")
        assert third.headers["retry-after"] == "1" and third.asked == 0
        assert (fourth.status, fourth.problem_code()) == (503, "overloaded")
        assert [exchange.status for exchange in pending] == [422, 422, 422]  # '{}' is no plan


# --- Streams between their steps ------------------------------------------------------------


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
                _start(group, app, stream, "/v1/replan/stream")
                await _until(lambda: b"event: plan" in stream.body)
                seen["plan"] = await _call(app, "POST", "/v1/plan", PLAN)
                seen["metrics"] = (await _call(app, "GET", "/metrics")).body.decode()
                stream.leave.set()

        _run(scenario)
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
                _start(group, app, first, "/v1/replan/stream")
                await _until(lambda: b"event: plan" in first.body)
                _start(group, app, second, "/v1/replan/stream")
                await _until(lambda: second.status is not None)
                seen["plan"] = await _call(app, "POST", "/v1/plan", PLAN)
                first.leave.set()
                second.leave.set()

        _run(scenario)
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
                    _start(group, app, stream, "/v1/replan/stream")
                await _until(lambda: len(entered) >= 2 and held)  # both streams want a thread
                seen["plan"] = await _call(app, "POST", "/v1/plan", PLAN)
                seen["held"] = len(held)
                go.set()
                for stream in streams:
                    stream.leave.set()

        try:
            _run(scenario)
        finally:
            go.set()
        assert seen["plan"].status == 200, seen["plan"].body[:300]
        assert seen["held"] == 1  # the other stream's step waited for the streams' share
