"""Airspace intents of a map: accepted atomically against the active ones, listed, released.

An intent is stored as a strict document (:mod:`service.flows.intent_documents`) under the
map's content id, so every replica sharing the store sees it. It occupies the airspace from
departure until arrival plus ``intent_margin_s`` (holding at its last waypoint), and expires
then. Before anything is stored every waypoint is checked against the map
(:mod:`service.flows.positions`) and the departure may be at most ``intent_max_ahead_s``
ahead. Accepting runs the exact conflict check (:func:`planner.conflict_between`) inside the
store's transaction.

Each intent belongs to the tenant (API key name) that made it: only that tenant sees its id,
may delete it, or is told which intent a new one meets; the others see the airspace it takes
(:class:`~service.schemas.airspace.ReservedAirspace`) and plan around it as ``reserved-<n>``
(its place in the list's ``others``). Every route reads the active intents through
:mod:`service.flows.airspace_reads`, so they all see the same ones.
"""

from __future__ import annotations

import logging
import uuid
from collections.abc import Sequence

import numpy as np

from planner import conflict_between
from service.app.registry import lookup_map
from service.app.runtime import Runtime
from service.flows import convert
from service.flows.airspace_reads import TenantView, readable_intents, tenant_view
from service.flows.intent_documents import StoredIntent, record_of
from service.flows.positions import local_positions
from service.maps.cache import MapEntry
from service.problems.errors import DepartureTooFarError, IntentConflictError, UnknownIntentError
from service.schemas.airspace import IntentList, IntentRequest, IntentResponse, ReservedAirspace
from service.schemas.plan import Waypoint
from service.store import IntentRecord

__all__ = ["accept_intent", "list_intents", "release_intent"]

_log = logging.getLogger("skyroute.service")


def _departure(runtime: Runtime, body: IntentRequest, now_s: float) -> float:
    """The intent's departure (UNIX seconds), refused when too far ahead."""
    departure = body.departure_at if body.departure_at is not None else now_s
    limit_s = runtime.settings.intent_max_ahead_s
    if departure - now_s > limit_s:
        raise DepartureTooFarError(
            f"the intent departs {departure - now_s:.3g} s from now, later than the "
            f"{limit_s:g} s ahead the service accepts",
            field="departure_at",
        )
    return departure


def _new_intent(
    runtime: Runtime, entry: MapEntry, body: IntentRequest, tenant: str, now_s: float
) -> StoredIntent:
    """The intent to store, its departure and every waypoint checked first."""
    settings = runtime.settings
    departure = _departure(runtime, body, now_s)
    sent = np.array([(p.x, p.y) for p in body.waypoints], dtype=float)
    points = local_positions(
        entry, sent, settings.track_extent_margin_m, lambda index: f"waypoints[{index}]"
    )
    times = tuple(float(p.t) for p in body.waypoints)
    return StoredIntent(
        intent_id=uuid.uuid4().hex,
        owner=tenant,
        departure_at=departure,
        expires_at=departure + times[-1] + settings.intent_margin_s,
        radius_m=body.uav.radius_m,
        safety_distance_m=body.uav.safety_distance_m,
        times_s=times,
        points_m=tuple((float(x), float(y)) for x, y in points),
    )


def _airspace(entry: MapEntry, intent: StoredIntent) -> ReservedAirspace:
    coords = convert.from_local(entry, np.asarray(intent.points_m, dtype=float))
    return ReservedAirspace(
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


def _response(entry: MapEntry, map_id: str, intent: StoredIntent) -> IntentResponse:
    taken = _airspace(entry, intent)
    return IntentResponse(intent_id=intent.intent_id, map_id=map_id, **dict(taken))


def _conflict_error(
    view: TenantView,
    other: StoredIntent,
    distance_m: float,
    required_m: float,
    *,
    time_s: float,
    conflict_at: float,
) -> IntentConflictError:
    """The refusal: it names the intent met only when it is the caller's own.

    ``time_s`` is seconds after the refused intent's departure, ``conflict_at`` UNIX seconds.
    """
    if other.owner == view.tenant:
        what, named = f"accepted intent {other.intent_id!r}", other.intent_id
    else:
        what, named = f"airspace another tenant reserved ({view.label(other)})", None
    return IntentConflictError(
        f"the intent comes {distance_m:.2f} m from {what} (at least {required_m:g} m required)",
        intent_id=named,
        time_s=time_s,
        conflict_at=conflict_at,
    )


def accept_intent(
    runtime: Runtime, map_id: str, body: IntentRequest, tenant: str
) -> IntentResponse:
    """Store the tenant's intent unless it conflicts with an active one (then say which).

    The check runs in the store's transaction over the intents whose extent overlaps the new
    one's (the store's index); only a refusal reads the whole airspace, to name the intent met
    as the list names it.
    """
    entry = lookup_map(runtime, map_id)
    now = runtime.clock.unix_s()
    intent = _new_intent(runtime, entry, body, tenant, now)
    candidate = intent.motion(now)
    found: list[tuple[StoredIntent, float, float, float]] = []  # other, distance, required, t

    def conflict(neighbours: Sequence[IntentRecord]) -> IntentRecord | None:
        found.clear()
        for record, other in readable_intents(runtime, entry, neighbours):
            hit = conflict_between(candidate, other.motion(now))
            if hit is not None:
                found.append((other, hit.distance_m, hit.required_m, hit.time_s))
                return record
        return None

    bound = runtime.settings.max_intents_per_tenant
    if runtime.store.accept_intent(entry.map_id, record_of(intent), conflict, now, bound):
        runtime.metrics.intents.labels(tenant=tenant, outcome="conflict").inc()
        other, distance_m, required_m, time_s = found[0]
        records = runtime.store.active_intents(entry.map_id, now)
        view = tenant_view(tenant, [i for _, i in readable_intents(runtime, entry, records)])
        at = now + time_s
        raise _conflict_error(
            view, other, distance_m, required_m, time_s=at - intent.departure_at, conflict_at=at
        )
    runtime.metrics.intents.labels(tenant=tenant, outcome="accepted").inc()
    _log.info("tenant %s reserved intent %s on map %s", tenant, intent.intent_id, entry.map_id)
    return _response(entry, map_id, intent)


def list_intents(runtime: Runtime, map_id: str, tenant: str) -> IntentList:
    """The tenant's active intents in full, and the airspace the others' take."""
    entry = lookup_map(runtime, map_id)
    records = runtime.store.active_intents(entry.map_id, runtime.clock.unix_s())
    view = tenant_view(tenant, [intent for _, intent in readable_intents(runtime, entry, records)])
    return IntentList(
        map_id=map_id,
        intents=[_response(entry, map_id, intent) for intent in view.own],
        others=[_airspace(entry, intent) for intent in view.others],
    )


def release_intent(runtime: Runtime, map_id: str, intent_id: str, tenant: str) -> None:
    """Remove the tenant's intent, or raise :class:`UnknownIntentError` (also for another's)."""
    entry = lookup_map(runtime, map_id)
    now = runtime.clock.unix_s()
    records = runtime.store.active_intents(entry.map_id, now)
    owned = any(
        intent.intent_id == intent_id and intent.owner == tenant
        for _, intent in readable_intents(runtime, entry, records)
    )
    released = owned and runtime.store.release_intent(entry.map_id, intent_id, now_s=now)
    if not released or released.outcome != "updated":
        raise UnknownIntentError(
            f"no active intent {intent_id!r} of yours on map {map_id!r}", field="intent_id"
        )
    runtime.metrics.intents.labels(tenant=tenant, outcome="released").inc()
    _log.info("tenant %s released intent %s on map %s", tenant, intent_id, entry.map_id)
