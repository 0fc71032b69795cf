"""GET /livez (the process answers) and GET /readyz (store answers, kernels warm, demo map in)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter
from fastapi.responses import JSONResponse

from service.app.lifecycle import not_ready_reason
from service.app.runtime import Runtime, RuntimeDep
from service.problems.errors import NotReadyError
from service.problems.openapi import problem_responses
from service.problems.table import kind_named
from service.schemas import Health, Readiness, StoreDown, Warming

__all__ = ["document_warming", "router"]

router = APIRouter(tags=["health"])

_BODIES = (StoreDown, Warming)  # the application/json answers of /readyz's 503

_NOT_READY: dict[int | str, dict[str, Any]] = {
    503: {
        "model": Warming | StoreDown,  # for their schemas; the media types: document_warming
        "description": "StoreDown (application/json) while the state store cannot be used, "
        "Warming while the kernels warm up, else " + problem_responses(503)[503]["description"],
    }
}


@router.get("/livez", response_model=Health, summary="Liveness")
async def livez() -> Health:
    """Always 200 while the process serves requests; never waits for planning work."""
    return Health(status="alive")


def _warming(runtime: Runtime, detail: str) -> JSONResponse:
    done, total = runtime.warm_up_steps
    body = Warming(status="warming", done=done, total=total, detail=detail)
    retry_after = str(kind_named("not_ready").retry_after_s)
    return JSONResponse(body.model_dump(), status_code=503, headers={"Retry-After": retry_after})


def _store_down(detail: str) -> JSONResponse:
    body = StoreDown(status="store_unavailable", detail=detail)
    retry_after = str(kind_named("store_unavailable").retry_after_s)
    return JSONResponse(body.model_dump(), status_code=503, headers={"Retry-After": retry_after})


@router.get("/readyz", response_model=Readiness, summary="Readiness", responses=_NOT_READY)
async def readyz(runtime: RuntimeDep) -> Readiness | JSONResponse:
    """200 when the service can take planning work now; 503 saying why not.

    While the state store cannot be used (pinged at most once a second: the SQLite file is
    still the one opened and readable, Redis answers) the 503 is
    ``{"status": "store_unavailable", "detail": ...}`` (application/json), and 200 again once
    it can; while the kernels warm up (retried until they work; the demo map is its last
    step) ``{"status": "warming", "done": k, "total": n, "detail": ...}``; while shutting
    down, or while every planning thread and queue place is taken, a problem (not_ready).
    """
    if not runtime.work.stopping:
        store_problem = await runtime.store_check.problem()
        if store_problem is not None:
            return _store_down(store_problem)
    reason = not_ready_reason(runtime)
    if reason is None:
        return Readiness(status="ready", warm_up_ms=runtime.warm_up_ms)
    if not runtime.work.stopping and runtime.warming() is not None:
        return _warming(runtime, reason)
    raise NotReadyError(reason)


def document_warming(openapi: dict[str, Any]) -> dict[str, Any]:
    """Give ``/readyz``'s 503 its Warming and StoreDown bodies beside the problem.

    Called after ``document_problems``.
    """
    operation = openapi.get("paths", {}).get("/readyz", {}).get("get")
    if operation is not None:
        content = operation["responses"]["503"].setdefault("content", {})
        bodies = [{"$ref": f"#/components/schemas/{model.__name__}"} for model in _BODIES]
        content["application/json"] = {"schema": {"oneOf": bodies}}
    return openapi
