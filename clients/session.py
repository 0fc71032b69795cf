"""The live replanning session over ``WS /v1/replan/ws``: blocking and asyncio, on websockets.

Open it with the problem, then tell it what the UAV sees and where it is; the service answers
with a new plan whenever the plan changes. :meth:`ReplanSession.sync` sends a ``ping`` and
returns the events that came before its ``pong``: every answer to what was sent before it.

>>> with client.replan_session((10, 50), (190, 50), map=open_map) as session:  # doctest: +SKIP
...     session.plan.metrics.length_m
...     session.observe("lurker", 2.0, 19.5, (110, 22))
...     [type(event).__name__ for event in session.sync()]
180.0
['ReplanEvent']
"""

from __future__ import annotations

import inspect
import json
from collections.abc import Mapping
from types import TracebackType
from typing import Any

from clients.base import Point
from clients.errors import ResponseError
from clients.events import ErrorEvent, PlanEvent, PongEvent, StreamEvent, TimedPlan, event_from
from clients.problem_lookup import error_for_problem

__all__ = ["AsyncReplanSession", "ReplanSession", "SESSION_SUBPROTOCOL"]

SESSION_SUBPROTOCOL = "skyroute.v1"


def _event(text: str | bytes) -> StreamEvent:
    data = json.loads(text)
    return event_from(str(data.get("type")), data)


def _observation(obstacle_id: str, radius_m: float, t_s: float, position: Point) -> str:
    return json.dumps(
        {
            "type": "observation",
            "obstacle_id": obstacle_id,
            "radius_m": float(radius_m),
            "t": float(t_s),
            "position": [float(position[0]), float(position[1])],
        }
    )


def _position(t_s: float, position: Point) -> str:
    return json.dumps({"type": "position", "t": float(t_s), "position": [*map(float, position)]})


def _zone(t_s: float, zone: Mapping[str, Any]) -> str:
    return json.dumps({"type": "zone", "t": float(t_s), "zone": dict(zone)})


def _first_plan(event: StreamEvent) -> TimedPlan:
    if isinstance(event, ErrorEvent):
        raise error_for_problem(event.problem)
    if not isinstance(event, PlanEvent):
        raise ResponseError(f"the session answered {type(event).__name__} to start", 101)
    return event.plan


class ReplanSession:
    """A blocking session; ``plan`` is the current plan (updated by each replan received)."""

    def __init__(
        self,
        url: str,
        start_message: Mapping[str, Any],
        headers: dict[str, str],
        open_timeout_s: float,
    ) -> None:
        from websockets.sync.client import connect

        # websockets 17 deprecates a connect() outside a with block unless legacy=True says
        # so; older releases have no such flag and connect directly.
        legacy = {"legacy": True} if "legacy" in inspect.signature(connect).parameters else {}
        connecting: Any = connect  # (its overloads turn on the flag's literal value)
        self._socket = connecting(
            url,
            additional_headers=headers,
            subprotocols=[SESSION_SUBPROTOCOL],
            open_timeout=open_timeout_s,
            **legacy,
        )
        self._socket.send(json.dumps(dict(start_message)))
        self.plan = _first_plan(_event(self._socket.recv()))

    def __enter__(self) -> ReplanSession:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self.close()

    def close(self) -> None:
        """End the session."""
        self._socket.close()

    def observe(self, obstacle_id: str, radius_m: float, t_s: float, position: Point) -> None:
        """An obstacle was seen at ``position`` at ``t_s`` (seconds from departure)."""
        self._socket.send(_observation(obstacle_id, radius_m, t_s, position))

    def update_position(self, t_s: float, position: Point) -> None:
        """The UAV is at ``position`` at ``t_s``."""
        self._socket.send(_position(t_s, position))

    def publish_zone(self, t_s: float, zone: Mapping[str, Any]) -> None:
        """A no-fly zone published at ``t_s`` (a map's zone: ``id``, ``polygon``, ...)."""
        self._socket.send(_zone(t_s, zone))

    def sync(self, timeout_s: float = 60.0) -> list[StreamEvent]:
        """Every answer so far: the events before the ``pong`` of a ``ping`` sent now."""
        self._socket.send(json.dumps({"type": "ping"}))
        events: list[StreamEvent] = []
        while True:
            event = _event(self._socket.recv(timeout=timeout_s))
            if isinstance(event, PongEvent):
                return events
            if hasattr(event, "plan") and not isinstance(event, PlanEvent):
                self.plan = event.plan
            events.append(event)


class AsyncReplanSession:
    """The asyncio session: ``await AsyncReplanSession.open(...)``, then the same calls awaited."""

    def __init__(self, socket: Any, plan: TimedPlan) -> None:
        self._socket = socket
        self.plan = plan

    @classmethod
    async def open(
        cls,
        url: str,
        start_message: Mapping[str, Any],
        headers: dict[str, str],
        open_timeout_s: float,
    ) -> AsyncReplanSession:
        """Connect, send the problem, wait for the first plan."""
        from websockets.asyncio.client import connect

        socket = await connect(
            url,
            additional_headers=headers,
            subprotocols=[SESSION_SUBPROTOCOL],  # type: ignore[list-item]
            open_timeout=open_timeout_s,
        )
        await socket.send(json.dumps(dict(start_message)))
        return cls(socket, _first_plan(_event(await socket.recv())))

    async def __aenter__(self) -> AsyncReplanSession:
        return self

    async def __aexit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        await self.aclose()

    async def aclose(self) -> None:
        """End the session."""
        await self._socket.close()

    async def observe(self, obstacle_id: str, radius_m: float, t_s: float, position: Point) -> None:
        """An obstacle was seen at ``position`` at ``t_s`` (seconds from departure)."""
        await self._socket.send(_observation(obstacle_id, radius_m, t_s, position))

    async def update_position(self, t_s: float, position: Point) -> None:
        """The UAV is at ``position`` at ``t_s``."""
        await self._socket.send(_position(t_s, position))

    async def publish_zone(self, t_s: float, zone: Mapping[str, Any]) -> None:
        """A no-fly zone published at ``t_s`` (a map's zone: ``id``, ``polygon``, ...)."""
        await self._socket.send(_zone(t_s, zone))

    async def sync(self) -> list[StreamEvent]:
        """Every answer so far: the events before the ``pong`` of a ``ping`` sent now."""
        await self._socket.send(json.dumps({"type": "ping"}))
        events: list[StreamEvent] = []
        while True:
            event = _event(await self._socket.recv())
            if isinstance(event, PongEvent):
                return events
            if hasattr(event, "plan") and not isinstance(event, PlanEvent):
                self.plan = event.plan
            events.append(event)
