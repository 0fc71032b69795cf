"""ASGI middleware: the request-body size limit and gzip bodies, answered before any parsing.

A body may come ``Content-Encoding: gzip`` (a city's JSON shrinks about tenfold); it is
inflated here, chunk by chunk as it arrives, and the limit holds for the inflated bytes as
well (a small body that inflates past it is a 413 as soon as it does, so a compression bomb
costs the limit at most). Any other encoding is a 415.
"""

from __future__ import annotations

import zlib

from starlette.datastructures import Headers
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from service.http.bodies import BodyLimits
from service.problems.http_errors import (
    BadEncodingError,
    BodyTooLargeError,
    UnsupportedEncodingError,
)

__all__ = ["BodyLimitMiddleware"]

_GZIP_WINDOW = 16 + zlib.MAX_WBITS  # a gzip header and trailer round the deflate stream
_IDENTITY = ("", "identity")


class BodyLimitMiddleware:
    """Reject bodies over their route's limit with 413 before the route parses them.

    At once when Content-Length says so, or as soon as the streamed (or inflated) body passes
    the limit: ``max_map_body_bytes`` for POST /v1/maps, ``max_body_bytes`` for the rest. The
    app's error handlers render the 413 (and 415, 400) as problem+json.
    """

    def __init__(self, app: ASGIApp, limits: BodyLimits) -> None:
        self.app = app
        self.limits = limits

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Pass the request on with a receive channel that inflates and enforces the limit."""
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = Headers(scope=scope)
        max_bytes = self.limits.size_for(scope)
        declared = headers.get("content-length", "")
        too_large = declared.isdigit() and int(declared) > max_bytes
        encoding = headers.get("content-encoding", "").strip().lower()
        inflate = zlib.decompressobj(_GZIP_WINDOW) if encoding == "gzip" else None
        received = 0

        async def limited_receive() -> Message:  # raises inside the route: its handlers answer
            nonlocal received
            if encoding not in (*_IDENTITY, "gzip"):
                raise UnsupportedEncodingError(encoding)
            if too_large:
                raise BodyTooLargeError(max_bytes)
            message = await receive()
            if message["type"] != "http.request":
                return message
            body = message.get("body", b"")
            if inflate is not None:
                body = _inflated(inflate, body, max_bytes - received, message)
            received += len(body)
            if received > max_bytes:
                raise BodyTooLargeError(max_bytes)
            return {**message, "body": body}

        await self.app(scope, limited_receive, send)


def _inflated(inflate: zlib._Decompress, chunk: bytes, room: int, message: Message) -> bytes:
    """The inflated bytes of ``chunk``, at most ``room`` + 1 (past that the limit answers)."""
    try:
        out = inflate.decompress(chunk, max(room, 0) + 1)
        if not message.get("more_body", False) and len(out) <= room:
            out += inflate.flush()
            if not inflate.eof:
                raise BadEncodingError("the gzip body ends before its stream does")
    except zlib.error as error:
        raise BadEncodingError(f"the body is not valid gzip: {error}") from None
    return out
