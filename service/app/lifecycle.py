"""Start and stop: the demo map, the kernel warm-up (retried until it works), graceful shutdown.

Readiness is the truth: ``/readyz`` is 200 only when the kernels are warm, the demo map (if
enabled) is registered, the service is not stopping and its planning queue is not full.
The warm-up is never bounded by a planning deadline (compiling on a cold cache under load can
take a while); a failed warm-up is retried with a growing pause and logged each time.

On SIGTERM or SIGINT (when the app runs in the main thread, as under uvicorn) the service
drains before uvicorn hears of the signal: uvicorn closes its listening socket as soon as it
does, and a new request would find the connection refused. While it drains, the socket still
accepts and every new ``/v1`` request is answered 503 ``shutting_down`` (``/readyz`` too, so a
load balancer turns away); every open stream ends at once with a final ``shutting_down`` event
to resume from; work in flight runs for ``shutdown_grace_s``, then is cancelled and answered 503
``shutting_down`` within a fraction of a second. Once nothing is in flight (or a second after
the grace period) uvicorn's own handler is called: it stops accepting, waits for the open
connections and exits. A second signal goes to uvicorn at once.
"""

from __future__ import annotations

import logging
import signal
import threading
import time
from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager
from types import FrameType
from typing import Any

import anyio
import anyio.to_thread
from fastapi import FastAPI

import planner
from service.app.runtime import Runtime
from service.maps import registry as map_building

__all__ = ["lifespan", "not_ready_reason"]

_log = logging.getLogger("skyroute.service")
_RETRY_PAUSES_S = (0.5, 1.0, 2.0, 5.0, 10.0, 30.0)  # then every 30 s
_DRAIN_CHECK_S = 0.05  # how often the drain looks whether anything is still in flight
_ANSWER_MARGIN_S = 1.0  # after the grace period, for cancelled work to send its answer


def _register_demo_map(runtime: Runtime) -> None:
    """Build the demo district and pin it in the cache."""
    entry, _ = map_building.register_map(runtime, map_building.demo_map(), limited=False)
    runtime.cache.put(entry, pinned=True)
    runtime.demo_map_id = entry.map_id


def _warm_up_once(runtime: Runtime, warm_up: Callable[[], float]) -> None:
    started = time.perf_counter()
    warm_up()
    runtime.warm_up_ms = (time.perf_counter() - started) * 1e3
    runtime.ready.set()
    _log.info("ready after %.0f ms of warm-up", runtime.warm_up_ms)


async def warm_up_until_ready(runtime: Runtime, warm_up: Callable[[], float] | None = None) -> None:
    """Warm the kernels (and register the demo map) until it works, pausing between tries."""
    warm_up = warm_up or planner.warm_up
    attempt = 0
    while not runtime.ready.is_set():
        try:
            if runtime.settings.demo_map and runtime.demo_map_id is None:
                await anyio.to_thread.run_sync(_register_demo_map, runtime)
            await anyio.to_thread.run_sync(_warm_up_once, runtime, warm_up)
        except Exception:  # stay alive and unready, say why, and try again
            runtime.warm_up_failures += 1
            pause = _RETRY_PAUSES_S[min(attempt, len(_RETRY_PAUSES_S) - 1)]
            _log.exception("warm-up failed (attempt %d); retrying in %g s", attempt + 1, pause)
            attempt += 1
            await anyio.sleep(pause)


def not_ready_reason(runtime: Runtime) -> str | None:
    """Why the service should not get traffic now, or None when it is ready."""
    if runtime.work.stopping:
        return "the service is shutting down"
    if not runtime.ready.is_set():
        failures = runtime.warm_up_failures
        tried = f" ({failures} failed attempts so far, retrying)" if failures else ""
        return "the planner's kernels are still warming up" + tried
    if runtime.settings.demo_map and runtime.demo_map_id is None:
        return "the demo map is not registered yet"
    if runtime.work.full:
        return "every planning thread is busy and the queue is full"
    return None


def _in_flight(runtime: Runtime) -> bool:
    """Whether any request is still to be answered: planning work, a stream, a body arriving."""
    work = runtime.work
    return bool(work.in_flight or work.streams_open or runtime.bodies.pending)


async def _drain_at_stop(runtime: Runtime, let_server_stop: Callable[[], None]) -> None:
    """At the stop: wait until nothing is in flight (the grace period at most), then pass on."""
    with runtime.work.stopped.cancelling():
        await anyio.sleep_forever()
    with anyio.move_on_after(runtime.settings.shutdown_grace_s + _ANSWER_MARGIN_S):
        while _in_flight(runtime):
            await anyio.sleep(_DRAIN_CHECK_S)
    _log.info("drained; the server stops accepting connections")
    let_server_stop()


def _stop_on_signals(runtime: Runtime) -> tuple[Callable[[], None], Callable[[], None]]:
    """Take SIGTERM and SIGINT from the server's handlers (main thread only).

    The first signal begins the stop; the server's own handler hears of it when the drain
    ends (the second callable returned); a second signal goes to the server's at once. The
    first callable puts the server's handlers back.
    """
    if threading.current_thread() is not threading.main_thread():
        return (lambda: None), (lambda: None)
    previous: dict[int, Any] = {}
    caught: list[int] = []

    def pass_on(signum: int) -> None:
        earlier = previous.get(signum)
        if callable(earlier):
            earlier(signum, None)

    def handler(signum: int, frame: FrameType | None) -> None:
        if caught:
            pass_on(signum)
            return
        caught.append(signum)
        runtime.work.stop()

    for signum in (signal.SIGTERM, signal.SIGINT):
        previous[signum] = signal.getsignal(signum)
        signal.signal(signum, handler)

    def restore() -> None:
        for signum, earlier in previous.items():
            if signal.getsignal(signum) is handler:
                signal.signal(signum, earlier)

    def let_server_stop() -> None:
        if caught:
            pass_on(caught[0])

    return restore, let_server_stop


@asynccontextmanager
async def lifespan(app: FastAPI) -> AsyncIterator[None]:
    """Register the demo map before serving, warm up in the background, drain at the stop."""
    runtime: Runtime = app.state.runtime
    if runtime.settings.demo_map:  # before serving: 'demo' works from the first request
        try:
            await anyio.to_thread.run_sync(_register_demo_map, runtime)
        except Exception:  # the warm-up loop tries again; /readyz says so meanwhile
            _log.exception("the demo map could not be registered; retrying in the background")
    restore, let_server_stop = _stop_on_signals(runtime)
    try:
        async with anyio.create_task_group() as group:
            group.start_soon(warm_up_until_ready, runtime)
            group.start_soon(_drain_at_stop, runtime, let_server_stop)
            yield
            group.cancel_scope.cancel()
    finally:
        # The state store lives as long as the app, not one lifespan: ASGI callers that run a
        # lifespan per request (schemathesis, test clients) must find it open the next time.
        restore()
