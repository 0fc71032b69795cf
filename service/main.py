"""Wires the FastAPI app: settings, runtime, routers, middleware, error handlers, lifespan.

Run it with ``uvicorn --factory service.main:create_app`` (or ``skyroute serve``).
"""

from __future__ import annotations

import logging
import time
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Any

import anyio
import anyio.to_thread
from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi

import planner
from service import maps as map_building
from service.handlers import install_error_handlers
from service.metrics import RequestMetricsMiddleware
from service.middleware import BodyLimitMiddleware
from service.problems import document_problems
from service.routes import airspace, batch, fleet, health, maps, metrics, plan
from service.runtime import Runtime
from service.settings import Settings

__all__ = ["create_app"]

_log = logging.getLogger("skyroute.service")

_DESCRIPTION = """\
Safe, short, time-stamped UAV paths over city maps: A* on a potential-field cost with APF local
detours (`astar_apf`), beside the `astar` and `apf` baselines.

Maps are local (metres, x east, y north) or GeoJSON FeatureCollections (WGS84 lon/lat); answers
come back in the frame of the request. Errors are `application/problem+json` (RFC 9457) with a
stable `code`. The built-in demo district is registered as map id `demo`.
"""


def _register_demo_map(runtime: Runtime) -> None:
    """Build the demo district (no kernels involved: tens of milliseconds) and pin it."""
    entry, _ = map_building.register_map(runtime, map_building.demo_map(), limited=False)
    runtime.cache.put(entry, pinned=True)
    runtime.demo_map_id = entry.map_id


def _warm_up(runtime: Runtime) -> None:
    """Compile (or load from the cache) every planner kernel; then ready."""
    started = time.perf_counter()
    planner.warm_up()
    runtime.warm_up_ms = (time.perf_counter() - started) * 1e3
    runtime.ready.set()
    _log.info("ready after %.0f ms of warm-up", runtime.warm_up_ms)


async def _warm_up_in_background(runtime: Runtime) -> None:
    try:
        await anyio.to_thread.run_sync(_warm_up, runtime)
    except Exception:  # stay alive and unready (/readyz keeps answering 503); say why
        _log.exception("warm-up failed; the service stays unready")


@asynccontextmanager
async def _lifespan(app: FastAPI) -> AsyncIterator[None]:
    runtime: Runtime = app.state.runtime
    if runtime.settings.demo_map:  # before serving: 'demo' works from the first request
        await anyio.to_thread.run_sync(_register_demo_map, runtime)
    async with anyio.create_task_group() as group:
        group.start_soon(_warm_up_in_background, runtime)
        yield
        group.cancel_scope.cancel()


def create_app(settings: Settings | None = None) -> FastAPI:
    """A new app with its own settings, cache, metrics and worker limiter."""
    settings = settings or Settings()
    runtime = Runtime(settings)
    app = FastAPI(
        title="skyroute",
        version="1.0.0",
        summary="Path planning for UAVs over cities.",
        description=_DESCRIPTION,
        lifespan=_lifespan,
    )
    app.state.runtime = runtime
    install_error_handlers(app)
    for module in (plan, batch, fleet, maps, airspace, health, metrics):
        app.include_router(module.router)
    app.add_middleware(BodyLimitMiddleware, max_bytes=settings.max_body_bytes)
    app.add_middleware(RequestMetricsMiddleware, metrics=runtime.metrics)

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            schema = get_openapi(
                title=app.title,
                version=app.version,
                summary=app.summary,
                description=app.description,
                routes=app.routes,
            )
            app.openapi_schema = document_problems(schema)
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]
    return app


def __getattr__(name: str) -> FastAPI:
    """``service.main:app`` for ``uvicorn service.main:app``: a new app, made on first access.

    Made on demand rather than at import, so that importing this module creates no state.
    """
    if name == "app":
        return create_app()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
