"""Whether the state store answers, for ``/readyz``: one ping a second at most, off the event loop.

A SQLite ping is a stat of the file and a read of its schema page (microseconds); a Redis
ping waits up to half a second for a server that does not answer, so the answer is kept for
``interval_s`` and only one ping runs at a time (the others wait for it and take its answer).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import anyio.to_thread

from service.store import StateStore, StoreUnavailableError

__all__ = ["StoreCheck"]


@dataclass(frozen=True)
class _Checked:
    at_s: float  # on the check's clock, when the ping ended
    problem: str | None


class StoreCheck:
    """Why the store cannot be used now (None when it answers), at most ``interval_s`` old."""

    def __init__(
        self,
        store: StateStore,
        *,
        interval_s: float = 1.0,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self._store = store
        self._interval_s = interval_s
        self._clock = clock
        self._last: _Checked | None = None
        self._pinging = threading.Lock()

    async def problem(self) -> str | None:
        """The last answer while it is fresh, else a new ping's (on a worker thread)."""
        fresh = self._fresh()
        if fresh is not None:
            return fresh.problem
        return await anyio.to_thread.run_sync(self.problem_now)

    def problem_now(self) -> str | None:
        """Blocking: ping unless a fresh answer is there (one ping at a time)."""
        with self._pinging:
            checked = self._fresh()
            if checked is None:
                problem = self._ping()
                checked = self._last = _Checked(self._clock(), problem)
            return checked.problem

    def _fresh(self) -> _Checked | None:
        last = self._last
        if last is not None and self._clock() - last.at_s < self._interval_s:
            return last
        return None

    def _ping(self) -> str | None:
        try:
            self._store.ping()
        except StoreUnavailableError as error:
            return str(error)
        return None
