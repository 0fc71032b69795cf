"""Events of the replanning stream and session, typed, and the Server-Sent Events line reader.

``POST /v1/replan/stream`` sends ``plan``, ``replan`` (with its reason), ``progress``, then
``done`` (or ``error``, which the clients raise as the problem's typed error). The WebSocket
session answers ``plan``, ``replan``, ``pong`` and ``error`` messages of the same shapes.

>>> reader = SSEReader(event_from)
>>> [reader.feed(line) for line in ["event: progress", "id: 3",
...     'data: {"step": 8, "time_s": 4.0, "position": [26.0, 50.0]}', ""]][-1]
ProgressEvent(id='3', step=8, time_s=4.0, position=(26.0, 50.0))
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Generic, Protocol, TypeVar

from clients.results import Metrics, Problem, Waypoint

if TYPE_CHECKING:  # the CLI's --help imports this module, and never httpx
    import httpx

__all__ = [
    "DoneEvent",
    "ErrorEvent",
    "FlightMetrics",
    "PlanEvent",
    "PongEvent",
    "ProgressEvent",
    "ReplanEvent",
    "ReplanReason",
    "SSEReader",
    "Separation",
    "StreamEvent",
    "TimedPlan",
    "event_from",
]

E = TypeVar("E")
E_co = TypeVar("E_co", covariant=True)


@dataclass(frozen=True)
class TimedPlan:
    """A plan of the closed loop: waypoints with absolute times, and its figures."""

    waypoints: tuple[Waypoint, ...]
    metrics: Metrics

    @property
    def points(self) -> tuple[tuple[float, float], ...]:
        """The path's ``(x, y)`` points."""
        return tuple((w.x, w.y) for w in self.waypoints)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> TimedPlan:
        """Read ``{"waypoints", "metrics"}``."""
        return cls(
            tuple(Waypoint.from_json(w) for w in data["waypoints"]),
            Metrics.from_json(data["metrics"]),
        )


@dataclass(frozen=True)
class ReplanReason:
    """Why the plan changed: the predicted conflict and the fix (``apf_detour`` or ``replan``)."""

    obstacle_id: str | None
    conflict_time_s: float | None
    predicted_distance_m: float | None
    method: str
    took_ms: float


@dataclass(frozen=True)
class Separation:
    """The closest approach to one moving obstacle."""

    obstacle_id: str
    distance_m: float
    time_s: float


@dataclass(frozen=True)
class FlightMetrics:
    """Figures of the flown path."""

    length_m: float
    min_clearance_m: float | None
    min_separation_m: float | None
    separations: tuple[Separation, ...]
    replans: int
    arrival_s: float | None
    collisions: int
    separation_losses: int
    steps: int


@dataclass(frozen=True)
class PlanEvent:
    """The first plan, at departure (``id``: the event id; None in a WebSocket session)."""

    id: str | None
    time_s: float
    plan: TimedPlan


@dataclass(frozen=True)
class ReplanEvent:
    """A new plan from the UAV's position at ``time_s``, and its reason."""

    id: str | None
    time_s: float
    plan: TimedPlan
    reason: ReplanReason


@dataclass(frozen=True)
class ProgressEvent:
    """Where the UAV is at ``time_s``."""

    id: str | None
    step: int
    time_s: float
    position: tuple[float, float]


@dataclass(frozen=True)
class DoneEvent:
    """How the flight ended (``reached``, ``no_safe_plan``, ``timeout``), its path and figures."""

    id: str | None
    status: str
    detail: str | None
    waypoints: tuple[Waypoint, ...]
    metrics: FlightMetrics


@dataclass(frozen=True)
class ErrorEvent:
    """A problem inside the stream or session (streams raise it as its typed error)."""

    id: str | None
    problem: Problem


@dataclass(frozen=True)
class PongEvent:
    """The session's answer to ``ping``."""

    id: str | None


StreamEvent = PlanEvent | ReplanEvent | ProgressEvent | DoneEvent | ErrorEvent | PongEvent


def _optional(value: Any) -> float | None:
    return None if value is None else float(value)


def _flight_metrics(data: Mapping[str, Any]) -> FlightMetrics:
    return FlightMetrics(
        length_m=float(data["length_m"]),
        min_clearance_m=_optional(data.get("min_clearance_m")),
        min_separation_m=_optional(data.get("min_separation_m")),
        separations=tuple(
            Separation(str(s["obstacle_id"]), float(s["distance_m"]), float(s["time_s"]))
            for s in data.get("separations") or ()
        ),
        replans=int(data.get("replans", 0)),
        arrival_s=_optional(data.get("arrival_s")),
        collisions=int(data.get("collisions", 0)),
        separation_losses=int(data.get("separation_losses", 0)),
        steps=int(data.get("steps", 0)),
    )


def event_from(name: str, data: Mapping[str, Any], id: str | None = None) -> StreamEvent:
    """The typed event of a name (``event:`` or a message's ``type``) and its JSON data."""
    if name == "plan":
        return PlanEvent(id, float(data["time_s"]), TimedPlan.from_json(data["plan"]))
    if name == "replan":
        reason = data["reason"]
        return ReplanEvent(
            id,
            float(data["time_s"]),
            TimedPlan.from_json(data["plan"]),
            ReplanReason(
                obstacle_id=reason.get("obstacle_id"),
                conflict_time_s=_optional(reason.get("conflict_time_s")),
                predicted_distance_m=_optional(reason.get("predicted_distance_m")),
                method=str(reason.get("method", "")),
                took_ms=float(reason.get("took_ms", 0.0)),
            ),
        )
    if name == "progress":
        x, y = data["position"]
        return ProgressEvent(id, int(data["step"]), float(data["time_s"]), (float(x), float(y)))
    if name == "done":
        return DoneEvent(
            id,
            str(data["status"]),
            data.get("detail"),
            tuple(Waypoint.from_json(w) for w in data.get("waypoints") or ()),
            _flight_metrics(data["metrics"]),
        )
    if name == "pong":
        return PongEvent(id)
    if name == "error":
        problem = data.get("problem", data)
        return ErrorEvent(id, Problem.from_json(problem))
    raise ValueError(f"unknown event {name!r}")


class ResumedStream(Protocol[E_co]):
    """One SSE stream across its connections, as the clients follow it.

    :class:`~clients.replan_stream.StreamState` and :class:`~clients.subscriptions.
    SubscriptionState` are the two: headers for each connection (``Last-Event-ID``), the event
    a line completes, ``done`` at the last event, ``reconnect`` when the service asked for a new
    connection, and the delay before one (or the error that ends the stream).
    """

    done: bool
    reconnect: bool

    def request_headers(self) -> dict[str, str]: ...

    def take(self, line: str) -> E_co | None: ...

    def delay_after_break(self, error: httpx.TransportError | None) -> float: ...


class SSEReader(Generic[E]):
    """Turns ``text/event-stream`` lines into typed events (one per blank-line-ended block).

    ``decode(name, data, id)`` makes the event of a block (:func:`event_from` for the
    replanning stream); a block without data is none.
    """

    def __init__(self, decode: Callable[[str, Mapping[str, Any], str | None], E]) -> None:
        self.last_event_id: str | None = None
        self._decode = decode
        self._name = "message"
        self._data: list[str] = []

    def feed(self, line: str) -> E | None:
        """Take one line (without its newline); the event it completes, if any."""
        if line == "":
            return self._dispatch()
        if line.startswith(":"):
            return None  # a comment (keep-alive)
        field, _, value = line.partition(":")
        value = value.removeprefix(" ")
        if field == "event":
            self._name = value
        elif field == "data":
            self._data.append(value)
        elif field == "id" and "\0" not in value:
            self.last_event_id = value
        return None

    def _dispatch(self) -> E | None:
        name, data = self._name, "\n".join(self._data)
        self._name, self._data = "message", []
        if not data:
            return None
        return self._decode(name, json.loads(data), self.last_event_id)
