"""The ASGI guard in front of the body: API key first, then planning admission, then the app.

A request to ``/v1`` without a valid key is answered 401 before a byte of its body is read
(whatever the body: malformed, huge, streamed), and a planning request is answered 503
``overloaded`` or ``shutting_down`` at once when the queue is full or the service is stopping.
The routes check both again (the admission for real); this only keeps refused work cheap.
"""

from __future__ import annotations

from starlette.datastructures import Headers
from starlette.types import ASGIApp, Receive, Scope, Send

from service.errors import OverloadedError, ServiceError, ShuttingDownError, UnauthorizedError
from service.handlers import problem_response
from service.problems import problem_for
from service.runtime import Runtime, check_api_key

__all__ = ["GuardMiddleware", "PLANNING_PREFIXES"]

PROTECTED_PREFIX = "/v1/"
PLANNING_PREFIXES = ("/v1/plan", "/v1/maps", "/v1/replan", "/v1/fleet")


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
        """Answer the refusal as problem+json, or pass the request on untouched."""
        path = scope.get("path", "") if scope["type"] == "http" else ""
        refusal = self._refusal(scope, path) if path.startswith(PROTECTED_PREFIX) else None
        if refusal is None:
            await self.app(scope, receive, send)
            return
        problem = problem_for(refusal, instance=path)
        self.runtime.metrics.rejections.labels(code=problem.code).inc()
        await problem_response(problem)(scope, receive, send)

    def _refusal(self, scope: Scope, path: str) -> ServiceError | None:
        try:
            check_api_key(self.runtime.settings, _offered_key(Headers(scope=scope)))
        except UnauthorizedError as error:
            return error
        if scope.get("method") != "POST" or not path.startswith(PLANNING_PREFIXES):
            return None
        work = self.runtime.work
        if work.stopping:
            return ShuttingDownError("the service is shutting down; retry on another replica")
        if work.full:
            return OverloadedError("the planning queue is full; retry shortly")
        return None
