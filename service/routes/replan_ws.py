"""WS /v1/replan/ws: a live replanning session over a WebSocket, one JSON message at a time.

The client opens with ``{"type": "start", ...}`` (the problem: map or map_id, start, goal, uav,
planner, moving_obstacles known so far, the zone terms departure_at and authorizations) and is
answered with ``{"type": "plan", ...}``. Then it
sends ``{"type": "observation", "obstacle_id", "radius_m", "t", "position"}`` and
``{"type": "position", "t", "position"}`` as they come, and
``{"type": "zone", "t", "zone"}`` when an authority publishes a no-fly zone (the zone as a local
map's obstacles are given, on a GeoJSON map in lon/lat); whenever the plan changes the server
sends ``{"type": "replan", "time_s", "plan", "reason"}``. ``{"type": "ping"}`` is answered with
``{"type": "pong"}``. A malformed or unplannable message is answered with
``{"type": "error", "problem": {...}}`` and the session stays open; a malformed one gets the
problem an HTTP body of the same text gets (same codes, details and field paths).

Every planning step (``start``, ``observation``, ``position``, ``zone``) takes a place in the
service's planning queue for as long as it runs and runs on a planning thread, like an HTTP
plan, within the planning deadline of one HTTP plan (``planning_deadline_s`` from its admission,
the session's ``stream_deadline_s`` from its start at the latest): a step that finds the queue
full, or no thread by its deadline, is answered ``{"type": "error", "problem": {"code":
"overloaded"}}``, one that runs out of time ``{"type": "error", "problem": {"code":
"planning_timeout"}}``, and the session stays open (send it again later). A message of 64 KiB or
more (a start with long tracks) is validated on the planning thread within that deadline, not on
the event loop. ``ping`` takes no place.

Close codes (fatal conditions): 4401 missing or wrong API key; 4408 no message for
``ws_idle_timeout_s``; 1009 a message larger than ``max_body_bytes``; 1013 (try again later)
the planning queue is full when the session opens; 1012 (service restart) the service is
shutting down; 1011 an internal error.

The API key is accepted as the ``X-API-Key`` header, a bearer token, the ``api_key`` query
parameter, or a subprotocol ``key.<KEY>`` offered beside ``skyroute.v1`` (browsers cannot set
headers on a WebSocket).
"""

from __future__ import annotations

from typing import Annotated, Any

import anyio
from fastapi import APIRouter, WebSocket, WebSocketDisconnect
from fastapi.exceptions import RequestValidationError
from pydantic import Field, TypeAdapter, ValidationError

from planner import Deadline, PlanningCancelledError, PlanningError
from service.app.runtime import Runtime, check_api_key
from service.app.validation import LARGE_BODY_BYTES, json_body
from service.flows import sessions
from service.problems.bodies import problem_for
from service.problems.errors import ServiceError, ShuttingDownError, UnauthorizedError
from service.problems.handlers import validation_problem
from service.schemas import Problem
from service.schemas.streaming import (
    ObservationMessage,
    PingMessage,
    PositionMessage,
    SessionStart,
    ZoneMessage,
)

__all__ = [
    "CLOSE_IDLE",
    "CLOSE_OVERLOADED",
    "CLOSE_SHUTTING_DOWN",
    "CLOSE_TOO_BIG",
    "CLOSE_UNAUTHORIZED",
    "SUBPROTOCOL",
    "router",
]

SUBPROTOCOL = "skyroute.v1"
CLOSE_UNAUTHORIZED = 4401
CLOSE_IDLE = 4408
CLOSE_TOO_BIG = 1009
CLOSE_SHUTTING_DOWN = 1012
CLOSE_OVERLOADED = 1013
_KEY_PREFIX = "key."

router = APIRouter(prefix="/v1", tags=["replan"])

ClientMessage = Annotated[
    SessionStart | ObservationMessage | PositionMessage | ZoneMessage | PingMessage,
    Field(discriminator="type"),
]
_MESSAGES: TypeAdapter[Any] = TypeAdapter(ClientMessage)


def _offered_key(websocket: WebSocket, offered: list[str]) -> str | None:
    """The API key from the header, a bearer token, the query or a ``key.`` subprotocol."""
    header = websocket.headers.get("x-api-key")
    if header:
        return header
    authorization = websocket.headers.get("authorization", "")
    if authorization.lower().startswith("bearer "):
        return authorization[7:].strip()
    query = websocket.query_params.get("api_key")
    if query:
        return query
    for protocol in offered:
        if protocol.startswith(_KEY_PREFIX):
            return protocol[len(_KEY_PREFIX) :]
    return None


def _tenant(runtime: Runtime, key: str | None) -> str | None:
    """The key's tenant, or None when it is not a valid key."""
    try:
        return check_api_key(runtime.settings, key)
    except UnauthorizedError:
        return None


def _message(text: str) -> Any:
    """The client message, parsed and validated as the HTTP routes parse and validate a body.

    Raises :class:`RequestValidationError` with the failures FastAPI gives a body (an empty
    message is a missing body, bad JSON its decode error, locations under ``body``, the
    message's type tag left out), so that :func:`validation_problem` words them as it does
    for HTTP.
    """
    if not text:
        missing = {"type": "missing", "loc": ("body",), "msg": "Field required", "input": None}
        raise RequestValidationError([missing], body=text)
    data = json_body(text)
    try:
        return _MESSAGES.validate_python(data)
    except ValidationError as error:  # inside a message, locations start with its type tag
        failures = [
            {**failure, "loc": ("body", *failure["loc"][1:])}
            for failure in error.errors(include_url=False)
        ]
        raise RequestValidationError(failures, body=data) from None


async def _send(websocket: WebSocket, message: dict[str, Any]) -> None:
    await websocket.send_json(message)


def _error_message(problem: Problem) -> dict[str, Any]:
    return {"type": "error", "problem": problem.model_dump(exclude_none=True)}


async def _error(websocket: WebSocket, problem: Problem) -> None:
    await _send(websocket, _error_message(problem))


def _answer(
    runtime: Runtime,
    state: sessions.SessionState,
    message: SessionStart | ObservationMessage | PositionMessage | ZoneMessage,
    step: Deadline,
) -> dict[str, Any] | None:
    """The reply to a message by ``step``, or its error as an error message; on a planning thread.

    The error is answered here, on its thread, so that nothing its frames hold (a map built
    for a start that was refused) outlives the step. A cancellation goes on to the work gate,
    which says whether it is a shutdown.
    """
    try:
        return sessions.handle(runtime, state, message, step)
    except (ShuttingDownError, PlanningCancelledError):
        raise
    except (PlanningError, ServiceError) as error:
        return _error_message(problem_for(error))


async def _handle(
    websocket: WebSocket, runtime: Runtime, state: sessions.SessionState, text: str
) -> None:
    """Answer one client message (errors are answered, never raised).

    A message of :data:`LARGE_BODY_BYTES` or more is validated on a planning thread, as a
    step's first work (within its deadline), like a large HTTP body; a smaller one here.
    """
    message = None
    if len(text) < LARGE_BODY_BYTES:
        try:
            message = _message(text)
        except RequestValidationError as error:
            await _error(websocket, validation_problem(error, None))
            return
        if isinstance(message, PingMessage):
            await _send(websocket, {"type": "pong"})
            return
    try:
        reply = await _step(runtime, state, message, text)
    except ShuttingDownError:
        raise
    except RequestValidationError as error:
        await _error(websocket, validation_problem(error, None))
        return
    except (PlanningError, ServiceError) as error:  # the queue's or the deadline's
        await _error(websocket, problem_for(error))
        return
    if reply is not None:
        await _send(websocket, reply)


async def _step(
    runtime: Runtime, state: sessions.SessionState, message: Any, text: str
) -> dict[str, Any] | None:
    """One planning step: a place, the message validated if it is not yet, then the plan."""
    work = runtime.work
    with work.admitted() as place:
        step = place.deadline(runtime.settings.planning_deadline_s)  # thread wait included
        if message is None:
            message = await work.run(None, step, _message, text)
            step.check("validating the message")
        if isinstance(message, PingMessage):
            return {"type": "pong"}
        return await work.run(None, step, _answer, runtime, state, message, step)


def _opening_refusal(runtime: Runtime) -> tuple[int, str] | None:
    """The close code and reason for a session of a valid key that may not open, or None."""
    if runtime.work.stopping:
        return CLOSE_SHUTTING_DOWN, "the service is shutting down; retry on another replica"
    if runtime.work.full:
        return CLOSE_OVERLOADED, "the planning queue is full; retry shortly"
    return None


@router.websocket("/replan/ws")
async def replan_session(websocket: WebSocket) -> None:
    """A live replanning session (see the module docstring for the messages and close codes)."""
    runtime: Runtime = websocket.app.state.runtime
    offered = list(websocket.scope.get("subprotocols", []))
    await websocket.accept(subprotocol=SUBPROTOCOL if SUBPROTOCOL in offered else None)
    tenant = _tenant(runtime, _offered_key(websocket, offered))
    if tenant is None:
        await websocket.close(CLOSE_UNAUTHORIZED, "an API key is required, or it is not valid")
        return
    refusal = _opening_refusal(runtime)
    if refusal is not None:
        await websocket.close(*refusal)
        return
    state = sessions.SessionState(runtime.cache, tenant)
    limit = runtime.settings.max_body_bytes
    try:  # an unexpected failure propagates: the server logs it and closes with 1011
        while True:
            with anyio.move_on_after(runtime.settings.ws_idle_timeout_s) as idle:
                message = await websocket.receive()
            if idle.cancelled_caught:
                await websocket.close(CLOSE_IDLE, "idle timeout")
                return
            if message["type"] == "websocket.disconnect":
                return
            data = message.get("text")
            if data is None:
                data = (message.get("bytes") or b"").decode("utf-8", errors="replace")
            if len(data) > limit:
                await websocket.close(CLOSE_TOO_BIG, f"messages are limited to {limit} bytes")
                return
            await _handle(websocket, runtime, state, data)
    except WebSocketDisconnect:
        return
    except ShuttingDownError as error:
        await websocket.close(CLOSE_SHUTTING_DOWN, str(error)[:120])
    finally:
        state.close()  # a step still running on its thread stops at its next check; map given back
