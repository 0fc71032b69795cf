"""Start and stop: the kernel warm-up and the demo map (retried until they work), the drain.

Readiness is the truth: ``/readyz`` is 200 only when the kernels are warm, the demo map (if
enabled) is registered, the service is not stopping and its planning queue is not full.
The service serves at once; the warm-up runs in the background (:func:`planner.warm_up`: child
processes compile what numba's cache lacks, ``warm_up_processes`` of them), logs a line for
each step and tells ``/readyz`` how far it is; planning requests meanwhile are answered 503
``not_ready`` at once. It is never bounded by a planning deadline (compiling on a cold cache
under load can take a while); a failed warm-up is retried with a growing pause and logged each
time. The stop ends it at once: its child processes are killed, its thread left to end alone.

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

import gc
import logging
import signal
import sys
import threading
import time
from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager
from functools import partial
from types import FrameType
from typing import Any

import anyio
import anyio.to_thread
from fastapi import FastAPI

import planner
from service.app import registry as map_building
from service.app.collector import collector_thresholds
from service.app.runtime import Runtime

__all__ = ["lifespan", "not_ready_reason"]

_log = logging.getLogger("skyroute.service")
_RETRY_PAUSES_S = (0.5, 1.0, 2.0, 5.0, 10.0, 30.0)  # then every 30 s
_DRAIN_CHECK_S = 0.05  # how often the drain looks whether anything is still in flight
_ANSWER_MARGIN_S = 1.0  # after the grace period, for cancelled work to send its answer


def _register_demo_map(runtime: Runtime) -> None:
    """Build the demo district and pin it in the cache."""
    entry = map_building.register_builtin(runtime, map_building.demo_map())
    runtime.cache.put(entry, pinned=True)
    runtime.demo_map_id = entry.map_id


def _log_beside_uvicorn() -> None:
    """Send the service's log lines (the warm-up's) where uvicorn sends its own, at its level.

    uvicorn sets up its own loggers only: without this, INFO lines would go nowhere. Where
    logging is set up (by an application, a test) or uvicorn's is not (the CLI's in-process
    app), nothing changes. The level is the one ``--log-level`` gives: uvicorn sets it on
    ``uvicorn.error``, while its ``uvicorn`` logger stays at INFO whatever was asked.
    """
    ours, server = logging.getLogger("skyroute"), logging.getLogger("uvicorn")
    if ours.hasHandlers() or not server.handlers:
        return
    for handler in server.handlers:
        ours.addHandler(handler)
    ours.setLevel(logging.getLogger("uvicorn.error").getEffectiveLevel())


def _told(runtime: Runtime, step: planner.WarmUpProgress) -> None:
    """Keep the warm-up's progress for ``/readyz`` and log it (the demo map is one more step)."""
    total = step.total + int(runtime.settings.demo_map)
    runtime.warm_up_steps = (step.done, total)
    if step.done == 0:
        _log.info("warming up the planner's kernels: %d steps", total)
        return
    _log.info(
        "warm-up %d/%d: %s in %.1f s (%.1f s of CPU)",
        step.done,
        total,
        step.detail,
        step.step_s,
        step.cpu_s,
    )


def _warm_up_once(runtime: Runtime, deadline: planner.Deadline) -> None:
    started = time.perf_counter()
    processes = runtime.settings.warm_up_processes
    runtime.warm_up(processes=processes, progress=partial(_told, runtime), deadline=deadline)
    if runtime.settings.demo_map and runtime.demo_map_id is None:
        registering = time.perf_counter()
        _register_demo_map(runtime)
        done, total = runtime.warm_up_steps
        runtime.warm_up_steps = (done + 1, total)
        seconds = time.perf_counter() - registering
        _log.info("warm-up %d/%d: registered the demo map in %.1f s", done + 1, total, seconds)
    runtime.warm_up_ms = (time.perf_counter() - started) * 1e3
    gc.collect()
    gc.freeze()  # what start-up built stays: the collector scans only what requests make
    runtime.ready.set()
    _log.info("ready after %.1f s of warm-up", runtime.warm_up_ms / 1e3)


async def warm_up_until_ready(runtime: Runtime) -> None:
    """Warm the kernels and register the demo map until it works, pausing between tries.

    The stop (:attr:`service.app.work.WorkGate.stopped`) or a cancellation ends it at once.
    """
    deadline, attempt = planner.Deadline.never(), 0
    with runtime.work.stopped.cancelling():
        while not runtime.ready.is_set():
            try:
                await anyio.to_thread.run_sync(
                    _warm_up_once, runtime, deadline, abandon_on_cancel=True
                )
            except anyio.get_cancelled_exc_class():
                deadline.cancel()  # kills its child processes; the thread ends at its next check
                raise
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
    warming = runtime.warming()
    if warming is not None:
        return warming
    if runtime.work.full:
        return "every planning thread is busy and the queue is full"
    return None


def _in_flight(runtime: Runtime) -> bool:
    """Whether any request is still to be answered: planning work, a stream, a body arriving."""
    work = runtime.work
    streams = work.streams_open or runtime.subscriptions.open
    return bool(work.in_flight or streams or runtime.bodies.pending)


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
    """Serve at once, warm up (and register the demo map) in the background, drain at the stop."""
    runtime: Runtime = app.state.runtime
    _log_beside_uvicorn()
    restore, let_server_stop = _stop_on_signals(runtime)
    thresholds, switch_s = gc.get_threshold(), sys.getswitchinterval()
    gc.set_threshold(*collector_thresholds(runtime.settings.gc_full_collection_every))
    sys.setswitchinterval(runtime.settings.gil_switch_interval_ms / 1e3)
    runtime.collector.start()
    try:
        async with anyio.create_task_group() as group:
            group.start_soon(warm_up_until_ready, runtime)
            group.start_soon(_drain_at_stop, runtime, let_server_stop)
            yield
            group.cancel_scope.cancel()
    finally:
        # The state store lives as long as the app, not one lifespan: ASGI callers that run a
        # lifespan per request (schemathesis, test clients) must find it open the next time.
        runtime.collector.stop()
        gc.set_threshold(*thresholds)
        sys.setswitchinterval(switch_s)
        restore()
