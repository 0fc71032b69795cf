"""Airspace subscriptions: the typed events of an area's stream, and its resumption.

``POST /v1/airspace/{map_id}/subscriptions/stream`` sends ``subscribed`` (or ``gap``, when the
map's log no longer holds the changes after the ``Last-Event-ID`` resumed after: read the area
again), then ``created``, ``changed`` and ``deleted`` (:class:`IntentChanged`: the caller's own
intent whole, another tenant's as the airspace it takes), and ``expired`` last, when the
area's end has passed. Every event's ``id`` is its change's number in the map's log.
:class:`SubscriptionState` follows one subscription across its connections: one that breaks,
ends early or is told the service is shutting down is opened again with ``Last-Event-ID``
(to any replica: the log is the store's), so no change is missed or seen twice, and an intent
that left the area while it was away comes as an ``IntentChanged`` with ``inside`` False.

>>> state = SubscriptionState(BaseClient("http://127.0.0.1:8000"), "m1", None)
>>> [state.take(line) for line in ["event: subscribed", "id: 7",
...     'data: {"map_id": "m1", "after_seq": 7}', ""]][-1]
Subscribed(id='7', map_id='m1', after_seq=7)
>>> state.request_headers()["Last-Event-ID"]
'7'
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any
from urllib.parse import quote

import httpx

from clients.base import BaseClient
from clients.errors import StreamBrokenError
from clients.events import SSEReader
from clients.intent_results import Intent, ReservedAirspace
from clients.problem_lookup import error_for_problem
from clients.results import Problem
from clients.utm import Volume4D

__all__ = [
    "Expired",
    "Gap",
    "IntentChanged",
    "Subscribed",
    "SubscriptionEvent",
    "SubscriptionState",
    "subscription_body",
    "subscription_path",
]

_RESUMABLE = (
    httpx.ConnectError,
    httpx.ConnectTimeout,
    httpx.ReadError,
    httpx.ReadTimeout,  # a quiet area sends nothing for a while: open it again
    httpx.RemoteProtocolError,
)
_RESUMED_AFTER = ("shutting_down",)  # an error event that says: reconnect (to another replica)


@dataclass(frozen=True)
class Subscribed:
    """First event: the stream sends the changes after ``after_seq`` (query the area now)."""

    id: str | None
    map_id: str
    after_seq: int


@dataclass(frozen=True)
class Gap:
    """First event instead of :class:`Subscribed`: changes after the id resumed are lost.

    Read the area's intents again (``query_intents``) and replace what was kept.
    """

    id: str | None
    map_id: str
    requested_after: int
    oldest_kept: int | None
    after_seq: int


@dataclass(frozen=True)
class IntentChanged:
    """An intent that meets the area was ``created``, ``changed`` or ``deleted``.

    ``intent`` is the caller's own (whole; its ``conflicts`` are not sent: ``get_intent``),
    else None and ``airspace`` is another tenant's; ``inside`` is False for a deletion and for
    a change that took the intent out of the area (drop it): a stream resumed after a break
    announces so every intent that left the area meanwhile. An intent that expires sends
    nothing: drop it at its ``expires_at``.
    """

    id: str | None
    seq: int
    kind: str
    changed_at: float
    inside: bool
    intent: Intent | None
    airspace: ReservedAirspace | None


@dataclass(frozen=True)
class Expired:
    """Last event: the area's ``time_end`` (UNIX seconds) has passed."""

    id: str | None
    time_end: float


SubscriptionEvent = Subscribed | Gap | IntentChanged | Expired


def _decoder(map_id: str) -> Any:
    def decode(name: str, data: Mapping[str, Any], id: str | None) -> SubscriptionEvent | Problem:
        if name == "subscribed":
            return Subscribed(id, str(data["map_id"]), int(data["after_seq"]))
        if name == "gap":
            oldest = data.get("oldest_kept")
            return Gap(
                id=id,
                map_id=str(data["map_id"]),
                requested_after=int(data["requested_after"]),
                oldest_kept=None if oldest is None else int(oldest),
                after_seq=int(data["after_seq"]),
            )
        if name in ("created", "changed", "deleted"):
            own, other = data.get("intent"), data.get("airspace")
            return IntentChanged(
                id=id,
                seq=int(data["seq"]),
                kind=name,
                changed_at=float(data["changed_at"]),
                inside=bool(data["inside"]),
                intent=None if own is None else Intent.from_json({"map_id": map_id, **own}),
                airspace=None if other is None else ReservedAirspace.from_json(other),
            )
        if name == "expired":
            return Expired(id, float(data["time_end"]))
        if name == "error":
            return Problem.from_json(data.get("problem", data))
        raise ValueError(f"unknown subscription event {name!r}")

    return decode


def subscription_path(map_id: str) -> str:
    """The stream's path on a map."""
    return f"/v1/airspace/{quote(map_id, safe='')}/subscriptions/stream"


def subscription_body(area: Volume4D | Mapping[str, Any]) -> dict[str, Any]:
    """The body: the area and time to watch, an F3548 Volume4D."""
    return {"extents": area.to_json() if isinstance(area, Volume4D) else dict(area)}


class SubscriptionState:
    """One subscription across its connections: where to resume, when it is over.

    Each connection resumes after the last event's id. A connection that breaks, ends before
    ``expired`` or carries a ``shutting_down`` error is opened again after a doubling delay;
    ``retries`` breaks in a row (no event between them) raise
    :class:`~clients.errors.StreamBrokenError`. Any other ``error`` event raises its problem.
    """

    def __init__(self, client: BaseClient, map_id: str, last_event_id: str | None) -> None:
        self.client = client
        self.map_id = map_id
        self.last_event_id = last_event_id
        self.done = False
        self.reconnect = False  # the service asked to reconnect (shutting down)
        self.breaks = 0
        self.reader: SSEReader[SubscriptionEvent | Problem] = SSEReader(_decoder(map_id))

    def request_headers(self) -> dict[str, str]:
        """Headers of the next connection (a new reader starts with it)."""
        self.reader = SSEReader(_decoder(self.map_id))
        self.reader.last_event_id = self.last_event_id
        self.reconnect = False
        headers = {"Accept": "text/event-stream"}
        if self.last_event_id is not None:
            headers["Last-Event-ID"] = self.last_event_id
        return headers

    def take(self, line: str) -> SubscriptionEvent | None:
        """The event a line completes; an ``error`` event asks to reconnect or raises."""
        event = self.reader.feed(line)
        if event is None:
            return None
        if isinstance(event, Problem):
            if event.code not in _RESUMED_AFTER:
                raise error_for_problem(event)
            self.reconnect = True
            return None
        self.last_event_id = self.reader.last_event_id
        self.breaks = 0
        self.done = isinstance(event, Expired)
        return event

    def delay_after_break(self, error: httpx.TransportError | None) -> float:
        """Seconds to wait before resuming, or raise (a transport error not worth resuming)."""
        if error is not None and not isinstance(error, _RESUMABLE):
            raise self.client.transport_error(error) from error
        if isinstance(error, httpx.ReadTimeout):
            return 0.0  # a quiet area, not a failure: open it again at once
        if self.breaks >= self.client.retries:
            why = f"{type(error).__name__}: {error}" if error else "it ended before 'expired'"
            raise StreamBrokenError(
                f"the subscription broke ({why}) after event {self.last_event_id}",
                self.last_event_id,
            ) from error
        self.breaks += 1
        return float(self.client.backoff_s * 2 ** (self.breaks - 1))
