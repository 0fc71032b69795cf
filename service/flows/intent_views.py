"""A stored intent as the answers show it: the owner's whole intent, or the airspace it takes.

Positions go back to the map's frame (:func:`service.flows.convert.from_local`), volumes to
F3548 Volume4D (:mod:`service.flows.utm_wire`, none on a map without a georeference), and the
owner's answer carries the F3548 ``operational_intent`` ({reference, details}).

Each answer is first made as its JSON (:func:`response_json`, :func:`airspace_json`): the
routes that answer a new intent or a list of them write that JSON as it is, without building
and dumping the models (pydantic's validation of an answer's hundreds of vertices is a good
part of a check's time, and most of a listing's); :func:`response_of` and
:func:`airspace_of` make the same JSON into the models (the volumes validated once), for the
answers that embed them. Tests hold every JSON equal to its model's dump.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from service.flows import convert
from service.flows.intent_documents import StoredIntent
from service.flows.utm_wire import time_json, wire_volume_json, wire_volumes
from service.http.public_url import airspace_url
from service.maps.cache import MapEntry
from service.schemas.intent_answers import IntentConflictOut, IntentResponse, ReservedAirspace
from service.schemas.utm import OperationalIntentState
from service.utm import Volume

__all__ = ["airspace_json", "airspace_of", "response_json", "response_of"]

Json = dict[str, Any]
Wire = Callable[[MapEntry, Sequence[Volume]], list[Any] | None]
"""How volumes go on the wire: as JSON (:func:`wire_volume_json`) or as models (validated once:
a model given to a model is taken as it is)."""
_NO_SUBSCRIPTION = "00000000-0000-0000-0000-000000000000"


def _waypoints(entry: MapEntry, intent: StoredIntent) -> list[Json] | None:
    if intent.path is None:
        return None
    path = intent.path
    coords = convert.from_local(entry, np.asarray(path.points_m, dtype=float))
    return [
        {"x": x, "y": y, "z": z, "t": t}
        for (x, y), z, t in zip(coords.tolist(), path.heights_m, path.times_s, strict=True)
    ]


def _reserved(entry: MapEntry, intent: StoredIntent, volumes: list[Any] | None) -> Json:
    path = intent.path
    return {
        "departure_at": intent.departure_at,
        "arrival_at": intent.arrival_at,
        "expires_at": intent.expires_at,
        "radius_m": None if path is None else path.radius_m,
        "safety_distance_m": None if path is None else path.safety_distance_m,
        "waypoints": _waypoints(entry, intent),
        "state": OperationalIntentState(intent.state).value,
        "priority": intent.priority,
        "volumes": volumes,
    }


def airspace_json(entry: MapEntry, intent: StoredIntent) -> Json:
    """What anyone may see of the intent, as JSON: where and when, its state and priority."""
    return _reserved(entry, intent, wire_volume_json(entry, intent.airspace))


def airspace_of(entry: MapEntry, intent: StoredIntent) -> ReservedAirspace:
    """:func:`airspace_json` as its model."""
    return ReservedAirspace.model_validate(
        _reserved(entry, intent, wire_volumes(entry, intent.airspace))
    )


def _operational_intent(
    map_id: str, intent: StoredIntent, nominal: list[Any], off_nominal: list[Any]
) -> Json:
    airspace = intent.airspace
    reference = {
        "id": intent.intent_id,
        "manager": intent.owner,
        "uss_availability": "Normal",
        "version": intent.version,
        "state": OperationalIntentState(intent.state).value,
        "ovn": intent.ovn,
        "time_start": time_json(min(volume.start_s for volume in airspace)),
        "time_end": time_json(max(volume.end_s for volume in airspace)),
        "uss_base_url": airspace_url(map_id),
        "subscription_id": _NO_SUBSCRIPTION,
    }
    details = {"volumes": nominal, "off_nominal_volumes": off_nominal, "priority": intent.priority}
    return {"reference": reference, "details": details}


def _response(
    entry: MapEntry,
    map_id: str,
    intent: StoredIntent,
    conflicts: Sequence[IntentConflictOut],
    wire: Wire,
) -> Json:
    """The owner's answer; its volumes go on the wire once (JSON or models, by ``wire``).

    The airspace it takes is its nominal volumes (none when Contingent), then its off-nominal
    ones.
    """
    wired = wire(entry, intent.volumes + intent.off_nominal_volumes)
    operational = None
    airspace = wired
    if wired is not None:
        split = len(intent.volumes)
        contingent = intent.state == OperationalIntentState.CONTINGENT
        nominal, off_nominal = ([] if contingent else wired[:split]), wired[split:]
        operational = _operational_intent(map_id, intent, nominal, off_nominal)
        airspace = nominal + off_nominal
    return {
        **_reserved(entry, intent, airspace),
        "intent_id": intent.intent_id,
        "map_id": map_id,
        "version": intent.version,
        "ovn": intent.ovn,
        "reserved_area_time_m2s": intent.reserved_m2s,
        "conflicts": [conflict.model_dump() for conflict in conflicts],
        "operational_intent": operational,
    }


def response_json(
    entry: MapEntry, map_id: str, intent: StoredIntent, conflicts: Sequence[IntentConflictOut]
) -> Json:
    """The intent as its owner sees it, with the ``conflicts`` it is in, as JSON."""
    return _response(entry, map_id, intent, conflicts, wire_volume_json)


def response_of(
    entry: MapEntry, map_id: str, intent: StoredIntent, conflicts: Sequence[IntentConflictOut]
) -> IntentResponse:
    """:func:`response_json` as its model (its volumes validated once)."""
    return IntentResponse.model_validate(_response(entry, map_id, intent, conflicts, wire_volumes))
