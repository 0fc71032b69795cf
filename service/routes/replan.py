"""POST /v1/replan/stream: the closed loop over the given tracks, as Server-Sent Events."""

from __future__ import annotations

from collections.abc import AsyncIterator
from typing import Annotated, Any

from fastapi import APIRouter, Depends, Header, Request
from fastapi.sse import EventSourceResponse, ServerSentEvent

from service.app.guard import STREAM_PATH
from service.app.runtime import ApiKey, RuntimeDep, Tenant
from service.app.settings import Settings
from service.app.validation import off_loop_validation
from service.flows import streaming
from service.problems.openapi import problem_responses
from service.routes.event_docs import document_events
from service.schemas.streaming import STREAM_EVENTS, ReplanStreamRequest

__all__ = ["STREAM_PATH", "document_stream_events", "router"]


def _stream_budget(settings: Settings) -> float:
    """A stream's deadline (its body's validation included): ``stream_deadline_s``."""
    return settings.stream_deadline_s


router = APIRouter(
    prefix="/v1",
    tags=["replan"],
    dependencies=[ApiKey],
    route_class=off_loop_validation(_stream_budget),
)


async def _prepared(
    body: ReplanStreamRequest, runtime: RuntimeDep, request: Request, tenant: Tenant
) -> streaming.Flight:
    """The flight, prepared before the stream starts: a bad request is a problem answer.

    Preparing (a map build, perhaps, and the first plan) is admitted planning work; then the
    stream gives its planning place back and keeps only its stream's place. The flight's
    deadline is ``stream_deadline_s`` from the request's admission (its body arrived).
    """
    work = runtime.work
    deadline = work.deadline_for(request, _stream_budget(runtime.settings))
    flight = await work.run(
        request, deadline, streaming.prepare_flight, runtime, body, deadline, tenant
    )
    work.streaming(work.place_of(request))
    return flight


FlightDep = Annotated[streaming.Flight, Depends(_prepared)]
LastEventId = Annotated[
    str | None,
    Header(
        alias="Last-Event-ID",
        pattern=r"^[0-9]{1,9}$",
        description="Resume after this event id (the same request body re-runs the same "
        "deterministic flight; events up to this id are skipped).",
    ),
]


@router.post(
    "/replan/stream",
    response_class=EventSourceResponse,
    summary="Fly the plan while obstacles move, replanning, as Server-Sent Events",
    responses=problem_responses(400, 401, 404, 413, 415, 422, 500, 503, 507),
)
async def replan_stream(
    flight: FlightDep, runtime: RuntimeDep, last_event_id: LastEventId = None
) -> AsyncIterator[ServerSentEvent]:
    """Simulate the flight step by step and stream what happens.

    Events (``event:`` name, ``id:`` sequence number from 0, ``data:`` JSON): ``plan`` (the
    first plan), ``replan`` (each new plan, with the reason: a predicted conflict, or a no-fly
    zone of ``published_zones`` that the plan meets from its ``at_s`` on), ``progress``
    (position and time every ``simulation.progress_every`` steps), then ``done`` (the flown path
    with times and its metrics) or ``error`` (problem details). ``simulation.realtime`` paces
    the events at the simulation's clock. Closing the connection stops the simulation. When the
    service shuts down, the stream ends at once with an ``error`` event of code
    ``shutting_down`` whose id is that of the last event sent: resume on another replica with it
    as ``Last-Event-ID``.
    """
    resume_after = int(last_event_id) if last_event_id is not None else None
    async for event in streaming.flight_events(runtime, flight, resume_after):
        yield event


def document_stream_events(openapi: dict[str, Any]) -> dict[str, Any]:
    """Give the stream's 200 answer one item schema per event name, each with its data model."""
    return document_events(
        openapi,
        STREAM_PATH,
        STREAM_EVENTS,
        "A text/event-stream of plan, replan, progress, then done or error events.",
    )
