"""The per-app runtime and the ``Annotated`` dependencies that routes take.

A :class:`Runtime` holds the settings, the map cache, the state store (and its check for
``/readyz``), the metrics, the planning work's gate, the lane refusals' suggestions are planned
in, the airspace subscriptions' slots, the bodies still arriving, the worker-thread limiter,
the kernels' warm-up and the readiness flag of one app.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Annotated, Protocol, TypeVar

import anyio
import anyio.to_thread
from fastapi import Depends, Request, Security
from fastapi.security import APIKeyHeader, HTTPAuthorizationCredentials, HTTPBearer

import planner
from service.app.api_keys import tenant_of
from service.app.clock import Clock
from service.app.collector import CollectorPauses
from service.app.map_uses import MapUses
from service.app.settings import Settings
from service.app.store_check import StoreCheck
from service.app.subscription_slots import SubscriptionSlots
from service.app.suggestion_lane import CheckArrivals, SuggestionLane
from service.app.work import WorkGate
from service.http.bodies import BodyLimits, PendingBodies
from service.http.metrics import ServiceMetrics
from service.maps.cache import MapCache, MapEntry
from service.problems.errors import NotReadyError, UnknownMapError
from service.schemas import DEMO_MAP_ID
from service.store import StateStore, open_store

__all__ = [
    "ApiKey",
    "Runtime",
    "RuntimeDep",
    "Tenant",
    "WarmUp",
    "check_api_key",
    "get_runtime",
    "require_api_key",
]

T = TypeVar("T")


class WarmUp(Protocol):
    """What compiles the kernels at start: :func:`planner.warm_up`, or a test's stand-in."""

    def __call__(
        self,
        *,
        processes: int,
        progress: Callable[[planner.WarmUpProgress], None],
        deadline: planner.Deadline,
    ) -> float:
        """Compile (or load) every kernel, telling ``progress`` of each step; returns ms."""
        ...


def _body_limits(settings: Settings) -> BodyLimits:
    """The settings' bounds on the bodies read before admission."""
    return BodyLimits(
        max_body_bytes=settings.max_body_bytes,
        max_map_body_bytes=settings.max_map_body_bytes,
        map_body_read_timeout_s=settings.map_body_read_timeout_s,
        max_pending_map_bodies=settings.max_pending_map_bodies,
        body_read_timeout_s=settings.body_read_timeout_s,
        max_pending_bodies=settings.max_pending_bodies,
        max_pending_bodies_per_client=settings.max_pending_bodies_per_client,
    )


class Runtime:
    """Everything one app holds; built by ``create_app``, never shared between apps.

    ``warm_up`` compiles the kernels at start (:func:`planner.warm_up` unless a test gives its
    own); ``warm_up_steps`` is how far it is: (done, total). ``clock`` is where the airspace,
    the stream pacing and map use read the time (the system's unless a test gives its own).
    """

    def __init__(
        self, settings: Settings, warm_up: WarmUp | None = None, clock: Clock | None = None
    ) -> None:
        self.settings = settings
        self.clock = clock or Clock()
        self.cache = MapCache(settings.cache_bytes)
        self.windows = planner.SubmapCache(settings.city_window_bytes)  # of every city map
        redis_url = settings.redis_url.get_secret_value() if settings.redis_url else None
        self.store: StateStore = open_store(settings.state_dir, redis_url)
        self.store_check = StoreCheck(self.store)
        self.map_uses = MapUses()
        self.work = WorkGate(settings)
        self.suggestion_lane = SuggestionLane(settings.intent_suggestion_share)
        self.check_arrivals = CheckArrivals()
        self.subscriptions = SubscriptionSlots(settings.max_subscriptions, self.work.stopped)
        self.bodies = PendingBodies(_body_limits(settings))
        self.metrics = ServiceMetrics(
            cache_bytes=lambda: self.cache.current_bytes,
            cache_entries=lambda: len(self.cache),
            work_in_flight=lambda: self.work.in_flight,
            bodies_pending=lambda: self.bodies.pending,
            streams_open=lambda: self.work.streams_open,
            subscriptions_open=lambda: self.subscriptions.open,
        )
        self.collector = CollectorPauses()  # timing from the lifespan's start
        self.metrics.registry.register(self.collector)
        self.limiter = anyio.CapacityLimiter(settings.planning_threads)
        self.ready = threading.Event()
        self.warm_up: WarmUp = warm_up or planner.warm_up
        self.warm_up_steps = (0, 0)
        self.warm_up_ms = 0.0
        self.warm_up_failures = 0
        self.demo_map_id: str | None = None

    def warming(self) -> str | None:
        """Why planning waits for the warm-up, or None once the warm-up is done."""
        if self.ready.is_set():
            return None
        done, total = self.warm_up_steps
        failures = self.warm_up_failures
        tried = f"; {failures} failed attempts so far, retrying" if failures else ""
        return f"the planner's kernels are still warming up ({done} of {total} steps done{tried})"

    async def run(self, work: Callable[..., T], *args: object) -> T:
        """Run short CPU-bound work (rendering an answer) on a worker thread.

        Planning and map building go through :attr:`work` instead: admission, deadline,
        cancellation.
        """
        return await anyio.to_thread.run_sync(work, *args, limiter=self.limiter)

    def lookup(self, map_id: str, field: str = "map_id") -> MapEntry:
        """The registered map, or the error that says why there is none."""
        resolved = map_id
        if map_id == DEMO_MAP_ID:
            if not self.settings.demo_map:
                raise UnknownMapError(map_id, field=field)
            if self.demo_map_id is None:
                raise NotReadyError("the demo map is still being built", field=field)
            resolved = self.demo_map_id
        entry = self.cache.get(resolved)
        self.metrics.cache_lookups.labels(result="miss" if entry is None else "hit").inc()
        if entry is None:
            raise UnknownMapError(map_id, field=field)
        return entry


async def get_runtime(request: Request) -> Runtime:
    """The runtime of the app serving this request (async: no thread hop for a lookup)."""
    runtime: Runtime = request.app.state.runtime
    return runtime


RuntimeDep = Annotated[Runtime, Depends(get_runtime)]

_api_key_header = APIKeyHeader(
    name="X-API-Key", auto_error=False, description="An API key (when the service has any)."
)
_bearer = HTTPBearer(auto_error=False, description="An API key as a bearer token.")


def check_api_key(settings: Settings, given: str | None) -> str:
    """The tenant of ``given``; raise :class:`UnauthorizedError` unless it is a configured key.

    With authentication off every request is the tenant ``anonymous``. Compared in constant
    time against every key (:func:`service.app.api_keys.tenant_of`). The ASGI guard calls it
    before the body is read; the route dependency below documents the schemes in OpenAPI,
    checks again and gives the route its tenant.
    """
    return tenant_of(settings.api_keys, given)


async def require_api_key(
    runtime: RuntimeDep,
    api_key: Annotated[str | None, Security(_api_key_header)],
    bearer: Annotated[HTTPAuthorizationCredentials | None, Security(_bearer)],
) -> str:
    """The request's tenant: pass when authentication is off or the key matches one key.

    Async, like :func:`get_runtime`: a sync dependency would cost a thread-pool hop per request.
    """
    given = api_key if api_key is not None else (bearer.credentials if bearer else None)
    return check_api_key(runtime.settings, given)


ApiKey = Depends(require_api_key)
Tenant = Annotated[str, ApiKey]
"""The tenant (API key name, or ``anonymous``) of the request, as a route parameter."""
