"""The service's own absolute URL, as F3548's ``uss_base_url`` gives it to another USS.

The configured ``public_url`` (the address clients reach the service at, behind any proxy)
when set, else the base URL each request was addressed to (its scheme and Host, and the
app's root path: what uvicorn's proxy headers make of them). The middleware keeps it in a
context variable for the request, which the threads it plans in inherit.
"""

from __future__ import annotations

from contextvars import ContextVar

from starlette.requests import HTTPConnection
from starlette.types import ASGIApp, Receive, Scope, Send

__all__ = ["PublicUrlMiddleware", "airspace_url"]

_BASE: ContextVar[str] = ContextVar("skyroute_public_base", default="")


class PublicUrlMiddleware:
    """Note each HTTP or WebSocket request's public base URL for :func:`airspace_url`."""

    def __init__(self, app: ASGIApp, public_url: str | None) -> None:
        self.app = app
        self.configured = None if public_url is None else public_url.rstrip("/")

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Pass the request on with its base URL in the context."""
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        base = self.configured or str(HTTPConnection(scope).base_url).rstrip("/")
        token = _BASE.set(base)
        try:
            await self.app(scope, receive, send)
        finally:
            _BASE.reset(token)


def airspace_url(map_id: str) -> str:
    """The absolute URL of the map's airspace (its path alone outside a request).

    >>> airspace_url("m1")
    '/v1/airspace/m1'
    """
    return f"{_BASE.get()}/v1/airspace/{map_id}"
