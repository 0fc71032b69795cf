"""The service's stop as a signal: raised from any thread, it cancels the waits that asked for it.

A shutdown begins in a signal handler (the event loop's thread, between two bytecodes) or, in
tests, on another thread. Async code that must end at the stop (a stream pacing its events, a
stream's step, the drain that waits for it) runs its wait in :meth:`StopSignal.cancelling`:
the stop cancels that scope through the loop's thread-safe callback queue, so no wait polls.
Raising takes no lock (a signal handler may interrupt the thread that holds one).
"""

from __future__ import annotations

import asyncio
from collections.abc import Iterator
from contextlib import contextmanager

import anyio

__all__ = ["StopSignal"]


class StopSignal:
    """A one-way flag; scopes opened with :meth:`cancelling` are cancelled when it is raised.

    >>> import anyio
    >>> signal = StopSignal()
    >>> async def wait() -> bool:
    ...     with signal.cancelling() as scope:
    ...         signal.raise_()
    ...         await anyio.sleep(60)
    ...     return scope.cancelled_caught
    >>> anyio.run(wait), signal.raised
    (True, True)
    """

    def __init__(self) -> None:
        self._raised = False
        self._scopes: dict[anyio.CancelScope, asyncio.AbstractEventLoop] = {}

    @property
    def raised(self) -> bool:
        """Whether the stop has begun."""
        return self._raised

    def raise_(self) -> None:
        """Begin the stop: cancel every open :meth:`cancelling` scope (from any thread)."""
        self._raised = True
        for scope, loop in list(self._scopes.items()):
            if not loop.is_closed():  # a loop that ended has no wait left to cancel
                loop.call_soon_threadsafe(scope.cancel)

    @contextmanager
    def cancelling(self) -> Iterator[anyio.CancelScope]:
        """A cancel scope that the stop cancels (at once if it has begun already).

        For the event loop's own thread (asyncio, anyio's default backend, uvicorn's loop).
        """
        loop = asyncio.get_running_loop()
        with anyio.CancelScope() as scope:
            self._scopes[scope] = loop  # registered before the check: a stop in between is seen
            try:
                if self._raised:
                    scope.cancel()
                yield scope
            finally:
                self._scopes.pop(scope, None)
