"""Admission: a body still arriving holds no planning place, and bodies arriving are bounded.

The app is called as ASGI (:mod:`tests.service.asgi_exchange`: a body that trickles, a client
that stays), inside one event loop with a bound on the whole scenario.
"""

from __future__ import annotations

import json

import anyio

from tests.service.asgi_exchange import PLAN, Exchange, call, run_bounded, start, until


def test_a_request_whose_body_is_still_coming_holds_no_place(make_client):
    """One place in all: a body that trickles in leaves it to a plan whose body is whole."""
    with make_client(planning_threads=1, planning_queue=0) as client:
        app, runtime = client.app, client.app.state.runtime
        whole = json.dumps(PLAN).encode()
        slow = Exchange([whole[:1], whole[1:]])
        answers: dict[str, Exchange] = {}

        async def scenario() -> None:
            async with anyio.create_task_group() as group:
                start(group, app, slow, "/v1/plan")
                await until(lambda: slow.asked >= 2)  # its first byte is in, the rest is not
                answers["readyz"] = await call(app, "GET", "/readyz")
                answers["plan"] = await call(app, "POST", "/v1/plan", PLAN)
                answers["in_flight"] = runtime.work.in_flight
                slow.more.set()  # the rest of the body: now it is admitted and planned
                await until(lambda: slow.status is not None and slow.body.endswith(b"}"))
                slow.leave.set()

        run_bounded(scenario)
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
                start(group, client.app, slow, "/v1/plan")
                await until(lambda: slow.asked >= 2)  # its headers and first byte are in
                sent.append(time.monotonic())
                slow.more.set()  # the rest of the body
                await until(lambda: slow.status is not None and slow.body.endswith(b"}"))
                slow.leave.set()

        run_bounded(scenario)
    assert slow.status == 200, slow.body[:300]
    assert seen and seen[0] >= sent[0]  # admitted after the last part was sent, not before


def test_a_body_that_does_not_arrive_in_time_is_answered_408(make_client):
    with make_client(body_read_timeout_s=0.2) as client:
        app, runtime = client.app, client.app.state.runtime
        stalled = Exchange([b"{", b"}"], declared=100_000)

        async def scenario() -> None:
            async with anyio.create_task_group() as group:
                start(group, app, stalled, "/v1/plan")
                await until(lambda: stalled.status is not None)
                stalled.leave.set()
                stalled.more.set()

        run_bounded(scenario)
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
                    start(group, app, exchange, "/v1/plan", client=address)
                await until(lambda: all(exchange.asked >= 2 for exchange in pending))
                start(group, app, third, "/v1/plan", client="a")
                start(group, app, fourth, "/v1/plan", client="c")
                await until(lambda: third.status is not None and fourth.status is not None)
                for exchange in (*pending, third, fourth):
                    exchange.more.set()
                    exchange.leave.set()

        run_bounded(scenario)
        assert (third.status, third.problem_code()) == (429, "too_many_requests")
        assert third.headers["retry-after"] == "1" and third.asked == 0
        assert (fourth.status, fourth.problem_code()) == (503, "overloaded")
        assert [exchange.status for exchange in pending] == [422, 422, 422]  # '{}' is no plan
