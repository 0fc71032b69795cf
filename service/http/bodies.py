"""A planning request's body, read before it is admitted: a time limit, bounds, then replayed.

A request takes a planning place only once its body has arrived (:mod:`service.app.guard`),
so a client that sends its headers and then trickles its body holds no place while it does. It
holds a *pending body* instead, bounded three ways:

* ``body_read_timeout_s`` from the start of the read: a body not whole by then is answered 408
  ``body_timeout`` (:class:`~service.problems.errors.BodyTimeoutError`);
* ``max_pending_bodies_per_client`` per client, the remote address as the server sees it (behind
  a proxy, run uvicorn with ``--proxy-headers`` so that it is the client's): beyond, 429
  ``too_many_requests`` at the headers;
* ``max_pending_bodies`` in all: beyond, 503 ``overloaded`` at the headers.

Memory stays bounded: a pending body is read up to ``max_body_bytes`` and no further (the rest
is the body limit's 413, :mod:`service.http.middleware`), so pending bodies hold at most
``max_pending_bodies * max_body_bytes``, and map registrations, up to ``max_map_body_bytes``
each, at most ``max_pending_map_bodies`` of them; the app reads the same bytes, never a copy. The
settings arrive as one :class:`BodyLimits` (the runtime makes it from the settings).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import anyio
from starlette.datastructures import Headers
from starlette.types import Message, Receive, Scope

from service.problems.errors import BodyTimeoutError, OverloadedError, TooManyRequestsError

__all__ = ["MAP_ROUTE", "ArrivedBody", "BodyLimits", "PendingBodies", "client_of", "is_map_body"]


def client_of(scope: Scope) -> str:
    """The client a request counts against: its remote address (empty when unknown).

    >>> client_of({"client": ("10.0.0.7", 51234)}), client_of({})
    ('10.0.0.7', '')
    """
    client = scope.get("client")
    return str(client[0]) if client else ""


MAP_ROUTE = "/v1/maps"  # POST: registering a map, which may be a whole city


def is_map_body(scope: Scope) -> bool:
    """Whether the request registers a map (its body has the map limits).

    >>> is_map_body({"method": "POST", "path": "/v1/maps"}), is_map_body({"path": "/v1/plan"})
    (True, False)
    """
    return scope.get("method") == "POST" and scope.get("path", "").rstrip("/") == MAP_ROUTE


@dataclass(frozen=True)
class BodyLimits:
    """The bounds on bodies read before admission (the settings of the same names).

    A map registration's body has its own size, time and count (a city's JSON is large).
    """

    max_body_bytes: int
    body_read_timeout_s: float
    max_pending_bodies: int
    max_pending_bodies_per_client: int
    max_map_body_bytes: int = 256 * 1024 * 1024
    map_body_read_timeout_s: float = 120.0
    max_pending_map_bodies: int = 2

    def size_for(self, scope: Scope) -> int:
        """The largest body this request may have (decompressed)."""
        return self.max_map_body_bytes if is_map_body(scope) else self.max_body_bytes


@dataclass
class ArrivedBody:
    """A body read before admission: its bytes, and whether more of it was left unread."""

    body: bytes
    more_body: bool

    def replay(self, receive: Receive) -> Receive:
        """A receive channel that gives the app this body first, then the connection's own.

        The bytes are handed over once (this object lets go of them), so the app's copy is the
        only one; later calls (a disconnect, the rest of a body over the limit) go to
        ``receive``.
        """
        given = False

        async def replayed() -> Message:
            nonlocal given
            if given:
                return await receive()
            given = True
            body, self.body = self.body, b""
            return {"type": "http.request", "body": body, "more_body": self.more_body}

        return replayed


class PendingBodies:
    """The bodies being read before admission, counted in all and per client (event loop only)."""

    def __init__(self, limits: BodyLimits) -> None:
        self.limits = limits
        self._by_client: dict[str, int] = {}
        self._total = 0
        self._maps = 0

    @property
    def pending(self) -> int:
        """Request bodies arriving now."""
        return self._total

    async def read(self, scope: Scope, receive: Receive) -> ArrivedBody | None:
        """The request's body (up to the body limit), or None if the client went away.

        Raises :class:`TooManyRequestsError` or :class:`OverloadedError` before reading when
        a bound is reached, :class:`BodyTimeoutError` when the body is not whole in time.
        """
        limits, is_map = self.limits, is_map_body(scope)
        limit = limits.size_for(scope)
        timeout_s = limits.map_body_read_timeout_s if is_map else limits.body_read_timeout_s
        declared = Headers(scope=scope).get("content-length", "")
        if declared.isdigit() and int(declared) > limit:
            return ArrivedBody(b"", more_body=True)  # the body limit answers 413 at once
        with self._held(client_of(scope), is_map), anyio.move_on_after(timeout_s):
            return await _read_up_to(receive, limit)
        raise BodyTimeoutError(  # the read was cut short by the timeout
            f"the request body did not arrive within {timeout_s:g} s of its headers"
        )

    @contextmanager
    def _held(self, client: str, is_map: bool) -> Iterator[None]:
        """Count one pending body of ``client`` for the block, or refuse beyond a bound."""
        if is_map and self._maps >= self.limits.max_pending_map_bodies:
            raise OverloadedError(f"{self._maps} map bodies are still arriving; retry shortly")
        mine = self._by_client.get(client, 0)
        if mine >= self.limits.max_pending_bodies_per_client:
            raise TooManyRequestsError(
                f"this client has {mine} request bodies still arriving (the limit per client); "
                "send them one after the other"
            )
        if self._total >= self.limits.max_pending_bodies:
            raise OverloadedError(f"{self._total} request bodies are still arriving; retry shortly")
        self._by_client[client] = mine + 1
        self._total += 1
        self._maps += is_map
        try:
            yield
        finally:
            self._maps -= is_map
            self._total -= 1
            left = self._by_client.pop(client) - 1
            if left:
                self._by_client[client] = left


async def _read_up_to(receive: Receive, limit: int) -> ArrivedBody | None:
    """Read the body's messages until it is whole or past ``limit``; None on a disconnect."""
    chunks: list[bytes] = []
    size = 0
    more = True
    while more and size <= limit:
        message = await receive()
        if message["type"] == "http.disconnect":
            return None
        chunk = message.get("body", b"")
        chunks.append(chunk)
        size += len(chunk)
        more = bool(message.get("more_body", False))
    return ArrivedBody(b"".join(chunks), more_body=more)
