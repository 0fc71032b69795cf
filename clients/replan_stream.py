"""The replanning stream and session as both clients send them: bodies, resumption, the URL.

:class:`StreamState` follows one ``POST /v1/replan/stream`` across its reconnections (resumed
with ``Last-Event-ID``); :func:`session_url` and :func:`session_start` open the WebSocket
session. The sync and async clients only run the loops.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import httpx

from clients.base import BaseClient, PlanOptions, Point, plan_body
from clients.errors import StreamBrokenError
from clients.events import DoneEvent, ErrorEvent, SSEReader, StreamEvent, event_from
from clients.problem_lookup import error_for_problem

__all__ = [
    "SESSION_PATH",
    "STREAM_PATH",
    "StreamState",
    "session_start",
    "session_url",
    "stream_body",
]

STREAM_PATH = "/v1/replan/stream"
SESSION_PATH = "/v1/replan/ws"
_RESUMABLE = (httpx.ConnectError, httpx.ConnectTimeout, httpx.ReadError, httpx.RemoteProtocolError)


def stream_body(
    start: Point,
    goal: Point,
    *,
    moving_obstacles: Sequence[Mapping[str, Any]] = (),
    simulation: Mapping[str, Any] | None = None,
    published_zones: Sequence[Mapping[str, Any]] = (),
    **options: Any,
) -> dict[str, Any]:
    """The body of ``POST /v1/replan/stream``: a plan request, the true tracks, the simulation.

    ``published_zones`` are ``{"at_s": ..., "zone": {...}}``: no-fly zones the flight is told
    of at their times.
    """
    body = plan_body(start, goal, PlanOptions(**options))
    body["moving_obstacles"] = [dict(track) for track in moving_obstacles]
    if published_zones:
        body["published_zones"] = [dict(published) for published in published_zones]
    if simulation:
        body["simulation"] = dict(simulation)
    return body


class StreamState:
    """One replanning stream across its reconnections: the events seen, where to resume.

    A connection that breaks (or ends) before ``done`` is opened again with ``Last-Event-ID``
    (the service re-runs the same deterministic flight and skips what was sent), at most
    ``retries`` times; then :class:`~clients.errors.StreamBrokenError`.
    """

    def __init__(self, client: BaseClient, last_event_id: str | None) -> None:
        self.client = client
        self.last_event_id = last_event_id
        self.done = False
        self.reconnect = False  # the replanning stream never asks: it resumes only on a break
        self.breaks = 0
        self.reader = SSEReader(event_from)

    def request_headers(self) -> dict[str, str]:
        """Headers of the next connection (a new reader starts with it)."""
        self.reader = SSEReader(event_from)
        self.reader.last_event_id = self.last_event_id
        headers = {"Accept": "text/event-stream"}
        if self.last_event_id is not None:
            headers["Last-Event-ID"] = self.last_event_id
        return headers

    def take(self, line: str) -> StreamEvent | None:
        """The event a line completes (an ``error`` event raises its typed problem)."""
        event = self.reader.feed(line)
        if event is None:
            return None
        self.last_event_id = self.reader.last_event_id
        if isinstance(event, ErrorEvent):
            raise error_for_problem(event.problem)
        self.done = isinstance(event, DoneEvent)
        return event

    def delay_after_break(self, error: httpx.TransportError | None) -> float:
        """Seconds to wait before resuming, or raise: the stream broke (``error``) or ended."""
        if error is not None and not isinstance(error, _RESUMABLE):
            raise self.client.transport_error(error) from error
        if self.breaks >= self.client.retries:
            why = f"{type(error).__name__}: {error}" if error else "it ended before 'done'"
            raise StreamBrokenError(
                f"the replanning stream broke ({why}) after event {self.last_event_id}",
                self.last_event_id,
            ) from error
        self.breaks += 1
        return float(self.client.backoff_s * 2 ** (self.breaks - 1))


def session_url(base_url: str) -> str:
    """The WebSocket URL of the replanning session (``ws://`` or ``wss://``).

    >>> session_url("https://sky.example/api")
    'wss://sky.example/api/v1/replan/ws'
    """
    scheme, _, rest = base_url.partition("://")
    return f"{'wss' if scheme == 'https' else 'ws'}://{rest}{SESSION_PATH}"


def session_start(start: Point, goal: Point, **options: Any) -> dict[str, Any]:
    """The session's first message: the problem (as a plan request) with ``type: start``."""
    return {"type": "start", **plan_body(start, goal, PlanOptions(**options))}
