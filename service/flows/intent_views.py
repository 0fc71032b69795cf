"""A stored intent as the answers show it: the owner's whole intent, or the airspace it takes.

Positions go back to the map's frame (:func:`service.flows.convert.from_local`), volumes to
F3548 Volume4D (:mod:`service.flows.utm_wire`, none on a map without a georeference), and the
owner's answer carries the F3548 ``operational_intent`` ({reference, details}).
"""

from __future__ import annotations

import numpy as np

from service.flows import convert
from service.flows.intent_documents import StoredIntent
from service.flows.utm_wire import rfc3339, wire_volumes
from service.http.public_url import airspace_url
from service.maps.cache import MapEntry
from service.schemas.intent_answers import (
    IntentConflictOut,
    IntentResponse,
    IntentWaypoint,
    ReservedAirspace,
)
from service.schemas.utm import (
    OperationalIntent,
    OperationalIntentDetails,
    OperationalIntentReference,
    OperationalIntentState,
    Volume4D,
)

__all__ = ["airspace_of", "response_of"]

_NO_SUBSCRIPTION = "00000000-0000-0000-0000-000000000000"


def _waypoints(entry: MapEntry, intent: StoredIntent) -> list[IntentWaypoint] | None:
    if intent.path is None:
        return None
    path = intent.path
    coords = convert.from_local(entry, np.asarray(path.points_m, dtype=float))
    return [
        IntentWaypoint(x=float(x), y=float(y), z=z, t=t)
        for (x, y), z, t in zip(coords.tolist(), path.heights_m, path.times_s, strict=True)
    ]


def airspace_of(entry: MapEntry, intent: StoredIntent) -> ReservedAirspace:
    """What anyone may see of the intent: where and when, its state and priority."""
    return _reserved(entry, intent, wire_volumes(entry, intent.airspace))


def _reserved(
    entry: MapEntry, intent: StoredIntent, volumes: list[Volume4D] | None
) -> ReservedAirspace:
    return ReservedAirspace(
        departure_at=intent.departure_at,
        arrival_at=intent.arrival_at,
        expires_at=intent.expires_at,
        radius_m=None if intent.path is None else intent.path.radius_m,
        safety_distance_m=None if intent.path is None else intent.path.safety_distance_m,
        waypoints=_waypoints(entry, intent),
        state=OperationalIntentState(intent.state),
        priority=intent.priority,
        volumes=volumes,
    )


def _operational_intent(
    map_id: str, intent: StoredIntent, nominal: list[Volume4D], off_nominal: list[Volume4D]
) -> OperationalIntent:
    airspace = intent.airspace
    reference = OperationalIntentReference(
        id=intent.intent_id,
        manager=intent.owner,
        version=intent.version,
        state=OperationalIntentState(intent.state),
        ovn=intent.ovn,
        time_start=rfc3339(min(volume.start_s for volume in airspace)),
        time_end=rfc3339(max(volume.end_s for volume in airspace)),
        uss_base_url=airspace_url(map_id),
        subscription_id=_NO_SUBSCRIPTION,
    )
    details = OperationalIntentDetails(
        volumes=nominal, off_nominal_volumes=off_nominal, priority=intent.priority
    )
    return OperationalIntent(reference=reference, details=details)


def response_of(
    entry: MapEntry, map_id: str, intent: StoredIntent, conflicts: list[IntentConflictOut]
) -> IntentResponse:
    """The intent as its owner sees it, with the ``conflicts`` it is in.

    Its volumes go on the wire once: the airspace it takes is its nominal volumes (none when
    Contingent) and then its off-nominal ones.
    """
    wired = wire_volumes(entry, intent.volumes + intent.off_nominal_volumes)
    operational = None
    airspace = wired
    if wired is not None:
        split = len(intent.volumes)
        contingent = intent.state == OperationalIntentState.CONTINGENT
        nominal, off_nominal = ([] if contingent else wired[:split]), wired[split:]
        operational = _operational_intent(map_id, intent, nominal, off_nominal)
        airspace = nominal + off_nominal
    return IntentResponse(
        **dict(_reserved(entry, intent, airspace)),
        intent_id=intent.intent_id,
        map_id=map_id,
        version=intent.version,
        ovn=intent.ovn,
        reserved_area_time_m2s=intent.reserved_m2s,
        conflicts=conflicts,
        operational_intent=operational,
    )
