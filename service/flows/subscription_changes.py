"""What a subscriber sees of its map's change log: the changes that meet its area, in its terms.

A subscription watches an area of a map (a :class:`~service.utm.Volume`, from an F3548
Volume4D) for one tenant. It is opened (:func:`open_watch`) at the log's latest change, or
after a ``Last-Event-ID``; when the log no longer holds the change after that one, the stream
opens with a ``gap``. Then each batch of logged changes becomes events (:func:`events_of`):
a change whose intent's volumes meet the area (exactly in 4D; a deletion's as they were), and
a change whose intent met it before (the version it replaced, which the log's entry keeps):
that one took the intent out, and says ``inside: false``, as a deletion does. So a stream
resumed after any change announces every intent that left the area since, as a live stream
does, and nothing of those that were never in it. For a change logged before entries kept
the version they replaced, the stream goes by what it keeps as inside (from the active
intents at its opening on). The caller's own intent comes whole; another tenant's as its
airspace. Everything here reads the store: it runs on a worker thread.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from service.app.registry import lookup_map
from service.app.runtime import Runtime
from service.flows.airspace_reads import readable_intents
from service.flows.intent_documents import StoredIntent
from service.flows.intent_views import airspace_of, response_of
from service.flows.utm_wire import area_of_interest
from service.maps.cache import MapEntry
from service.schemas.subscriptions import (
    GapData,
    IntentChangeData,
    OwnIntent,
    SubscribedData,
    SubscriptionRequest,
)
from service.store import IntentChange
from service.utm import Volume, first_conflict

__all__ = ["Batch", "Opening", "Watch", "events_of", "open_watch", "read_batch"]

BATCH_CHANGES = 200  # changes read from the log at once (a full batch is followed at once)


@dataclass(frozen=True)
class Watch:
    """What one subscriber watches: a map (its entry, its id as asked), an area, for a tenant."""

    entry: MapEntry
    map_id: str
    area: Volume
    tenant: str


@dataclass(frozen=True)
class Opening:
    """A subscription opened: what it watches, its first event, where it reads from, who is in.

    ``first`` is ``subscribed`` or ``gap``; the stream reads the log after ``after_seq``;
    ``inside`` holds the ids of the intents whose volumes meet the area.
    """

    watch: Watch
    first: SubscribedData | GapData
    after_seq: int
    inside: frozenset[str]


@dataclass(frozen=True)
class Batch:
    """What one read of the log gave: its events, where the next read starts, who is in now."""

    events: tuple[IntentChangeData, ...]
    after_seq: int
    inside: frozenset[str]
    full: bool  # as many changes as one read takes: read again at once


def _meets(watch: Watch, intent: StoredIntent) -> bool:
    return first_conflict((watch.area,), intent.airspace) is not None


def _inside_now(runtime: Runtime, watch: Watch) -> frozenset[str]:
    """The ids of the active intents whose volumes meet the area."""
    records = runtime.store.active_intents(watch.entry.map_id, runtime.clock.unix_s())
    pairs = readable_intents(runtime, watch.entry, records)
    return frozenset(intent.intent_id for _, intent in pairs if _meets(watch, intent))


def _first(runtime: Runtime, watch: Watch, resume_after: int | None) -> tuple[object, int]:
    """The first event (``subscribed`` or ``gap``) and the change the stream reads after."""
    map_key = watch.entry.map_id
    latest = runtime.store.latest_change(map_key)
    if resume_after is None or resume_after == latest:
        return SubscribedData(map_id=watch.map_id, after_seq=latest), latest
    if resume_after < latest:
        (next_kept,) = runtime.store.intent_changes(map_key, resume_after, 1) or (None,)
        if next_kept is not None and next_kept.seq == resume_after + 1:
            return SubscribedData(map_id=watch.map_id, after_seq=resume_after), resume_after
    (oldest,) = runtime.store.intent_changes(map_key, 0, 1) or (None,)
    gap = GapData(
        map_id=watch.map_id,
        requested_after=resume_after,
        oldest_kept=None if oldest is None else oldest.seq,
        after_seq=latest,
    )
    return gap, latest


def open_watch(
    runtime: Runtime,
    map_id: str,
    body: SubscriptionRequest,
    tenant: str,
    resume_after: int | None,
) -> Opening:
    """Open the tenant's subscription to ``body``'s area on the map, after ``resume_after``.

    The log's position is read before the active intents, so a change made in between is
    both among them and read again (never missed).
    """
    entry = lookup_map(runtime, map_id)
    margin = runtime.settings.track_extent_margin_m
    watch = Watch(entry, map_id, area_of_interest(entry, body.extents, margin, "extents"), tenant)
    first, after = _first(runtime, watch, resume_after)
    assert isinstance(first, SubscribedData | GapData)
    return Opening(watch, first, after, _inside_now(runtime, watch))


def _own(watch: Watch, intent: StoredIntent) -> OwnIntent:
    whole = response_of(watch.entry, watch.map_id, intent, [])
    return OwnIntent(**whole.model_dump(exclude={"conflicts", "map_id"}))


def _event(
    watch: Watch, change: IntentChange, intent: StoredIntent, inside: bool
) -> IntentChangeData:
    own = intent.owner == watch.tenant
    return IntentChangeData(
        seq=change.seq,
        kind=change.kind,
        changed_at=change.at_s,
        inside=inside,
        intent=_own(watch, intent) if own else None,
        airspace=None if own else airspace_of(watch.entry, intent),
    )


def _was_inside(
    runtime: Runtime, watch: Watch, change: IntentChange, known_inside: set[str]
) -> bool:
    """Whether the intent met the area before the change.

    A ``"changed"`` knows the version it replaced (:attr:`IntentChange.previous`): that one is
    checked, so a stream resumed after any change learns of every intent that left meanwhile.
    Else (a deletion, or a change logged before the log kept the version it replaced, or one
    whose version cannot be read) it is what the stream knows to be inside.
    """
    readable = [] if change.previous is None else [change.previous]
    before = readable_intents(runtime, watch.entry, readable)
    if not before:
        return change.intent_id in known_inside
    ((_, replaced),) = before
    return _meets(watch, replaced)


def events_of(
    runtime: Runtime, watch: Watch, changes: Sequence[IntentChange], inside: frozenset[str]
) -> tuple[list[IntentChangeData], frozenset[str]]:
    """The events of ``changes`` (oldest first) for the watch, and who is inside after them.

    A change comes when its intent meets the area after it, or did before it (then with
    ``inside: false``); a deletion's record is the intent as it was. A change whose record
    cannot be read is skipped (as every route skips it).
    """
    records = [change.record for change in changes]
    intents = {
        id(record): intent for record, intent in readable_intents(runtime, watch.entry, records)
    }
    events = []
    now_inside = set(inside)
    for change in changes:
        intent = intents.get(id(change.record))
        if intent is None:
            continue
        meets = _meets(watch, intent)
        if meets or _was_inside(runtime, watch, change, now_inside):
            stays = meets and change.kind != "deleted"
            events.append(_event(watch, change, intent, stays))
        if meets and change.kind != "deleted":
            now_inside.add(change.intent_id)
        else:
            now_inside.discard(change.intent_id)
    return events, frozenset(now_inside)


def read_batch(runtime: Runtime, watch: Watch, after_seq: int, inside: frozenset[str]) -> Batch:
    """The next changes of the map's log after ``after_seq``, as the watch's events."""
    changes = runtime.store.intent_changes(watch.entry.map_id, after_seq, BATCH_CHANGES)
    events, now_inside = events_of(runtime, watch, changes, inside)
    last = changes[-1].seq if changes else after_seq
    return Batch(tuple(events), last, now_inside, len(changes) == BATCH_CHANGES)
