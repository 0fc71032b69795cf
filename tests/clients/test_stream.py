"""The replanning stream through the clients, against the real app in this process."""

from __future__ import annotations

from typing import Any

import httpx
import pytest

from clients import AsyncSkyrouteClient, SkyrouteClient
from clients import errors as e
from clients.cli.inprocess import INPROCESS_URL
from clients.events import DoneEvent, PlanEvent, ProgressEvent, ReplanEvent

OPEN_MAP = {"bounds": [0, 0, 200, 100], "resolution_m": 1.0, "obstacles": []}
START, GOAL = (10.0, 50.0), (190.0, 50.0)
# Still beside the line until t = 19 s, then across it at 5 m/s where the UAV is at t = 25 s.
LURKER = {
    "id": "lurker",
    "radius_m": 2.0,
    "samples": [
        {"t": 0.0, "position": [110.0, 20.0]},
        {"t": 19.0, "position": [110.0, 20.0]},
        {"t": 35.0, "position": [110.0, 100.0]},
    ],
}
OPTIONS: dict[str, Any] = {
    "map": OPEN_MAP,
    "moving_obstacles": [LURKER],
    "simulation": {"dt_s": 0.5, "progress_every": 4},
}


def _shape(event: Any) -> tuple[str, str | None]:
    return type(event).__name__, event.id


def test_the_stream_is_typed_events_to_done(sky_client):
    events = list(sky_client.replan_stream(START, GOAL, **OPTIONS))
    assert isinstance(events[0], PlanEvent) and events[0].id == "0"
    assert [event.id for event in events] == [str(i) for i in range(len(events))]
    replans = [event for event in events if isinstance(event, ReplanEvent)]
    assert replans and replans[0].reason.obstacle_id == "lurker"
    assert replans[0].reason.method in ("apf_detour", "replan")
    assert any(isinstance(event, ProgressEvent) for event in events)
    done = events[-1]
    assert isinstance(done, DoneEvent) and done.status == "reached"
    assert done.metrics.replans == len(replans) and done.metrics.collisions == 0
    assert done.waypoints[-1].x == GOAL[0] and done.metrics.min_separation_m is not None
    assert done.metrics.min_separation_m >= 0.5 + 2.0 + 0.6 - 1e-6


def test_last_event_id_resumes_after_that_event(sky_client):
    whole = [_shape(event) for event in sky_client.replan_stream(START, GOAL, **OPTIONS)]
    rest = [
        _shape(ev) for ev in sky_client.replan_stream(START, GOAL, last_event_id="2", **OPTIONS)
    ]
    assert rest == whole[3:]


class _CutOnce(httpx.BaseTransport):
    """Passes requests on; the first stream is cut after ``lines`` lines (a broken connection)."""

    def __init__(self, inner: httpx.BaseTransport, lines: int) -> None:
        self.inner, self.lines, self.resumed_with = inner, lines, []

    def handle_request(self, request: httpx.Request) -> httpx.Response:
        response = self.inner.handle_request(request)
        self.resumed_with.append(request.headers.get("last-event-id"))
        if len(self.resumed_with) > 1:
            return response
        limit = self.lines

        def cut() -> Any:
            for count, line in enumerate(response.stream):  # type: ignore[union-attr]
                if count >= limit:
                    response.close()
                    raise httpx.ReadError("connection reset")
                yield line

        return httpx.Response(response.status_code, headers=response.headers, stream=_Iter(cut()))


class _Iter(httpx.SyncByteStream):
    def __init__(self, chunks: Any) -> None:
        self.chunks = chunks

    def __iter__(self) -> Any:
        return iter(self.chunks)


def test_a_broken_stream_is_resumed_with_last_event_id(inprocess):
    transport = _CutOnce(inprocess.transport, lines=3)
    with SkyrouteClient(INPROCESS_URL, transport=transport) as client:
        client.backoff_s = 0.0
        events = list(client.replan_stream(START, GOAL, **OPTIONS))
    assert len(transport.resumed_with) == 2 and transport.resumed_with[0] is None
    assert transport.resumed_with[1] is not None
    assert [event.id for event in events] == [str(i) for i in range(len(events))]
    assert isinstance(events[-1], DoneEvent)


def test_a_stream_that_keeps_breaking_says_where_to_resume(inprocess):
    class _AlwaysCut(_CutOnce):
        def handle_request(self, request: httpx.Request) -> httpx.Response:
            self.resumed_with = []
            return super().handle_request(request)

    with SkyrouteClient(
        INPROCESS_URL, transport=_AlwaysCut(inprocess.transport, 3), retries=1
    ) as client:
        client.backoff_s = 0.0
        with pytest.raises(e.StreamBrokenError) as caught:
            list(client.replan_stream(START, GOAL, **OPTIONS))
    assert caught.value.last_event_id is not None


def test_a_bad_stream_request_is_its_typed_problem(sky_client):
    bad = {**LURKER, "samples": [{"t": 1.0, "position": [1, 1]}, {"t": 0.0, "position": [2, 2]}]}
    with pytest.raises(e.ProblemError) as caught:
        list(sky_client.replan_stream(START, GOAL, **{**OPTIONS, "moving_obstacles": [bad]}))
    assert caught.value.status == 422 and "moving_obstacles" in (caught.value.problem.field or "")


def test_the_async_stream_gives_the_same_events(inprocess, sky_client):
    expected = [_shape(event) for event in sky_client.replan_stream(START, GOAL, **OPTIONS)]

    async def scenario() -> list[tuple[str, str | None]]:
        transport = httpx.ASGITransport(app=inprocess.app)
        async with AsyncSkyrouteClient(INPROCESS_URL, transport=transport) as client:
            return [_shape(event) async for event in client.replan_stream(START, GOAL, **OPTIONS)]

    assert inprocess.portal is not None
    assert inprocess.portal.call(scenario) == expected
