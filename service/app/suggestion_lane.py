"""The lane a refusal's suggestion is planned in: one at a time, a bounded share when crowded.

A refused intent is answered with a plan (:mod:`service.flows.suggestions`), which costs a
planner's run: about 0.1-1 s, where the check itself costs milliseconds. So refusals arriving
faster than suggestions can be planned must not turn the service into a suggestion planner:

- one suggestion at a time per process; a refusal that finds the lane taken is answered at once
  with ``suggestion: null`` and the reason (it never waits);
- once a refusal has been turned away while a suggestion ran (the lane is crowded), the lane
  rests after that suggestion so that suggestions take at most ``share`` of its time: a run of
  ``d`` seconds is followed by ``d * (1 / share - 1)`` seconds in which none starts.

A dispatcher that posts one intent at a time always gets its suggestion; a flood of refusals
gets suggestions for at most ``share`` of one thread, and plain checks for the rest.

A suggestion is planned on the lane's own thread (:meth:`SuggestionLane.submit`), at a lower CPU
priority (``nice`` + :data:`NICER`, where the system allows it), so that while it plans, the
checks and plans of the same machine keep the cores they need. The refusal waits for it on
the event loop (the future :meth:`SuggestionLane.submit` gives): it holds none of the threads
that the checks run on, so a suggestion planned for seconds leaves the process's checks their
threads; and once another check arrives (:class:`CheckArrivals`) it stops waiting.

>>> now = [0.0]
>>> lane = SuggestionLane(0.25, clock=lambda: now[0])
>>> lane.enter(), lane.enter()  # the second refusal finds the lane taken
(True, False)
>>> now[0] = 1.0; lane.leave()  # a 1 s suggestion that turned one away: rest 3 s
>>> lane.enter(); now[0] = 4.0; lane.enter()
False
True
"""

from __future__ import annotations

import asyncio
import logging
import os
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

__all__ = ["NICER", "CheckArrivals", "SuggestionLane"]

T = TypeVar("T")
NICER = 10
"""How much nicer (lower in CPU priority) the lane's thread is than the rest of the process."""

_log = logging.getLogger("skyroute.service")


def _nicer_thread() -> None:
    """Lower this thread's CPU priority (Linux: a thread's own nice value)."""
    try:
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), NICER)
    except (AttributeError, OSError) as why:  # another system, or not allowed: as it is
        _log.info("the suggestion lane keeps the process's CPU priority: %s", why)


class SuggestionLane:
    """Admits one suggestion at a time; rests when refusals were turned away (see module)."""

    def __init__(self, share: float, clock: Callable[[], float] = time.monotonic) -> None:
        if not 0 < share <= 1:
            raise ValueError("share is in (0, 1]")
        self._share = share
        self._clock = clock
        self._lock = threading.Lock()
        self._started: float | None = None  # when the running suggestion began
        self._crowded = False  # a refusal was turned away while it ran
        self._rest_until = -float("inf")
        self._thread = ThreadPoolExecutor(
            1, thread_name_prefix="skyroute-suggestions", initializer=_nicer_thread
        )

    def enter(self) -> bool:
        """Take the lane, or False (the caller answers without a suggestion)."""
        with self._lock:
            now = self._clock()
            if self._started is not None or now < self._rest_until:
                self._crowded = self._crowded or self._started is not None
                return False
            self._started, self._crowded = now, False
            return True

    def leave(self) -> None:
        """Give the lane back (after :meth:`enter` returned True)."""
        with self._lock:
            if self._started is None:
                raise RuntimeError("leave without enter")
            now = self._clock()
            if self._crowded:
                self._rest_until = now + (now - self._started) * (1 / self._share - 1)
            self._started = None

    def submit(self, work: Callable[[], T]) -> asyncio.Future[T]:
        """``work()`` on the lane's own, nicer thread, after :meth:`enter` returned True.

        The lane is left when the work ends (:meth:`leave` is not the caller's then). The
        future is this event loop's: awaiting it holds no thread (the refusal's request waits
        on the event loop, not on a check thread), and a caller that goes away, or stops
        waiting, leaves the work to end by its own deadline.
        """
        future = self._thread.submit(work)
        future.add_done_callback(lambda _: self.leave())
        return asyncio.wrap_future(future)


class CheckArrivals:
    """Tells a refusal waiting for its suggestion that another intent check has arrived.

    Used on the event loop only: :meth:`arrived` at each check's start resolves the futures
    that :meth:`watch` gave out, so the refusal stops waiting (its suggestion is handed out
    later, :mod:`service.flows.suggestion_hand_off`) instead of holding up the checks' answers.
    """

    def __init__(self) -> None:
        self._watching: set[asyncio.Future[None]] = set()

    def arrived(self) -> None:
        """A check has arrived: every watcher is told."""
        for watcher in self._watching:
            if not watcher.done():
                watcher.set_result(None)
        self._watching.clear()

    def watch(self) -> asyncio.Future[None]:
        """A future resolved at the next check's arrival (:meth:`forget` it when done)."""
        watcher: asyncio.Future[None] = asyncio.get_running_loop().create_future()
        self._watching.add(watcher)
        return watcher

    def forget(self, watcher: asyncio.Future[None]) -> None:
        """Stop telling ``watcher``."""
        self._watching.discard(watcher)
