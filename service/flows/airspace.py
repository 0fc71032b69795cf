"""Airspace intents of a map: accepted atomically against the active ones, listed, released.

An intent is stored as JSON (local metres, seconds after its departure, departure in UNIX
seconds) under the map's content id, so every replica sharing the store sees it. It occupies
the airspace from departure until arrival plus ``intent_margin_s`` (holding at its last
waypoint), and expires then. Accepting runs the exact conflict check
(:func:`planner.fleet.airspace.conflict_between`) inside the store's transaction.
"""

from __future__ import annotations

import json
import time
import uuid
from collections.abc import Sequence
from typing import Any

import numpy as np

from planner import Motion, TimedPath, Track, conflict_between
from service.app.runtime import Runtime
from service.flows import convert
from service.maps.cache import MapEntry
from service.maps.registry import lookup_map
from service.problems.errors import IntentConflictError, UnknownIntentError
from service.schemas.airspace import IntentList, IntentRequest, IntentResponse
from service.schemas.plan import Waypoint
from service.store import IntentRecord

__all__ = ["accept_intent", "active_motions", "intent_tracks", "list_intents", "release_intent"]


def _document(
    entry: MapEntry, body: IntentRequest, margin_s: float, now_s: float
) -> dict[str, Any]:
    points = [convert.to_local(entry, (p.x, p.y)) for p in body.waypoints]
    departure = body.departure_at if body.departure_at is not None else now_s
    times = [p.t for p in body.waypoints]
    return {
        "intent_id": uuid.uuid4().hex,
        "departure_at": departure,
        "radius_m": body.uav.radius_m,
        "safety_distance_m": body.uav.safety_distance_m,
        "times_s": times,
        "points_m": [list(p) for p in points],
        "expires_at": departure + times[-1] + margin_s,
    }


def _motion(document: dict[str, Any], epoch_s: float) -> Motion:
    """The intent on a clock whose zero is ``epoch_s`` (UNIX), holding at its end until expiry."""
    flown = TimedPath(document["points_m"], document["times_s"])
    path = flown.shifted(document["departure_at"] - epoch_s)
    held = path.held_until(document["expires_at"] - epoch_s)
    radius, safety = document["radius_m"], document["safety_distance_m"]
    return Motion(document["intent_id"], radius, safety, held)


def _response(entry: MapEntry, map_id: str, document: dict[str, Any]) -> IntentResponse:
    coords = convert.from_local(entry, np.asarray(document["points_m"], dtype=float))
    departure = document["departure_at"]
    return IntentResponse(
        intent_id=document["intent_id"],
        map_id=map_id,
        departure_at=departure,
        arrival_at=departure + document["times_s"][-1],
        expires_at=document["expires_at"],
        radius_m=document["radius_m"],
        safety_distance_m=document["safety_distance_m"],
        waypoints=[
            Waypoint(x=float(x), y=float(y), t=float(t))
            for (x, y), t in zip(coords.tolist(), document["times_s"], strict=True)
        ],
    )


def accept_intent(runtime: Runtime, map_id: str, body: IntentRequest) -> IntentResponse:
    """Store the intent unless it conflicts with an active one (then the error names it)."""
    entry = lookup_map(runtime, map_id)
    now = time.time()
    document = _document(entry, body, runtime.settings.intent_margin_s, now)
    candidate = _motion(document, now)
    found: list[tuple[str, float, float, float]] = []

    def conflict(active: Sequence[IntentRecord]) -> IntentRecord | None:
        found.clear()
        for record in active:
            hit = conflict_between(candidate, _motion(json.loads(record.document), now))
            if hit is not None:
                found.append((record.intent_id, hit.distance_m, hit.required_m, hit.time_s))
                return record
        return None

    record = IntentRecord(
        document["intent_id"], document["expires_at"], json.dumps(document).encode()
    )
    if runtime.store.accept_intent(entry.map_id, record, conflict, now) is not None:
        other, distance, required, when = found[0]
        raise IntentConflictError(
            f"the intent comes {distance:.2f} m from accepted intent {other!r} "
            f"(at least {required:g} m required)",
            intent_id=other,
            time_s=now + when - document["departure_at"],
            conflict_at=now + when,
        )
    return _response(entry, map_id, document)


def list_intents(runtime: Runtime, map_id: str) -> IntentList:
    """The map's active intents."""
    entry = lookup_map(runtime, map_id)
    records = runtime.store.active_intents(entry.map_id, time.time())
    intents = [_response(entry, map_id, json.loads(r.document)) for r in records]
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
    records = runtime.store.active_intents(entry.map_id, time.time())
    return [_motion(json.loads(record.document), epoch_s) for record in records]


def intent_tracks(
    runtime: Runtime, entry: MapEntry, departure_at: float | None, safety_distance_m: float
) -> tuple[Track, ...]:
    """The active intents as moving obstacles for a UAV departing at ``departure_at`` (UNIX).

    Defaults to now; intents that have left the airspace by then are left out.
    """
    epoch = departure_at if departure_at is not None else time.time()
    motions = active_motions(runtime, entry, epoch)
    return tuple(m.track_for(0.0, safety_distance_m) for m in motions if m.end_s >= 0.0)
