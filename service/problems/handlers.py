"""Exception handlers: every error of the app answered as problem+json, from the one table.

Codes, statuses and titles come from :data:`service.problems.table.KINDS`. A 500 never shows an
exception's text: its detail is fixed and the exception is logged.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException

from planner import PlanningError
from service.problems.bodies import internal_problem, problem_for
from service.problems.errors import ServiceError
from service.problems.table import (
    PROBLEM_MEDIA_TYPE,
    TYPE_PREFIX,
    kind_for,
    kind_for_status,
    kind_named,
)
from service.schemas.problems import FieldError, Problem

__all__ = [
    "field_path",
    "install_error_handlers",
    "problem_headers",
    "problem_response",
    "validation_problem",
]

_log = logging.getLogger("skyroute.service")


def problem_headers(problem: Problem) -> dict[str, str]:
    """The headers a problem's code asks for: ``WWW-Authenticate`` on 401, ``Retry-After``."""
    headers = {"WWW-Authenticate": 'Bearer realm="skyroute"'} if problem.status == 401 else {}
    try:
        retry_after = kind_named(problem.code).retry_after_s
    except KeyError:
        retry_after = None
    if retry_after is not None:
        headers["Retry-After"] = str(retry_after)
    return headers


def problem_response(
    problem: Problem, request: Request | None = None, headers: Mapping[str, str] | None = None
) -> JSONResponse:
    """The problem as an ``application/problem+json`` response; counted as a rejection."""
    if request is not None:
        runtime = getattr(request.app.state, "runtime", None)
        if runtime is not None:
            runtime.metrics.rejections.labels(code=problem.code).inc()
    body = problem.model_dump(mode="json", exclude_none=True)
    if problem.suggestion_reason is not None:  # a refusal without a way out says so: null
        body["suggestion"] = None
    return JSONResponse(
        body,
        status_code=problem.status,
        media_type=PROBLEM_MEDIA_TYPE,
        headers={**problem_headers(problem), **(headers or {})},
    )


_UNION_TAGS = {
    "body": {"local", "geojson"},
    "map": {"local", "geojson"},
    "geometry": {"Polygon", "MultiPolygon", "Point", "MultiPoint", "LineString"}
    | {"MultiLineString", "GeometryCollection"},
}


def field_path(loc: tuple[int | str, ...]) -> str:
    """A pydantic error location as a readable path, without union tags.

    >>> field_path(("body", "map", "local", "obstacles", 3, "polygon", 0))
    'map.obstacles[3].polygon[0]'
    >>> field_path(("body", "geojson", "features", 0, "geometry", "Polygon", "coordinates"))
    'features[0].geometry.coordinates'
    >>> field_path(("body",))
    'body'
    """
    parts: list[str] = []
    previous: int | str | None = loc[0] if loc else None
    for item in loc[1:] if loc and loc[0] == "body" else loc:
        if isinstance(item, int):
            parts.append(f"[{item}]")
        elif item in _UNION_TAGS.get(str(previous), ()) or "[" in item:
            continue
        else:
            parts.append(f".{item}" if parts else item)
        previous = item
    return "".join(parts) or "body"


def _simple(code: str, detail: str, instance: str | None, **extra: Any) -> Problem:
    kind = kind_named(code)
    return Problem(
        type=TYPE_PREFIX + code,
        title=kind.title,
        status=kind.status,
        detail=detail,
        code=code,
        instance=instance,
        **extra,
    )


def _is_empty_body(failures: list[Any]) -> bool:
    return any(
        f.get("type") == "missing" and tuple(f.get("loc", ())) == ("body",) for f in failures
    )


def validation_problem(error: RequestValidationError, instance: str | None) -> Problem:
    """A 422 problem listing every validation failure.

    Malformed JSON and an empty body are a 400, and a body not sent as JSON a 415.
    """
    failures = list(error.errors())
    for failure in failures:
        if failure.get("type") == "json_invalid":
            position = failure.get("loc", ("body", "?"))[-1]
            reason = (failure.get("ctx") or {}).get("error", "invalid JSON")
            detail = f"the body is not valid JSON: {reason} at position {position}"
            return _simple("malformed_json", detail, instance)
    if _is_empty_body(failures):
        return _simple("malformed_json", "the body is empty: send a JSON object", instance)
    if isinstance(error.body, bytes | bytearray):
        detail = "send the body as JSON with the header Content-Type: application/json"
        return _simple("unsupported_media_type", detail, instance)
    fields = [
        FieldError(
            field=field_path(tuple(f.get("loc", ()))),
            message=str(f.get("msg", "invalid")),
            type=str(f.get("type", "value_error")),
        )
        for f in failures
    ] or [FieldError(field="body", message="invalid request", type="value_error")]
    first = fields[0]
    code = "non_finite_number" if first.type == "finite_number" else "validation_error"
    more = f" (and {len(fields) - 1} more)" if len(fields) > 1 else ""
    detail = f"{first.field}: {first.message}{more}"
    return _simple(code, detail, instance, field=first.field, errors=fields[:50])


def _http_problem(error: StarletteHTTPException, instance: str) -> Problem:
    kind = kind_for(error) if isinstance(error, Exception) else None
    if kind is None or kind.code == "internal_error":
        kind = kind_for_status(error.status_code)
    detail = error.detail if isinstance(error.detail, str) else kind.title
    if kind.code == "malformed_json":
        detail = "the request body could not be parsed as JSON"
    return Problem(
        type=TYPE_PREFIX + kind.code,
        title=kind.title,
        status=error.status_code,
        detail=detail,
        code=kind.code,
        instance=instance,
    )


def install_error_handlers(app: FastAPI) -> None:
    """Answer every error of ``app`` as problem+json."""

    async def on_known(request: Request, error: Exception) -> JSONResponse:
        return problem_response(problem_for(error, instance=request.url.path), request)

    async def on_validation(request: Request, error: Exception) -> JSONResponse:
        if not isinstance(error, RequestValidationError):
            return await on_unexpected(request, error)
        return problem_response(validation_problem(error, request.url.path), request)

    async def on_http(request: Request, error: Exception) -> JSONResponse:
        if not isinstance(error, StarletteHTTPException):
            return await on_unexpected(request, error)
        problem = _http_problem(error, request.url.path)
        return problem_response(problem, request, error.headers)

    async def on_unexpected(request: Request, error: Exception) -> JSONResponse:
        _log.error("unhandled error on %s", request.url.path, exc_info=error)
        return problem_response(internal_problem(request.url.path), request)

    handlers: dict[type[Exception], Callable[[Request, Exception], Any]] = {
        PlanningError: on_known,
        ServiceError: on_known,
        RequestValidationError: on_validation,
        StarletteHTTPException: on_http,
        Exception: on_unexpected,
    }
    for cls, handler in handlers.items():
        app.add_exception_handler(cls, handler)
