"""The ASGI guard in front of the body: API key first, then planning admission, then the app.

A request to ``/v1`` without a valid key is answered 401 before a byte of its body is read
(whatever the body: malformed, huge, streamed). A planning request then takes its place in the
planning queue (:meth:`service.app.work.WorkGate.admit`) here, before its body is read or
validated, and holds it until its answer (a stream included) is sent: when the queue is full or
the service is stopping it is answered 503 ``overloaded`` or ``shutting_down`` at once, at the
cost of its headers only.
"""

from __future__ import annotations

from starlette.datastructures import Headers
from starlette.types import ASGIApp, Receive, Scope, Send

from service.app.runtime import Runtime, check_api_key
from service.app.work import PLACE_KEY, Place
from service.problems.errors import ServiceError
from service.problems.handlers import problem_response
from service.problems.table import problem_for

__all__ = ["PLANNING_PREFIXES", "GuardMiddleware", "is_planning"]

PROTECTED_PREFIX = "/v1/"
PLANNING_PREFIXES = ("/v1/plan", "/v1/maps", "/v1/replan", "/v1/fleet")
_MAP_DOCUMENT_PREFIX = "/v1/maps/"  # GET builds a map another worker registered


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
            place = self._admit(scope, path)
        except ServiceError as refusal:
            await self._refuse(refusal, path, scope, receive, send)
            return
        if place is None:
            await self.app(scope, receive, send)
            return
        try:
            await self.app(scope, receive, send)
        finally:
            self.runtime.work.release(place)

    def _admit(self, scope: Scope, path: str) -> Place | None:
        """Check the key; admit planning work (its place, left in the request's state)."""
        check_api_key(self.runtime.settings, _offered_key(Headers(scope=scope)))
        if not is_planning(scope.get("method", ""), path):
            return None
        state = scope.setdefault("state", {})
        place = self.runtime.work.admit(state.get("arrived_at"))
        state[PLACE_KEY] = place
        return place

    async def _refuse(
        self, refusal: ServiceError, path: str, scope: Scope, receive: Receive, send: Send
    ) -> None:
        problem = problem_for(refusal, instance=path)
        self.runtime.metrics.rejections.labels(code=problem.code).inc()
        await problem_response(problem)(scope, receive, send)
