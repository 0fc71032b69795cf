"""POST /v1/airspace/{map_id}/subscriptions/stream: an area's intent changes, streamed (SSE)."""

from __future__ import annotations

from collections.abc import AsyncIterator
from typing import Annotated, Any

from fastapi import APIRouter, Depends, Header, Path
from fastapi.sse import EventSourceResponse, ServerSentEvent

from service.app.runtime import ApiKey, RuntimeDep, Tenant
from service.flows.subscription_changes import Opening, open_watch
from service.flows.subscriptions import subscription_events
from service.problems.openapi import problem_responses
from service.routes.event_docs import document_events
from service.schemas.subscriptions import SUBSCRIPTION_EVENTS, SubscriptionRequest

__all__ = ["SUBSCRIPTION_PATH", "document_subscription_events", "router"]

SUBSCRIPTION_PATH = "/v1/airspace/{map_id}/subscriptions/stream"

router = APIRouter(prefix="/v1/airspace", tags=["airspace"], dependencies=[ApiKey])

MapIdPath = Annotated[
    str,
    Path(max_length=100, description="A registered map id, or 'demo'.", examples=["demo"]),
]
LastEventId = Annotated[
    str | None,
    Header(
        alias="Last-Event-ID",
        pattern=r"^[0-9]{1,18}$",
        description="Resume after this event id (a change's number in the map's log).",
    ),
]


async def _opened(
    map_id: MapIdPath,
    body: SubscriptionRequest,
    runtime: RuntimeDep,
    tenant: Tenant,
    last_event_id: LastEventId = None,
) -> AsyncIterator[Opening]:
    """The subscription opened before the stream starts (a bad request is a problem answer).

    It holds its subscription slot (503 ``overloaded`` when all are taken) until the stream
    ends: the dependency's exit runs once the response is over.
    """
    resume_after = None if last_event_id is None else int(last_event_id)
    with runtime.subscriptions.held():
        yield await runtime.run(open_watch, runtime, map_id, body, tenant, resume_after)


OpeningDep = Annotated[Opening, Depends(_opened)]


@router.post(
    "/{map_id}/subscriptions/stream",
    response_class=EventSourceResponse,
    summary="Watch an area's intents: every creation, change and deletion, as Server-Sent Events",
    responses=problem_responses(400, 401, 404, 413, 415, 422, 500, 503),
)
async def subscribe(opening: OpeningDep, runtime: RuntimeDep) -> AsyncIterator[ServerSentEvent]:
    """Stream every change of an intent whose volumes meet ``extents`` (exactly, in 4D).

    Events (``id:`` the change's number in the map's log, ``data:`` JSON): first
    ``subscribed`` (the log's latest change, or the ``Last-Event-ID`` resumed after: read the
    area's intents now with ``POST .../intents/query`` and apply what follows), or ``gap`` when
    the log no longer holds the changes after the ``Last-Event-ID`` (read the area's intents
    again and replace what you kept; the stream goes on from the latest change); then
    ``created``, ``changed`` and ``deleted``: the caller's own intent whole under ``intent``
    (id, version, ovn, ``operational_intent``), another tenant's only as the airspace it takes
    under ``airspace``; ``inside: false`` on a deletion and on a change that took an intent out
    of the area (the log keeps the version a change replaced, so a stream resumed with
    ``Last-Event-ID`` announces every intent that left the area since, and nothing of those
    that were never in it). An intent that merely expires is not a change: nothing is sent (its
    ``expires_at`` says when it goes). Changes come from the store's log, so a change made on
    any replica is seen by every subscriber; the log is read every ``subscription_poll_s``.
    ``expired`` ends the stream once the area's ``time_end`` has passed. The stream holds no
    planning place; at most ``max_subscriptions`` are open (else 503 ``overloaded``). At a
    shutdown it ends with an ``error`` event ``shutting_down``; reconnect (to another replica)
    with the id of the last event as ``Last-Event-ID``.
    """
    async for event in subscription_events(runtime, opening):
        yield event


def document_subscription_events(openapi: dict[str, Any]) -> dict[str, Any]:
    """Give the subscription's 200 answer one item schema per event name."""
    return document_events(
        openapi,
        SUBSCRIPTION_PATH,
        SUBSCRIPTION_EVENTS,
        "A text/event-stream: subscribed or gap, then created, changed and deleted events, "
        "until expired or an error.",
    )
