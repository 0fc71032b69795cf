"""An airspace intent as the store keeps it: written as strict JSON, read back strictly.

The document (version 2) is JSON: the owner (the tenant, an API key's name), its F3548 4D
``volumes`` in the map's local metres, heights above ground and UNIX seconds (and
``off_nominal_volumes`` while Nonconforming or Contingent), its ``state``, ``priority``,
``version`` and ``ovn``, and, when it was posted as waypoints, the ``path`` (local metres and
heights, seconds after departure) that the planner flies around as a motion. Writing refuses
any non-finite number; reading accepts only a document whose every field has its type, whose
numbers are finite and whose times never go back. A version 1 document (no ``volumes``:
written before issue 20) is read with volumes made from its path at the default cruise height
(:data:`V1_HEIGHT_M`), version 1, Accepted, priority 0 and the OVN :data:`V1_OVN` (the store
keeps none for it); one without an owner
(written before tenants) belongs to ``anonymous``. Anything else (an older version's entry
with ``NaN`` in it, a newer version's, one written by hand) is
:class:`UnreadableIntentError`, which the caller skips: one bad entry never reaches the planner.

>>> path = IntentPath(0.5, 0.6, (0.0, 30.0), ((0.0, 0.0), (90.0, 0.0)), (30.0, 30.0))
>>> volume = Volume(((0.0, -4.0), (90.0, -4.0), (90.0, 4.0)), None, 25.0, 35.0, 95.0, 165.0)
>>> intent = StoredIntent("a1", "ops", 100.0, 165.0, (volume,), path, ovn="x" * 16)
>>> decode(encode(intent), VolumeSettings()) == intent
True
>>> decode(b'{"intent_id": "a1", "points_m": [[NaN, 0]]}', VolumeSettings())
Traceback (most recent call last):
...
service.flows.intent_json.UnreadableIntentError: not strict JSON (no NaN, no infinities)
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np
import orjson

from planner import Motion, TimedPath
from service.app.api_keys import ANONYMOUS
from service.flows.intent_json import UnreadableIntentError, number_of, volumes_json, volumes_of
from service.flows.intent_paths import IntentPath, path_json, path_of
from service.schemas.utm import OperationalIntentState
from service.store import IntentExtent, IntentRecord
from service.utm import (
    Volume,
    VolumeSettings,
    extent_of,
    reserved_area_time,
    volumes_of_path,
)

__all__ = [
    "V1_HEIGHT_M",
    "V1_OVN",
    "IntentPath",
    "StoredIntent",
    "UnreadableIntentError",
    "decode",
    "encode",
    "record_of",
    "store_ovn",
]

V1_OVN = "version-1-document"  # a version 1 document's OVN: the store keeps none (None)
V1_HEIGHT_M = 30.0  # a version 1 path's height: the default cruise (plans were flat at it)
_EXTENT_SLACK_M = 0.5  # the extent's box is wider than the volumes by this, against rounding
_EXTENT_SLACK_S = 1.0  # and starts this much before them
_LAST_RFC3339_S = 253_402_300_799.0  # 9999-12-31T23:59:59Z: the latest time F3548 can write
_STATES = frozenset(state.value for state in OperationalIntentState)


@dataclass(frozen=True)
class StoredIntent:
    """One accepted intent: its volumes, state and version, and its path if it has one.

    ``owner`` is the tenant that made it; ``departure_at`` (the path's departure, else its
    first volume's start) and ``expires_at`` (its last volume's end) are UNIX seconds.
    ``state`` is an :class:`OperationalIntentState` value; ``ovn`` is :data:`V1_OVN` for a
    version 1 document (it had none); ``reserved_m2s`` the area x time of its airspace (m^2 s).
    """

    intent_id: str
    owner: str
    departure_at: float
    expires_at: float
    volumes: tuple[Volume, ...]
    path: IntentPath | None = None
    state: str = OperationalIntentState.ACCEPTED.value
    priority: int = 0
    version: int = 1
    ovn: str = V1_OVN
    off_nominal_volumes: tuple[Volume, ...] = ()
    reserved_m2s: float = 0.0

    @property
    def arrival_at(self) -> float | None:
        """Arrival at the path's last waypoint, UNIX seconds (None without a path)."""
        return None if self.path is None else self.departure_at + self.path.times_s[-1]

    @property
    def airspace(self) -> tuple[Volume, ...]:
        """The volumes it takes: nominal and off-nominal (a Contingent one has only the latter)."""
        if self.state == OperationalIntentState.CONTINGENT:
            return self.off_nominal_volumes
        return self.volumes + self.off_nominal_volumes

    def motion(self, epoch_s: float, label: str | None = None) -> Motion | None:
        """The path on a clock whose zero is ``epoch_s`` (UNIX), holding until it expires.

        ``label`` is the motion's id (default: the intent's id); None without a path. Its band
        is its volumes' heights, from the lowest floor to the highest ceiling.
        """
        if self.path is None:
            return None
        flown = TimedPath(
            np.asarray(self.path.points_m, dtype=float), np.asarray(self.path.times_s)
        )
        held = flown.shifted(self.departure_at - epoch_s).held_until(self.expires_at - epoch_s)
        ident = self.intent_id if label is None else label
        motion = Motion(ident, self.path.radius_m, self.path.safety_distance_m, held)
        volumes = self.airspace
        if not volumes:
            return motion
        return motion.at_band((min(v.lower_m for v in volumes), max(v.upper_m for v in volumes)))


def encode(intent: StoredIntent) -> bytes:
    """The document to store (``ValueError`` if a number is not finite: never stored)."""
    document = {
        "document_version": 2,
        "intent_id": intent.intent_id,
        "owner": intent.owner,
        "departure_at": intent.departure_at,
        "expires_at": intent.expires_at,
        "state": intent.state,
        "priority": intent.priority,
        "version": intent.version,
        "ovn": intent.ovn,
        "volumes": volumes_json(intent.volumes),
        "off_nominal_volumes": volumes_json(intent.off_nominal_volumes),
        "reserved_m2s": intent.reserved_m2s,
        "path": None if intent.path is None else path_json(intent.path),
    }
    fast = orjson.dumps(document)  # writes NaN and infinities as null, so: none at all, or
    if b"null" not in fast:
        return fast
    return json.dumps(document, allow_nan=False, separators=(",", ":")).encode()  # refuses them


def record_of(intent: StoredIntent) -> IntentRecord:
    """The store's record of an intent: its document, owner, OVN and extent.

    The extent's box and window hold every volume of its airspace (and a slack), so two
    intents whose extents do not overlap have no volumes that meet: the store gives an accept
    only the intents whose extent overlaps.

    >>> volume = Volume(((0.0, 0.0), (9.0, 0.0), (9.0, 4.0)), None, 0.0, 35.0, 100.0, 160.0)
    >>> record_of(StoredIntent("a1", "ops", 100.0, 160.0, (volume,))).extent
    IntentExtent(min_x=-0.5, min_y=-0.5, max_x=9.5, max_y=4.5, starts_at_s=99.0)
    """
    min_x, min_y, max_x, max_y, start_s, _ = extent_of(intent.airspace)
    extent = IntentExtent(
        min_x - _EXTENT_SLACK_M,
        min_y - _EXTENT_SLACK_M,
        max_x + _EXTENT_SLACK_M,
        max_y + _EXTENT_SLACK_M,
        start_s - _EXTENT_SLACK_S,
    )
    document = encode(intent)
    ovn = store_ovn(intent.ovn)
    return IntentRecord(intent.intent_id, intent.expires_at, document, extent, intent.owner, ovn)


def store_ovn(ovn: str) -> str | None:
    """The OVN as the store keeps it: None for :data:`V1_OVN` (a version 1 document's)."""
    return None if ovn == V1_OVN else ovn


def _text(document: dict[str, Any], key: str, default: str | None = None) -> str:
    value = document.get(key, default)
    if not isinstance(value, str) or (not value and default is None):
        raise UnreadableIntentError(f"{key!r} is not a string")
    return value


def _integer(document: dict[str, Any], key: str, default: int) -> int:
    value = document.get(key, default)
    if not isinstance(value, int) or isinstance(value, bool) or abs(value) > 2**53:
        raise UnreadableIntentError(f"{key!r} is not an integer")
    return value


def _version_1(
    document: dict[str, Any], intent_id: str, owner: str, settings: VolumeSettings
) -> StoredIntent:
    """A document written before issue 20: a 2D path, its volumes made from it here."""
    path = path_of(document, V1_HEIGHT_M)
    departure = number_of(document.get("departure_at"), "'departure_at'")
    expires = number_of(document.get("expires_at"), "'expires_at'")
    if expires < departure + path.times_s[-1]:
        raise UnreadableIntentError("it expires before it arrives")
    if expires > _LAST_RFC3339_S:
        raise UnreadableIntentError("it ends after the last time RFC 3339 can write")
    volumes = volumes_of_path(path.flown(departure, expires), settings)
    reserved = reserved_area_time(volumes)
    return StoredIntent(intent_id, owner, departure, expires, volumes, path, reserved_m2s=reserved)


def _version_2(document: dict[str, Any], intent_id: str, owner: str) -> StoredIntent:
    state = _text(document, "state")
    if state not in _STATES:
        raise UnreadableIntentError("'state' is not an F3548 state")
    raw_path = document.get("path")
    intent = StoredIntent(
        intent_id,
        owner,
        number_of(document.get("departure_at"), "'departure_at'"),
        number_of(document.get("expires_at"), "'expires_at'"),
        volumes_of(document.get("volumes"), "'volumes'"),
        None if raw_path is None else path_of(raw_path, None),
        state,
        _integer(document, "priority", 0),
        _integer(document, "version", 1),
        _text(document, "ovn"),
        volumes_of(document.get("off_nominal_volumes", []), "'off_nominal_volumes'"),
        number_of(document.get("reserved_m2s"), "'reserved_m2s'"),
    )
    airspace = intent.airspace
    if not airspace:
        raise UnreadableIntentError("it takes no volumes")
    latest = max(intent.expires_at, *(volume.end_s for volume in airspace))
    if intent.version < 1 or latest > _LAST_RFC3339_S:
        raise UnreadableIntentError("its version or its times are out of range")
    return intent


def decode(data: bytes, settings: VolumeSettings) -> StoredIntent:
    """The intent a stored document holds, or :class:`UnreadableIntentError` saying why not.

    ``settings`` make a version 1 document's volumes from its path.
    """
    try:  # orjson: strict JSON, 4x as fast as json here (a 7 kB document, 0.34 -> 0.08 ms)
        document = orjson.loads(data)
    except orjson.JSONDecodeError as error:  # bad bytes, NaN, a number past a float, too deep
        raise UnreadableIntentError("not strict JSON (no NaN, no infinities)") from error
    if not isinstance(document, dict):
        raise UnreadableIntentError("not a JSON object")
    intent_id = _text(document, "intent_id")
    owner = _text(document, "owner", ANONYMOUS)
    if not owner:
        raise UnreadableIntentError("'owner' is not a string")
    version = document.get("document_version", 1)
    if version == 1:
        return _version_1(document, intent_id, owner, settings)
    if version == 2:
        return _version_2(document, intent_id, owner)
    raise UnreadableIntentError("a document version this service does not know")
