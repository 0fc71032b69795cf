"""The bound on open airspace subscriptions: a slot per stream, refused when full or stopping.

A subscription (:mod:`service.flows.subscriptions`) holds no planning place: it waits between
reads of its map's change log and reads on a short worker-thread hop. What bounds them is
this count, ``max_subscriptions`` of them at once per process; the drain at a shutdown waits
until every one has ended (each ends at once with its ``shutting_down`` event).
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager

from service.app.stopping import StopSignal
from service.problems.errors import OverloadedError, ShuttingDownError

__all__ = ["SubscriptionSlots"]


class SubscriptionSlots:
    """At most ``limit`` subscriptions open at once; none admitted once ``stopped`` is raised.

    >>> slots = SubscriptionSlots(1, StopSignal())
    >>> with slots.held():
    ...     try:
    ...         with slots.held():
    ...             pass
    ...     except OverloadedError as refused:
    ...         print(refused)
    1 airspace subscriptions are open; retry shortly
    >>> slots.open
    0
    """

    def __init__(self, limit: int, stopped: StopSignal) -> None:
        self.limit = limit
        self._stopped = stopped
        self._lock = threading.Lock()
        self._open = 0

    @property
    def open(self) -> int:
        """Subscriptions open now."""
        with self._lock:
            return self._open

    @contextmanager
    def held(self) -> Iterator[None]:
        """A slot for the block, or the refusal: stopping, or all ``limit`` slots taken."""
        with self._lock:
            if self._stopped.raised:
                raise ShuttingDownError("the service is shutting down; retry on another replica")
            if self._open >= self.limit:
                raise OverloadedError(
                    f"{self.limit} airspace subscriptions are open; retry shortly"
                )
            self._open += 1
        try:
            yield
        finally:
            with self._lock:
                self._open -= 1
