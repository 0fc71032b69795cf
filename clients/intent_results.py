"""Typed answers of airspace intents: the owner's whole intent, the others' airspace, the lists.

Times: ``departure_at``, ``arrival_at``, ``expires_at`` and a conflict's ``starts_at`` /
``ends_at`` are UNIX seconds (the clock every replica shares); a waypoint's ``t_s`` (the
JSON's ``t``) is seconds after the intent's departure. Waypoints are in the map's frame, as in
a plan, with ``z_m`` their height above the map's ground. ``volumes`` and
``operational_intent`` are ASTM F3548 (:mod:`clients.utm`); an intent sent as ``extents`` has
no path (``waypoints`` empty; ``arrival_at``, ``radius_m`` and ``safety_distance_m`` None),
and on a map without a georeference the F3548 parts are None.

>>> intent = Intent.from_json({"intent_id": "3f2a", "map_id": "demo", "ovn": "Zq3",
...     "version": 1, "state": "Accepted", "priority": 0, "departure_at": 100.0,
...     "arrival_at": 112.5, "expires_at": 142.5, "radius_m": 0.5, "safety_distance_m": 0.6,
...     "waypoints": [{"x": 8, "y": 8, "z": 30, "t": 0}, {"x": 58, "y": 8, "z": 30, "t": 12.5}],
...     "volumes": None, "reserved_area_time_m2s": 1.0e4, "conflicts": [],
...     "operational_intent": None})
>>> intent.waypoints[-1], intent.state, intent.expires_at - intent.arrival_at
(Waypoint(x=58.0, y=8.0, t_s=12.5, z_m=30.0), <State.ACCEPTED: 'Accepted'>, 30.0)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from clients.reading import optional_float
from clients.utm import OperationalIntent, State, Volume4D, volumes_of
from clients.waypoints import Waypoint

__all__ = ["Airspace", "Intent", "IntentConflict", "ReservedAirspace"]


def _where_and_when(data: Mapping[str, Any]) -> dict[str, Any]:
    """The fields an intent and another tenant's reserved airspace share."""
    return {
        "departure_at": float(data["departure_at"]),
        "arrival_at": optional_float(data.get("arrival_at")),
        "expires_at": float(data["expires_at"]),
        "radius_m": optional_float(data.get("radius_m")),
        "safety_distance_m": optional_float(data.get("safety_distance_m")),
        "waypoints": tuple(Waypoint.from_json(w) for w in data.get("waypoints") or ()),
        "state": State(data.get("state", State.ACCEPTED)),
        "priority": int(data.get("priority", 0)),
        "volumes": volumes_of(data.get("volumes")),
    }


@dataclass(frozen=True)
class IntentConflict:
    """An active intent of equal or higher priority whose volumes meet this one's.

    ``intent_id`` is None when it is another tenant's.
    """

    intent_id: str | None
    priority: int
    starts_at: float
    ends_at: float

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> IntentConflict:
        """Read one entry of an intent's ``conflicts``."""
        return cls(
            intent_id=data.get("intent_id"),
            priority=int(data["priority"]),
            starts_at=float(data["starts_at"]),
            ends_at=float(data["ends_at"]),
        )


@dataclass(frozen=True)
class ReservedAirspace:
    """Airspace another tenant's intent takes: where and when, never its id, owner or version."""

    departure_at: float
    arrival_at: float | None
    expires_at: float
    radius_m: float | None
    safety_distance_m: float | None
    waypoints: tuple[Waypoint, ...]
    state: State
    priority: int
    volumes: tuple[Volume4D, ...] | None

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> ReservedAirspace:
        """Read one item of a listing's ``others``."""
        return cls(**_where_and_when(data))


@dataclass(frozen=True)
class Intent:
    """An accepted intent as its owner sees it: id, ``ovn`` and ``version``, F3548 parts.

    It is active from ``departure_at`` until ``expires_at`` (its last volume's end). Change
    it (:meth:`~clients.SkyrouteClient.update_intent`) or delete it with its current ``ovn``.
    ``conflicts`` are the intents of equal or higher priority its volumes meet (one accepted
    over it, or met while it was not checked: Nonconforming, Contingent).
    """

    intent_id: str
    map_id: str
    ovn: str
    version: int
    departure_at: float
    arrival_at: float | None
    expires_at: float
    radius_m: float | None
    safety_distance_m: float | None
    waypoints: tuple[Waypoint, ...]
    state: State
    priority: int
    volumes: tuple[Volume4D, ...] | None
    reserved_area_time_m2s: float = 0.0
    conflicts: tuple[IntentConflict, ...] = ()
    operational_intent: OperationalIntent | None = None

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Intent:
        """Read the answer of ``POST``, ``GET`` or ``PUT`` of an intent (or a listed one)."""
        operational = data.get("operational_intent")
        return cls(
            intent_id=str(data["intent_id"]),
            map_id=str(data["map_id"]),
            ovn=str(data["ovn"]),
            version=int(data.get("version", 1)),
            reserved_area_time_m2s=float(data.get("reserved_area_time_m2s") or 0.0),
            conflicts=tuple(IntentConflict.from_json(c) for c in data.get("conflicts") or ()),
            operational_intent=None
            if operational is None
            else OperationalIntent.from_json(operational),
            **_where_and_when(data),
        )


@dataclass(frozen=True)
class Airspace:
    """Intents of a map as one API key sees them: its own in full, the others' airspace.

    >>> airspace = Airspace.from_json({"map_id": "demo", "intents": [], "others": [
    ...     {"departure_at": 100.0, "arrival_at": None, "expires_at": 142.5, "radius_m": None,
    ...      "safety_distance_m": None, "waypoints": None, "state": "Activated",
    ...      "priority": 1, "volumes": []}]})
    >>> len(airspace.intents), airspace.others[0].waypoints, airspace.others[0].state.value
    (0, (), 'Activated')
    """

    map_id: str
    intents: tuple[Intent, ...]
    others: tuple[ReservedAirspace, ...]

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Airspace:
        """Read the answer of ``GET .../intents`` or ``POST .../intents/query``."""
        return cls(
            map_id=str(data["map_id"]),
            intents=tuple(Intent.from_json(item) for item in data["intents"]),
            others=tuple(ReservedAirspace.from_json(item) for item in data.get("others", ())),
        )
