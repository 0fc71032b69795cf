"""A stream's waits cut by the service's stop, and the resumable event a stopped stream ends with.

Every stream (the replanning stream, an airspace subscription) waits inside
:func:`unless_stopping`, so that a shutdown ends it at once, and then sends
:func:`shutting_down_event`: an ``error`` event of code ``shutting_down`` whose id is that of
the last event sent, the ``Last-Event-ID`` to resume with on another replica.
"""

from __future__ import annotations

from collections.abc import Awaitable, Callable

from fastapi.sse import ServerSentEvent

from service.app.runtime import Runtime
from service.problems.bodies import problem_for
from service.problems.errors import ShuttingDownError

__all__ = ["STOPPED", "shutting_down_event", "unless_stopping"]

STOPPED = object()
"""What :func:`unless_stopping` gives when the stop cut the wait."""


async def unless_stopping(
    runtime: Runtime, wait: Callable[..., Awaitable[object]], *args: object
) -> object:
    """What ``wait(*args)`` gives, or :data:`STOPPED` if the service stops first (cut there)."""
    with runtime.work.stopped.cancelling():
        return await wait(*args)
    return STOPPED


def shutting_down_event(last_sent: int | None) -> ServerSentEvent:
    """The stream's last event at a shutdown; its id is that of the last event sent."""
    resume = f"; resume with Last-Event-ID: {last_sent}" if last_sent is not None else ""
    error = ShuttingDownError(f"the service is shutting down{resume} on another replica")
    return ServerSentEvent(
        event="error", id=None if last_sent is None else str(last_sent), data=problem_for(error)
    )
