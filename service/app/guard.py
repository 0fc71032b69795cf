"""The ASGI guard in front of the body: API key first, then planning admission, then the app.

A request to ``/v1`` without a valid key is answered 401 before a byte of its body is read
(whatever the body: malformed, huge, streamed). Once the service is stopping every ``/v1``
request is answered 503 ``shutting_down``. A planning request is then refused at once, at the
cost of its headers only, while the kernels warm up (503 ``not_ready``: it would compile them
inside its own deadline) and when the planning queue (or, for a stream, ``max_streams``) is
full (503 ``overloaded``); else its body is read (:mod:`service.http.bodies`: a time limit, bounds
per client and in all) and only then does it take its place in the planning queue
(:meth:`service.app.work.WorkGate.admit`), which it holds until its answer is sent (a stream
gives it back after its first plan); its deadline starts then. A client that does not send its
body holds no place.
"""

from __future__ import annotations

from starlette.datastructures import Headers
from starlette.types import ASGIApp, Receive, Scope, Send

from service.app.runtime import Runtime, check_api_key
from service.app.work import PLACE_KEY, Place
from service.problems.bodies import problem_for
from service.problems.errors import NotReadyError, ServiceError, ShuttingDownError
from service.problems.handlers import problem_response

__all__ = ["PLANNING_PREFIXES", "STREAM_PATH", "GuardMiddleware", "is_planning"]

PROTECTED_PREFIX = "/v1/"
PLANNING_PREFIXES = ("/v1/plan", "/v1/maps", "/v1/replan", "/v1/fleet")
STREAM_PATH = "/v1/replan/stream"
_MAP_DOCUMENT_PREFIX = "/v1/maps/"  # GET builds a map another worker registered
_CLOSING_CODES = {"body_timeout", "shutting_down"}  # the connection is closed after these


def is_planning(method: str, path: str) -> bool:
    """Whether a request is planning work (it takes a place in the planning queue).

    >>> is_planning("POST", "/v1/plan/batch"), is_planning("GET", "/v1/maps/abc")
    (True, True)
    >>> is_planning("GET", "/v1/airspace/abc/intents"), is_planning("POST", "/v1/airspace/a")
    (False, False)
    """
    if method == "POST":
        return path.startswith(PLANNING_PREFIXES)
    return method == "GET" and path.startswith(_MAP_DOCUMENT_PREFIX)


def _offered_key(headers: Headers) -> str | None:
    key = headers.get("x-api-key")
    if key is not None:
        return key
    scheme, _, token = headers.get("authorization", "").partition(" ")
    return token.strip() if scheme.lower() == "bearer" and token.strip() else None


class GuardMiddleware:
    """Refuse unauthenticated and unadmittable HTTP requests before the body is read."""

    def __init__(self, app: ASGIApp, runtime: Runtime) -> None:
        self.app = app
        self.runtime = runtime

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Answer the refusal as problem+json, or pass the request on (admitted if planning)."""
        path = scope.get("path", "") if scope["type"] == "http" else ""
        if not path.startswith(PROTECTED_PREFIX):
            await self.app(scope, receive, send)
            return
        try:
            planning = self._check(scope, path)
            if not planning:
                await self.app(scope, receive, send)
                return
            arrived = await self.runtime.bodies.read(scope, receive)
            if arrived is None:  # the client went away while sending its body
                return
            place = self._admit(scope, path)
        except ServiceError as refusal:
            await self._refuse(refusal, path, scope, receive, send)
            return
        try:
            await self.app(scope, arrived.replay(receive), send)
        finally:
            self.runtime.work.release(place)

    def _check(self, scope: Scope, path: str) -> bool:
        """Check the key and the stop; whether it is planning work (refused now if it must wait)."""
        check_api_key(self.runtime.settings, _offered_key(Headers(scope=scope)))
        work = self.runtime.work
        if work.stopping:
            raise ShuttingDownError("the service is shutting down; retry on another replica")
        if not is_planning(scope.get("method", ""), path):
            return False
        warming = self.runtime.warming()
        if warming is not None:
            raise NotReadyError(warming)
        refusal = work.refusal(stream=path == STREAM_PATH)
        if refusal is not None:
            raise refusal
        return True

    def _admit(self, scope: Scope, path: str) -> Place:
        """Admit the planning work whose body has arrived (its place, left in its state).

        The request's deadlines count from now: the time its body took to arrive is bounded by
        ``body_read_timeout_s`` instead, and is not the planner's to make up.
        """
        state = scope.setdefault("state", {})
        place = self.runtime.work.admit(stream=path == STREAM_PATH)  # its deadline starts now
        state[PLACE_KEY] = place
        return place

    async def _refuse(
        self, refusal: ServiceError, path: str, scope: Scope, receive: Receive, send: Send
    ) -> None:
        problem = problem_for(refusal, instance=path)
        self.runtime.metrics.rejections.labels(code=problem.code).inc()
        closing = {"Connection": "close"} if problem.code in _CLOSING_CODES else None
        await problem_response(problem, headers=closing)(scope, receive, send)
