"""GET /livez (the process answers) and GET /readyz (kernels warm, demo map registered)."""

from __future__ import annotations

from fastapi import APIRouter

from service.app.lifecycle import not_ready_reason
from service.app.runtime import RuntimeDep
from service.problems.errors import NotReadyError
from service.problems.openapi import problem_responses
from service.schemas import Health, Readiness

__all__ = ["router"]

router = APIRouter(tags=["health"])


@router.get("/livez", response_model=Health, summary="Liveness")
async def livez() -> Health:
    """Always 200 while the process serves requests; never waits for planning work."""
    return Health(status="alive")


@router.get(
    "/readyz",
    response_model=Readiness,
    summary="Readiness",
    responses=problem_responses(503),
)
async def readyz(runtime: RuntimeDep) -> Readiness:
    """200 when the service can take planning work now; 503 (not_ready) saying why not.

    Not ready while the kernels warm up (retried until they work), before the demo map is
    registered, while shutting down, and while every planning thread and queue place is taken.
    """
    reason = not_ready_reason(runtime)
    if reason is not None:
        raise NotReadyError(reason)
    return Readiness(status="ready", warm_up_ms=runtime.warm_up_ms)
