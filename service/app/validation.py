"""Large request bodies parsed and validated on a planning thread, within the request's deadline.

FastAPI parses and validates a body on the event loop; for a body of a few MiB (100 tracks of
1,000 samples, a map of 20,000 polygons) that is seconds during which no other request, not
even ``/livez``, is answered. The planning routes are therefore built with a route class from
:func:`off_loop_validation`: a JSON body of :data:`LARGE_BODY_BYTES` or more is parsed and
validated by the route's own body field on a planning thread
(:meth:`service.app.work.WorkGate.run`), and FastAPI is handed the validated model, which it
accepts as it is. That time counts against the request's deadline (the one the route plans by,
from the moment its body had arrived): a body whose validation ends past the deadline is
answered ``planning_timeout`` then (validation cannot stop half-way; it is bounded by the body
limit, well under a second for 8 MiB here). Failures are the ones FastAPI gives (:func:`json_body`,
``RequestValidationError`` with the same locations), so the answer is the same problem either
way. Smaller bodies, and bodies that are not JSON, take FastAPI's own path.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Coroutine
from typing import Any

from fastapi.exceptions import RequestValidationError
from fastapi.routing import APIRoute
from starlette.requests import Request
from starlette.responses import Response

from service.app.settings import Settings

__all__ = ["LARGE_BODY_BYTES", "json_body", "off_loop_validation"]

# Parsing and validating costs about 0.35 s of CPU per MiB (the tracks body here): below this
# size a body blocks the loop for some 20 ms at most, and the thread hop is not worth it.
LARGE_BODY_BYTES = 64 * 1024

Handler = Callable[[Request], Coroutine[Any, Any, Response]]
Budget = Callable[[Settings], float]


def json_body(text: bytes | str) -> Any:
    """The body's JSON, or the ``RequestValidationError`` FastAPI raises for one that is not.

    >>> json_body(b'{"a": [1, 2]}')
    {'a': [1, 2]}
    >>> try:
    ...     json_body("{not json")
    ... except RequestValidationError as error:
    ...     [(e["type"], e["loc"]) for e in error.errors()]
    [('json_invalid', ('body', 1))]
    """
    try:
        return json.loads(text)
    except json.JSONDecodeError as error:
        invalid = {
            "type": "json_invalid",
            "loc": ("body", error.pos),
            "msg": "JSON decode error",
            "input": {},
            "ctx": {"error": error.msg},
        }
        raise RequestValidationError([invalid], body=error.doc) from None


def _is_json(request: Request) -> bool:
    media = request.headers.get("content-type", "").partition(";")[0].strip().lower()
    kind, _, subtype = media.partition("/")
    return kind == "application" and (subtype == "json" or subtype.endswith("+json"))


class _Validated(Request):
    """The request, its body already read and validated: FastAPI's reads give those."""

    def __init__(self, request: Request, body: bytes, value: Any) -> None:
        super().__init__(request.scope, request.receive)
        self._read, self._value = body, value

    async def body(self) -> bytes:
        """The body's bytes, as read."""
        return self._read

    async def json(self) -> Any:
        """The validated body (FastAPI validates a model instance as itself, at no cost)."""
        return self._value


def off_loop_validation(budget_of: Budget | None = None) -> type[APIRoute]:
    """A route class whose large JSON bodies are validated off the loop by the route's deadline.

    ``budget_of`` gives, from the settings, the budget the route's own deadline has
    (``fleet_deadline_s``, ...; by default ``planning_deadline_s``): the same deadline bounds
    the validation.
    """

    class OffLoopValidation(APIRoute):
        """Validates a large JSON body on a planning thread before FastAPI's handler runs."""

        def get_route_handler(self) -> Handler:
            handler = super().get_route_handler()
            field = self.body_field
            if field is None:
                return handler

            def validate(body: bytes) -> Any:
                data = json_body(body)
                value, errors = field.validate(data, {}, loc=("body",))
                if errors:
                    raise RequestValidationError(errors, body=data)
                return value

            async def validated_first(request: Request) -> Response:
                body = await request.body()
                if len(body) < LARGE_BODY_BYTES or not _is_json(request):
                    return await handler(request)
                runtime = request.app.state.runtime
                budget_s = None if budget_of is None else budget_of(runtime.settings)
                deadline = runtime.work.deadline_for(request, budget_s)
                value = await runtime.work.run(request, deadline, validate, body)
                deadline.check("validating the request body")
                return await handler(_Validated(request, body, value))

            return validated_first

    return OffLoopValidation
