"""Wires the FastAPI app: settings, runtime, routers, middleware, error handlers, lifespan.

Run it with ``uvicorn --factory service.main:create_app`` (or ``skyroute serve``).
"""

from __future__ import annotations

from typing import Any

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi

from service.app.clock import Clock
from service.app.guard import GuardMiddleware
from service.app.lifecycle import lifespan
from service.app.runtime import Runtime, WarmUp
from service.app.settings import Settings
from service.http.log_redaction import install_redaction
from service.http.metrics import RequestMetricsMiddleware
from service.http.middleware import BodyLimitMiddleware
from service.http.public_url import PublicUrlMiddleware
from service.problems.handlers import install_error_handlers
from service.problems.openapi import document_problems
from service.routes import (
    airspace,
    batch,
    docs,
    fleet,
    health,
    maps,
    metrics,
    plan,
    replan,
    replan_ws,
    subscriptions,
    viewer,
)

__all__ = ["create_app"]


_DESCRIPTION = """\
Safe, short, time-stamped UAV paths over city maps: A* on a potential-field cost with APF local
detours (`astar_apf`), beside the `astar` and `apf` baselines.

Maps are local (metres, x east, y north) or GeoJSON FeatureCollections (WGS84 lon/lat); answers
come back in the frame of the request. Errors are `application/problem+json` (RFC 9457) with a
stable `code`. The built-in demo district is registered as map id `demo`.
"""


def create_app(
    settings: Settings | None = None,
    *,
    warm_up: WarmUp | None = None,
    clock: Clock | None = None,
) -> FastAPI:
    """A new app with its own settings, cache, metrics and worker limiter.

    ``warm_up`` stands in for :func:`planner.warm_up` and ``clock`` for the system's clocks
    (tests give ones they control).
    """
    settings = settings or Settings()
    install_redaction()  # uvicorn's logs never show an API key (a query's api_key, a header)
    runtime = Runtime(settings, warm_up, clock)
    app = FastAPI(
        title="skyroute",
        version="1.0.0",
        summary="Path planning for UAVs over cities.",
        description=_DESCRIPTION,
        lifespan=lifespan,
        docs_url=None,  # /docs and /redoc come from service.routes.docs, with local assets
        redoc_url=None,
    )
    app.state.runtime = runtime
    install_error_handlers(app)
    for module in (
        plan,
        batch,
        fleet,
        maps,
        airspace,
        subscriptions,
        health,
        metrics,
        replan,
        replan_ws,
    ):
        app.include_router(module.router)
    viewer.mount_viewer(app)
    docs.mount_docs(app)
    # The last added runs first: metrics, guard (key, body, admission), body limit, base URL.
    app.add_middleware(PublicUrlMiddleware, public_url=runtime.settings.public_url)
    app.add_middleware(BodyLimitMiddleware, limits=runtime.bodies.limits)
    app.add_middleware(GuardMiddleware, runtime=runtime)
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
            documented = replan.document_stream_events(document_problems(schema))
            documented = subscriptions.document_subscription_events(documented)
            app.openapi_schema = health.document_warming(documented)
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
