"""An airspace subscription as a stream: the map's change log polled, its area's changes sent.

The one async generator behind ``POST /v1/airspace/{map_id}/subscriptions/stream``. It sends
the opening's first event (``subscribed`` or ``gap``), then every ``subscription_poll_s`` reads
the changes logged after the last one it read (a short hop on a worker thread:
:func:`~service.flows.subscription_changes.read_batch`; the log is the store's, so every
replica sees every change) and sends those of its area, each with the change's number as its
id. It is stateless: where it stands in the log is the id of what it sent (the last event of
its area, or the ``shutting_down``, ``error`` or ``expired`` that ends it: the change it had
read up to), and a stream opened with that as ``Last-Event-ID`` goes on from there on any
replica. It holds no planning place, only its subscription slot
(:class:`~service.app.subscription_slots.SubscriptionSlots`). It ends when the client goes
away, with ``expired`` once the area's time_end has passed, with an ``error`` when the store
cannot be read, and at a shutdown with the resumable ``shutting_down`` event.
"""

from __future__ import annotations

from collections.abc import AsyncIterator

from fastapi.sse import ServerSentEvent

from service.app.runtime import Runtime
from service.flows.stream_stops import STOPPED, shutting_down_event, unless_stopping
from service.flows.subscription_changes import Batch, Opening, read_batch
from service.problems.bodies import problem_for
from service.problems.errors import StoreUnavailableError
from service.schemas.subscriptions import ExpiredData, GapData

__all__ = ["subscription_events"]


def _first(opening: Opening) -> ServerSentEvent:
    name = "gap" if isinstance(opening.first, GapData) else "subscribed"
    return ServerSentEvent(event=name, id=str(opening.after_seq), data=opening.first)


async def _read(
    runtime: Runtime, opening: Opening, after_seq: int, inside: frozenset[str]
) -> object:
    """The next batch, or the store's error (the stream ends with it)."""
    try:
        return await runtime.run(read_batch, runtime, opening.watch, after_seq, inside)
    except StoreUnavailableError as error:
        return error


async def subscription_events(runtime: Runtime, opening: Opening) -> AsyncIterator[ServerSentEvent]:
    """The subscription's events, until the client leaves, the area expires or the service stops."""
    yield _first(opening)
    after, inside = opening.after_seq, opening.inside
    end_s = opening.watch.area.end_s
    poll_s = runtime.settings.subscription_poll_s
    wait = False
    while True:
        if runtime.clock.unix_s() > end_s:
            yield ServerSentEvent(event="expired", id=str(after), data=ExpiredData(time_end=end_s))
            return
        if wait and await unless_stopping(runtime, runtime.clock.sleep, poll_s) is STOPPED:
            break
        batch = await unless_stopping(runtime, _read, runtime, opening, after, inside)
        if batch is STOPPED:
            break
        if isinstance(batch, StoreUnavailableError):
            yield ServerSentEvent(event="error", id=str(after), data=problem_for(batch))
            return
        assert isinstance(batch, Batch)
        for event in batch.events:
            yield ServerSentEvent(event=event.kind, id=str(event.seq), data=event)
        after, inside, wait = batch.after_seq, batch.inside, not batch.full
    yield shutting_down_event(after)
