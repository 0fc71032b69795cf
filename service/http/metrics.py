"""Prometheus metrics of one app (its own registry) and the ASGI middleware that counts requests."""

from __future__ import annotations

import time
from collections.abc import Callable

from prometheus_client import CollectorRegistry, Counter, Gauge, Histogram
from starlette.types import ASGIApp, Message, Receive, Scope, Send

__all__ = ["RequestMetricsMiddleware", "ServiceMetrics"]

_LATENCY_BUCKETS = (0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30)


class ServiceMetrics:
    """The metrics one app exports at ``/metrics``; each app has its own registry."""

    def __init__(
        self,
        cache_bytes: Callable[[], float],
        cache_entries: Callable[[], float],
        work_in_flight: Callable[[], float] = lambda: 0.0,
        bodies_pending: Callable[[], float] = lambda: 0.0,
        streams_open: Callable[[], float] = lambda: 0.0,
        subscriptions_open: Callable[[], float] = lambda: 0.0,
    ) -> None:
        self.registry = CollectorRegistry()
        self.requests = Counter(
            "skyroute_http_requests",
            "HTTP requests answered, by route template, method and status.",
            ["method", "route", "status"],
            registry=self.registry,
        )
        self.latency = Histogram(
            "skyroute_http_request_duration_seconds",
            "Time from request to the end of the response, by route template.",
            ["method", "route"],
            buckets=_LATENCY_BUCKETS,
            registry=self.registry,
        )
        self.plan_time = Histogram(
            "skyroute_plan_duration_seconds",
            "The planner's own time per plan (main plans, baselines and batch pairs).",
            ["algorithm"],
            buckets=_LATENCY_BUCKETS,
            registry=self.registry,
        )
        self.plans = Counter(
            "skyroute_plans",
            "Plans run, by algorithm and outcome (a plan status or an error code).",
            ["algorithm", "outcome"],
            registry=self.registry,
        )
        self.cache_lookups = Counter(
            "skyroute_map_cache_lookups",
            "Map cache lookups, by result (hit or miss).",
            ["result"],
            registry=self.registry,
        )
        self.rejections = Counter(
            "skyroute_rejections",
            "Requests answered with a problem, by stable code (batch pairs: see skyroute_plans).",
            ["code"],
            registry=self.registry,
        )
        self.replan_events = Counter(
            "skyroute_replan_events",
            "Events the closed loop produced (streams and WebSocket sessions), by event name.",
            ["event"],
            registry=self.registry,
        )
        self.replan_work = Gauge(
            "skyroute_replan_work_in_progress",
            "Simulation or session steps running on worker threads right now.",
            registry=self.registry,
        )
        self.replan_streams = Counter(
            "skyroute_replan_streams",
            "Replanning streams ended, by outcome (done, error, disconnected, shutting_down).",
            ["outcome"],
            registry=self.registry,
        )
        self.intents = Counter(
            "skyroute_intents",
            "Airspace intents accepted, refused in conflict and released, by tenant (API key "
            "name) and outcome.",
            ["tenant", "outcome"],
            registry=self.registry,
        )
        self.suggestions = Counter(
            "skyroute_intent_suggestions",
            "Refusals of intents by what their suggestion became: carried (in the 409), "
            "handed_out (the 409 gave a suggestion_url), busy (the lane was taken or resting), "
            "none (nothing to plan, or planned in vain); and, of those handed out, "
            "planned_later, failed_later or lost (not kept: the store failed).",
            ["outcome"],
            registry=self.registry,
        )
        self.unreadable_intents = Counter(
            "skyroute_unreadable_intents",
            "Stored airspace intents skipped because they could not be read (each read counts).",
            registry=self.registry,
        )
        gauge_bytes = Gauge(
            "skyroute_map_cache_bytes",
            "Estimated bytes held by the map cache.",
            registry=self.registry,
        )
        gauge_bytes.set_function(cache_bytes)
        gauge_entries = Gauge(
            "skyroute_map_cache_entries", "Maps held by the map cache.", registry=self.registry
        )
        gauge_entries.set_function(cache_entries)
        gauge_work = Gauge(
            "skyroute_planning_in_flight",
            "Requests with planning work admitted and not yet answered (running or queued); "
            'refusals beyond the queue are skyroute_rejections{code="overloaded"}.',
            registry=self.registry,
        )
        gauge_work.set_function(work_in_flight)
        gauge_bodies = Gauge(
            "skyroute_request_bodies_pending",
            "Planning requests whose bodies are still arriving (they hold no planning place).",
            registry=self.registry,
        )
        gauge_bodies.set_function(bodies_pending)
        gauge_streams = Gauge(
            "skyroute_replan_streams_open",
            "Replanning streams open (each holds a planning place only for its first plan).",
            registry=self.registry,
        )
        gauge_streams.set_function(streams_open)
        gauge_subscriptions = Gauge(
            "skyroute_subscriptions_open",
            "Airspace subscription streams open (they hold no planning place).",
            registry=self.registry,
        )
        gauge_subscriptions.set_function(subscriptions_open)


class RequestMetricsMiddleware:
    """Counts every HTTP request and its latency, labelled by the matched route template."""

    def __init__(self, app: ASGIApp, metrics: ServiceMetrics) -> None:
        self.app = app
        self.metrics = metrics

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Pass the request on and record its status and latency."""
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        started = time.perf_counter()
        status = 500

        async def record_status(message: Message) -> None:
            nonlocal status
            if message["type"] == "http.response.start":
                status = int(message["status"])
            await send(message)

        try:
            await self.app(scope, receive, record_status)
        finally:
            route = getattr(scope.get("route"), "path", "unmatched")
            method = scope.get("method", "GET")
            self.metrics.requests.labels(method=method, route=route, status=str(status)).inc()
            self.metrics.latency.labels(method=method, route=route).observe(
                time.perf_counter() - started
            )
