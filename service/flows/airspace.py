"""Airspace intents of a map: accepted atomically against the active ones, listed, released.

An intent is stored as a strict document (:mod:`service.flows.intent_documents`) under the
map's content id, so every replica sharing the store sees it. It occupies the airspace from
departure until arrival plus ``intent_margin_s`` (holding at its last waypoint), and expires
then. Every waypoint is checked against the map before anything is stored
(:mod:`service.flows.positions`). Accepting runs the exact conflict check
(:func:`planner.conflict_between`) inside the store's transaction.

Every route reads the active intents through :func:`readable_intents`: a stored entry that
cannot be read, or lies off its map, is skipped with a log line and a count in
``skyroute_unreadable_intents_total``, and the other intents are used as ever.
"""

from __future__ import annotations

import logging
import time
import uuid
from collections.abc import Sequence

import numpy as np

from planner import Motion, Track, conflict_between
from service.app.runtime import Runtime
from service.flows import convert
from service.flows.intent_documents import StoredIntent, UnreadableIntentError, decode, encode
from service.flows.positions import local_positions, outside_extent
from service.maps.cache import MapEntry
from service.maps.registry import lookup_map
from service.problems.errors import IntentConflictError, UnknownIntentError
from service.schemas.airspace import IntentList, IntentRequest, IntentResponse
from service.schemas.plan import Waypoint
from service.store import IntentRecord

__all__ = [
    "accept_intent",
    "active_motions",
    "intent_tracks",
    "list_intents",
    "readable_intents",
    "release_intent",
]

_log = logging.getLogger("skyroute.service")


def _new_intent(
    runtime: Runtime, entry: MapEntry, body: IntentRequest, now_s: float
) -> StoredIntent:
    """The intent to store, every waypoint checked against the map first."""
    settings = runtime.settings
    sent = np.array([(p.x, p.y) for p in body.waypoints], dtype=float)
    points = local_positions(
        entry, sent, settings.track_extent_margin_m, lambda index: f"waypoints[{index}]"
    )
    departure = body.departure_at if body.departure_at is not None else now_s
    times = tuple(float(p.t) for p in body.waypoints)
    return StoredIntent(
        intent_id=uuid.uuid4().hex,
        departure_at=departure,
        expires_at=departure + times[-1] + settings.intent_margin_s,
        radius_m=body.uav.radius_m,
        safety_distance_m=body.uav.safety_distance_m,
        times_s=times,
        points_m=tuple((float(x), float(y)) for x, y in points),
    )


def _read(runtime: Runtime, entry: MapEntry, record: IntentRecord) -> StoredIntent | None:
    """The record's intent, or None (logged and counted) when it cannot be used."""
    try:
        intent = decode(record.document)
        if intent.intent_id != record.intent_id:
            raise UnreadableIntentError("its document names another intent")
        margin = runtime.settings.track_extent_margin_m
        if outside_extent(entry, np.asarray(intent.points_m), margin).any():
            raise UnreadableIntentError("a waypoint lies off the map")
    except UnreadableIntentError as why:
        runtime.metrics.unreadable_intents.inc()
        _log.warning(
            "skipped unreadable intent %r on map %s: %s", record.intent_id, entry.map_id, why
        )
        return None
    return intent


def readable_intents(
    runtime: Runtime, entry: MapEntry, records: Sequence[IntentRecord]
) -> list[tuple[IntentRecord, StoredIntent]]:
    """The records that hold a usable intent, each with it; the others are skipped."""
    pairs = [(record, _read(runtime, entry, record)) for record in records]
    return [(record, intent) for record, intent in pairs if intent is not None]


def _active(runtime: Runtime, entry: MapEntry) -> list[StoredIntent]:
    records = runtime.store.active_intents(entry.map_id, time.time())
    return [intent for _, intent in readable_intents(runtime, entry, records)]


def _response(entry: MapEntry, map_id: str, intent: StoredIntent) -> IntentResponse:
    coords = convert.from_local(entry, np.asarray(intent.points_m, dtype=float))
    return IntentResponse(
        intent_id=intent.intent_id,
        map_id=map_id,
        departure_at=intent.departure_at,
        arrival_at=intent.arrival_at,
        expires_at=intent.expires_at,
        radius_m=intent.radius_m,
        safety_distance_m=intent.safety_distance_m,
        waypoints=[
            Waypoint(x=float(x), y=float(y), t=float(t))
            for (x, y), t in zip(coords.tolist(), intent.times_s, strict=True)
        ],
    )


def accept_intent(runtime: Runtime, map_id: str, body: IntentRequest) -> IntentResponse:
    """Store the intent unless it conflicts with an active one (then the error names it)."""
    entry = lookup_map(runtime, map_id)
    now = time.time()
    intent = _new_intent(runtime, entry, body, now)
    candidate = intent.motion(now)
    found: list[tuple[str, float, float, float]] = []

    def conflict(active: Sequence[IntentRecord]) -> IntentRecord | None:
        found.clear()
        for record, other in readable_intents(runtime, entry, active):
            hit = conflict_between(candidate, other.motion(now))
            if hit is not None:
                found.append((other.intent_id, hit.distance_m, hit.required_m, hit.time_s))
                return record
        return None

    record = IntentRecord(intent.intent_id, intent.expires_at, encode(intent))
    if runtime.store.accept_intent(entry.map_id, record, conflict, now) is not None:
        other_id, distance, required, when = found[0]
        raise IntentConflictError(
            f"the intent comes {distance:.2f} m from accepted intent {other_id!r} "
            f"(at least {required:g} m required)",
            intent_id=other_id,
            time_s=now + when - intent.departure_at,
            conflict_at=now + when,
        )
    return _response(entry, map_id, intent)


def list_intents(runtime: Runtime, map_id: str) -> IntentList:
    """The map's active intents."""
    entry = lookup_map(runtime, map_id)
    intents = [_response(entry, map_id, intent) for intent in _active(runtime, entry)]
    return IntentList(map_id=map_id, intents=intents)


def release_intent(runtime: Runtime, map_id: str, intent_id: str) -> None:
    """Remove an intent, or raise :class:`UnknownIntentError`."""
    entry = lookup_map(runtime, map_id)
    if not runtime.store.release_intent(entry.map_id, intent_id):
        raise UnknownIntentError(
            f"no active intent {intent_id!r} on map {map_id!r}", field="intent_id"
        )


def active_motions(runtime: Runtime, entry: MapEntry, epoch_s: float) -> list[Motion]:
    """The map's active intents as motions on a clock whose zero is ``epoch_s`` (UNIX)."""
    return [intent.motion(epoch_s) for intent in _active(runtime, entry)]


def intent_tracks(
    runtime: Runtime, entry: MapEntry, departure_at: float | None, safety_distance_m: float
) -> tuple[Track, ...]:
    """The active intents as moving obstacles for a UAV departing at ``departure_at`` (UNIX).

    Defaults to now; intents that have left the airspace by then are left out.
    """
    epoch = departure_at if departure_at is not None else time.time()
    motions = active_motions(runtime, entry, epoch)
    return tuple(m.track_for(0.0, safety_distance_m) for m in motions if m.end_s >= 0.0)
