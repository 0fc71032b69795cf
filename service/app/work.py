"""Bounded planning work: a bounded queue, one deadline per request, cancellation on disconnect.

Every request that plans or builds a map goes through one :class:`WorkGate`:

* **admission**: at most ``planning_threads + planning_queue`` such requests are in flight
  (running or waiting for a thread); beyond that :class:`~service.problems.errors.OverloadedError`
  at once (503 with ``Retry-After``), and :class:`~service.problems.errors.ShuttingDownError` once
  the service is stopping. The ASGI guard refuses at the headers when the queue is full, admits a
  request once its body has arrived and holds its :class:`Place` until the answer is sent;
  routes take their deadline from that place (:meth:`WorkGate.deadline_for`); a request that
  waits for a thread until its deadline is refused the same way (503 ``overloaded``), never
  answered as a planning timeout;
* **streams**: a replanning stream is admitted like a plan (and counts against ``max_streams``
  as well) and holds a planning place while it makes its first plan; then
  :meth:`WorkGate.streaming` gives that place back and the stream keeps only its stream place.
  Each later step takes a planning thread for as long as it runs (:meth:`WorkGate.run_step`),
  the steps of all streams at most ``stream_thread_share`` of the threads at once; pacing and
  waiting for the client hold nothing;
* **fleets**: a fleet plan holds one thread for long (every mission); all fleets together run
  on at most ``fleet_thread_share`` of the threads (:meth:`WorkGate.run_fleet`), so that plans
  still find one;
* **one deadline** per request from its admission, once its body has arrived, so time spent
  validating the body (:mod:`service.app.validation`) and waiting for a thread counts; it is
  passed to every map build and planning pass of the request, a batch included;
* **cancellation**: while a worker thread runs, the client's connection is watched and the
  deadline cancelled when it goes away; a shutdown raises :attr:`WorkGate.stopped` (streams end
  at it) and cancels what is still running after the grace period (:meth:`WorkGate.stop`).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, TypeVar

import anyio
import anyio.to_thread
from starlette.requests import Request

from planner import Deadline, PlanningCancelledError
from service.app.places import Place, acquire, share_of
from service.app.settings import Settings
from service.app.stopping import StopSignal
from service.problems.errors import OverloadedError, ServiceError, ShuttingDownError

__all__ = ["PLACE_KEY", "Place", "WorkGate"]

T = TypeVar("T")
_WATCH_EVERY_S = 0.05  # how often a running request's connection is checked (first after that)
PLACE_KEY = "work_place"  # where the guard leaves the admitted place in the request's state


class WorkGate:
    """Admission, thread slots, deadlines and cancellation of one app's planning work."""

    def __init__(self, settings: Settings) -> None:
        self.settings = settings
        self.capacity = settings.planning_threads + settings.planning_queue
        self._threads = anyio.CapacityLimiter(settings.planning_threads)
        self._runner = anyio.CapacityLimiter(settings.planning_threads)
        self._stream_steps = share_of(settings.planning_threads, settings.stream_thread_share)
        self._fleets = share_of(settings.planning_threads, settings.fleet_thread_share)
        self._lock = threading.Lock()
        self._active: set[Place] = set()
        self._streams: set[Place] = set()
        self._stopping = False
        self._stop_timer: threading.Timer | None = None
        self.stopped = StopSignal()

    @property
    def in_flight(self) -> int:
        """Requests holding a planning place (running or waiting for a thread)."""
        with self._lock:
            return len(self._active)

    @property
    def streams_open(self) -> int:
        """Replanning streams admitted and not yet ended (making their first plan included)."""
        with self._lock:
            return len(self._streams)

    @property
    def stopping(self) -> bool:
        """Whether the service has begun to shut down."""
        return self._stopping

    @property
    def full(self) -> bool:
        """Whether a new request would be refused as overloaded."""
        return self.in_flight >= self.capacity

    def refusal(self, *, stream: bool = False) -> ServiceError | None:
        """Why a new request (a stream, if told) would be refused now, or None."""
        with self._lock:
            return self._refusal(stream)

    def _refusal(self, stream: bool) -> ServiceError | None:
        if self._stopping:
            return ShuttingDownError("the service is shutting down; retry on another replica")
        if len(self._active) >= self.capacity:
            return OverloadedError(
                f"all {self.settings.planning_threads} planning threads are busy and "
                f"{self.settings.planning_queue} requests are waiting; retry shortly"
            )
        if stream and len(self._streams) >= self.settings.max_streams:
            return OverloadedError(
                f"{self.settings.max_streams} replanning streams are open; retry shortly"
            )
        return None

    def admit(self, admitted_at: float | None = None, *, stream: bool = False) -> Place:
        """A place in the queue for work admitted then (default now), or refuse at once."""
        with self._lock:
            refusal = self._refusal(stream)
            if refusal is not None:
                raise refusal
            place = Place(time.monotonic() if admitted_at is None else admitted_at)
            self._active.add(place)
            if stream:
                self._streams.add(place)
            return place

    def streaming(self, place: Place) -> None:
        """A stream has made its first plan: its planning place is given back, its stream's kept."""
        with self._lock:
            if place in self._streams:
                self._active.discard(place)

    def release(self, place: Place) -> None:
        """Give the place back (the request is answered)."""
        with self._lock:
            self._active.discard(place)
            self._streams.discard(place)

    @contextmanager
    def admitted(self, admitted_at: float | None = None) -> Iterator[Place]:
        """:meth:`admit` for the block, :meth:`release` after it."""
        place = self.admit(admitted_at)
        try:
            yield place
        finally:
            self.release(place)

    @staticmethod
    def place_of(request: Request) -> Place:
        """The place the guard (``service.app.guard.GuardMiddleware``) admitted the request to."""
        place = request.scope.get("state", {}).get(PLACE_KEY)
        if not isinstance(place, Place):
            raise RuntimeError(f"{request.url.path} is planning work the guard did not admit")
        return place

    def deadline_for(self, request: Request, budget_s: float | None = None) -> Deadline:
        """The admitted request's deadline, ``budget_s`` after its admission.

        ``budget_s`` defaults to ``planning_deadline_s``; the deadline is cancelled with the
        request's place.
        """
        budget = self.settings.planning_deadline_s if budget_s is None else budget_s
        return self.place_of(request).deadline(budget)

    async def run(
        self, request: Request | None, deadline: Deadline, work: Callable[..., T], *args: Any
    ) -> T:
        """Run ``work(*args)`` on a planning thread for an admitted request.

        Waiting for the thread counts against ``deadline`` (no thread by then:
        :class:`OverloadedError`); the client's going away cancels it. A cancellation by
        :meth:`stop` is answered as :class:`ShuttingDownError`.
        """
        await acquire(self._threads, deadline, "waiting for a thread")
        try:
            return await self._watched(request, deadline, work, args)
        except PlanningCancelledError:
            if self._stopping:
                raise ShuttingDownError(
                    "the service shut down before this work finished "
                    f"(grace period {self.settings.shutdown_grace_s:g} s); retry on another replica"
                ) from None
            raise
        finally:
            self._threads.release()

    async def run_fleet(
        self, request: Request | None, deadline: Deadline, work: Callable[..., T], *args: Any
    ) -> T:
        """:meth:`run` for a fleet: all fleets together use at most their share of the threads.

        Waiting for the fleets' share counts against ``deadline`` like waiting for a thread.
        """
        await acquire(self._fleets, deadline, "waiting for the fleets' threads")
        try:
            return await self.run(request, deadline, work, *args)
        finally:
            self._fleets.release()

    async def run_step(self, deadline: Deadline, work: Callable[..., T], *args: Any) -> T:
        """Run one step of a stream (its next event) on a planning thread.

        The step shares the planning threads with every other request, and the steps of all
        streams together use at most their share of them. Cancelled while it runs (the client
        went away, the service stops), the thread is abandoned and ``deadline`` cancelled, so
        the step stops at its next check; until then it still holds its thread's runner slot.
        """
        await acquire(self._stream_steps, deadline, "waiting for the streams' threads")
        try:
            await acquire(self._threads, deadline, "waiting for a thread")
            try:
                return await anyio.to_thread.run_sync(
                    work, *args, limiter=self._runner, abandon_on_cancel=True
                )
            except anyio.get_cancelled_exc_class():
                deadline.cancel()
                raise
            finally:
                self._threads.release()
        finally:
            self._stream_steps.release()

    async def _watched(
        self, request: Request | None, deadline: Deadline, work: Callable[..., T], args: Any
    ) -> T:
        done = anyio.Event()

        async def watch() -> None:  # ends when the work is done: no cancel needed to stop it
            while True:
                with anyio.move_on_after(_WATCH_EVERY_S):
                    await done.wait()
                if done.is_set():
                    return
                if request is not None and await request.is_disconnected():
                    deadline.cancel()
                    return

        failure: BaseException | None = None
        result: Any = None
        async with anyio.create_task_group() as group:
            group.start_soon(watch)
            try:
                result = await anyio.to_thread.run_sync(work, *args, limiter=self._runner)
            except BaseException as error:  # re-raised below, outside the task group
                failure = error
            finally:
                done.set()
        if failure is not None:
            raise failure
        return result

    def stop(self, grace_s: float | None = None) -> None:
        """Refuse new work now, raise :attr:`stopped`; cancel what still runs after the grace.

        Lock-free, so that a signal handler may call it in the middle of :meth:`admit`.
        """
        if self._stopping:
            return
        self._stopping = True
        self.stopped.raise_()
        grace = self.settings.shutdown_grace_s if grace_s is None else grace_s
        self._stop_timer = threading.Timer(grace, self.cancel_all)
        self._stop_timer.daemon = True
        self._stop_timer.start()

    def cancel_all(self) -> None:
        """Cancel every admitted request's work (streams included) at its next deadline check."""
        with self._lock:
            active = list(self._active | self._streams)
        for place in active:
            place.cancelled.set()
