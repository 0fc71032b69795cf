"""Typed answers of fleet planning and airspace intents: frozen dataclasses read from the JSON.

Times: ``departure_at``, ``arrival_at`` and ``expires_at`` are UNIX seconds (the clock every
replica shares); a mission's ``departure_s`` is seconds on the fleet's clock, whose zero is the
fleet's ``departure_at``; a waypoint's ``t_s`` (the JSON's ``t``) is seconds after its own
mission's departure. Points are in the map's frame, as in a plan.

>>> intent = Intent.from_json({"intent_id": "3f2a", "map_id": "demo", "ovn": "Zq3...",
...     "departure_at": 100.0, "arrival_at": 112.5, "expires_at": 142.5, "radius_m": 0.5,
...     "safety_distance_m": 0.6,
...     "waypoints": [{"x": 8, "y": 8, "t": 0}, {"x": 58, "y": 8, "t": 12.5}]})
>>> intent.waypoints[-1], intent.expires_at - intent.arrival_at
(Waypoint(x=58.0, y=8.0, t_s=12.5), 30.0)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from clients.results import Metrics, Problem, Waypoint, _optional_float

__all__ = ["Airspace", "FleetItem", "FleetResult", "Intent", "ReservedAirspace"]


def _waypoints(data: Any) -> tuple[Waypoint, ...]:
    return tuple(Waypoint.from_json(w) for w in data or ())


def _airspace_of(data: Mapping[str, Any]) -> dict[str, Any]:
    """The fields an intent and another key's reserved airspace share: where and when."""
    return {
        "departure_at": float(data["departure_at"]),
        "arrival_at": float(data["arrival_at"]),
        "expires_at": float(data["expires_at"]),
        "radius_m": float(data["radius_m"]),
        "safety_distance_m": float(data["safety_distance_m"]),
        "waypoints": _waypoints(data["waypoints"]),
    }


@dataclass(frozen=True)
class FleetItem:
    """One mission's deconflicted plan, or its problem.

    ``method`` says how it was deconflicted: ``solo`` (its solo plan was clear), ``time_aware``
    (planned around the others' tracks) or ``ground_delay`` (its solo path, flown later after a
    wait at the start); ``delay_s`` and ``extra_length_m`` compare it with its solo plan.
    """

    index: int
    id: str
    departure_s: float
    reached: bool = False
    method: str | None = None
    status: str | None = None
    waypoints: tuple[Waypoint, ...] = ()
    metrics: Metrics | None = None
    delay_s: float | None = None
    extra_length_m: float | None = None
    error: Problem | None = None

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> FleetItem:
        """Read one entry of a fleet's ``plans``."""
        return cls(
            index=int(data["index"]),
            id=str(data["id"]),
            departure_s=float(data["departure_s"]),
            reached=bool(data.get("reached", False)),
            method=data.get("method"),
            status=data.get("status"),
            waypoints=_waypoints(data.get("waypoints")),
            metrics=Metrics.from_json(data["metrics"]) if data.get("metrics") else None,
            delay_s=_optional_float(data.get("delay_s")),
            extra_length_m=_optional_float(data.get("extra_length_m")),
            error=Problem.from_json(data["error"]) if data.get("error") else None,
        )


@dataclass(frozen=True)
class FleetResult:
    """Every mission's outcome in request order, and the fleet's figures.

    ``solo_conflicts`` counts the conflicting pairs among the solo plans (and solo plans and
    intents), ``conflicts`` those among the returned plans and the intents (0, checked exactly).
    """

    map_id: str
    frame: str
    departure_at: float
    planned: int
    failed: int
    makespan_s: float
    solo_conflicts: int
    conflicts: int
    intents_avoided: int
    planning_ms: float
    plans: tuple[FleetItem, ...]

    @property
    def by_id(self) -> dict[str, FleetItem]:
        """The missions' outcomes by mission id."""
        return {item.id: item for item in self.plans}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> FleetResult:
        """Read the answer of ``POST /v1/fleet/plan``."""
        return cls(
            map_id=str(data["map_id"]),
            frame=str(data["frame"]),
            departure_at=float(data["departure_at"]),
            planned=int(data["planned"]),
            failed=int(data["failed"]),
            makespan_s=float(data["makespan_s"]),
            solo_conflicts=int(data["solo_conflicts"]),
            conflicts=int(data["conflicts"]),
            intents_avoided=int(data["intents_avoided"]),
            planning_ms=float(data["planning_ms"]),
            plans=tuple(FleetItem.from_json(item) for item in data["plans"]),
        )


@dataclass(frozen=True)
class Intent:
    """An accepted airspace intent: a 4D path that later plans on its map keep clear of.

    It is active from ``departure_at`` until ``expires_at`` (arrival plus the service's margin).
    """

    intent_id: str
    map_id: str
    ovn: str
    departure_at: float
    arrival_at: float
    expires_at: float
    radius_m: float
    safety_distance_m: float
    waypoints: tuple[Waypoint, ...]

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Intent:
        """Read the answer of ``POST /v1/airspace/{map_id}/intents`` (or one listed intent)."""
        return cls(
            intent_id=str(data["intent_id"]),
            map_id=str(data["map_id"]),
            ovn=str(data["ovn"]),
            **_airspace_of(data),
        )


@dataclass(frozen=True)
class ReservedAirspace:
    """Airspace another tenant's intent takes: where and when, never its id, owner or version."""

    departure_at: float
    arrival_at: float
    expires_at: float
    radius_m: float
    safety_distance_m: float
    waypoints: tuple[Waypoint, ...]

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> ReservedAirspace:
        """Read one item of a listing's ``others``."""
        return cls(**_airspace_of(data))


@dataclass(frozen=True)
class Airspace:
    """A map's active intents as one API key sees them: its own, and the others' airspace.

    >>> airspace = Airspace.from_json({"map_id": "demo", "intents": [], "others": [
    ...     {"departure_at": 100.0, "arrival_at": 112.5, "expires_at": 142.5, "radius_m": 0.5,
    ...      "safety_distance_m": 0.6, "waypoints": [{"x": 8, "y": 8, "t": 0}]}]})
    >>> len(airspace.intents), airspace.others[0].waypoints[0]
    (0, Waypoint(x=8.0, y=8.0, t_s=0.0))
    """

    map_id: str
    intents: tuple[Intent, ...]
    others: tuple[ReservedAirspace, ...]

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Airspace:
        """Read the answer of ``GET /v1/airspace/{map_id}/intents``."""
        return cls(
            map_id=str(data["map_id"]),
            intents=tuple(Intent.from_json(item) for item in data["intents"]),
            others=tuple(ReservedAirspace.from_json(item) for item in data.get("others", ())),
        )
