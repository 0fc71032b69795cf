"""The request-body errors the service raises as Starlette HTTP exceptions.

::

    StarletteHTTPException
    ├── UnsupportedEncodingError   a Content-Encoding other than gzip (415)
    ├── BadEncodingError           a gzip body that does not inflate (400)
    └── BodyTooLargeError          the request body is over max_body_bytes (413)

They are HTTP exceptions, not :class:`~service.problems.errors.ServiceError`, so that they pass
through FastAPI's body reader; :data:`service.problems.table.KINDS` still gives their codes.
"""

from __future__ import annotations

from starlette.exceptions import HTTPException as StarletteHTTPException

__all__ = ["BadEncodingError", "BodyTooLargeError", "UnsupportedEncodingError"]


class UnsupportedEncodingError(StarletteHTTPException):
    """A request body in a Content-Encoding other than gzip (415)."""

    def __init__(self, encoding: str) -> None:
        super().__init__(
            415,
            f"the body's Content-Encoding {encoding!r} is not supported: send it as it is, or gzip",
        )


class BadEncodingError(StarletteHTTPException):
    """A gzip body that does not inflate (400)."""

    def __init__(self, detail: str) -> None:
        super().__init__(400, detail)


class BodyTooLargeError(StarletteHTTPException):
    """The request body is larger than ``max_body_bytes``.

    An HTTPException so that FastAPI's body reader passes it on instead of turning it into a 400.
    """

    def __init__(self, limit: int) -> None:
        super().__init__(413, f"the request body is larger than the limit of {limit} bytes")
