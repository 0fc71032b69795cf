"""Typed answers of fleet planning: each mission's deconflicted plan, and the fleet's figures.

Times: ``departure_at`` is UNIX seconds (the clock every replica shares); a mission's
``departure_s`` is seconds on the fleet's clock, whose zero is the fleet's ``departure_at``; a
waypoint's ``t_s`` (the JSON's ``t``) is seconds after its own mission's departure. Points are in
the map's frame, as in a plan. A fleet asked to ``reserve`` its plans carries each mission's
accepted intent (:class:`~clients.intent_results.Intent`) and the fleet's
:class:`Reservation`: every plan kept as an intent, or none and why.

>>> item = FleetItem.from_json({"index": 0, "id": "east", "departure_s": 2.0, "reached": True,
...     "waypoints": [{"x": 10, "y": 100, "t": 0}, {"x": 190, "y": 100, "t": 36}]})
>>> item.waypoints[-1].t_s, item.intent is None
(36.0, True)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from clients.intent_results import Intent
from clients.problem_results import Problem
from clients.reading import optional_float
from clients.results import Metrics
from clients.waypoints import Waypoint

__all__ = ["FleetItem", "FleetResult", "Reservation"]


def _reservation(data: Mapping[str, Any] | None) -> Reservation | None:
    return None if data is None else Reservation.from_json(data)


def _waypoints(data: Any) -> tuple[Waypoint, ...]:
    return tuple(Waypoint.from_json(w) for w in data or ())


@dataclass(frozen=True)
class FleetItem:
    """One mission's deconflicted plan, or its problem.

    ``method`` says how it was deconflicted: ``solo`` (its solo plan was clear), ``level`` (its
    solo plan at another cruise level), ``time_aware`` (planned around the others' tracks) or
    ``ground_delay`` (its solo path, flown later after a wait at the start) or ``cleared``
    (reserve: planned so that its volumes clear the others', departing later where they must);
    ``cruise_m`` is the height it flies at (its waypoints' ``z_m``); ``delay_s`` and
    ``extra_length_m`` compare it with its solo plan; ``departure_at`` is its departure, UNIX
    seconds; ``intent`` its intent, when the fleet was reserved.
    """

    index: int
    id: str
    departure_s: float
    reached: bool = False
    method: str | None = None
    cruise_m: float | None = None
    status: str | None = None
    waypoints: tuple[Waypoint, ...] = ()
    metrics: Metrics | None = None
    delay_s: float | None = None
    extra_length_m: float | None = None
    departure_at: float | None = None
    error: Problem | None = None
    intent: Intent | None = None

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> FleetItem:
        """Read one entry of a fleet's ``plans``."""
        return cls(
            index=int(data["index"]),
            id=str(data["id"]),
            departure_s=float(data["departure_s"]),
            reached=bool(data.get("reached", False)),
            method=data.get("method"),
            cruise_m=optional_float(data.get("cruise_m")),
            status=data.get("status"),
            waypoints=_waypoints(data.get("waypoints")),
            metrics=Metrics.from_json(data["metrics"]) if data.get("metrics") else None,
            delay_s=optional_float(data.get("delay_s")),
            extra_length_m=optional_float(data.get("extra_length_m")),
            departure_at=optional_float(data.get("departure_at")),
            error=Problem.from_json(data["error"]) if data.get("error") else None,
            intent=Intent.from_json(data["intent"]) if data.get("intent") else None,
        )


@dataclass(frozen=True)
class Reservation:
    """What ``reserve`` did: ``reserved`` every plan as an intent (``intents`` of them), or none.

    ``problem`` says why none was stored: ``intent_conflict`` naming the mission
    (``field``: ``missions[i]``) and the intent met, or the problem of a mission that failed.
    """

    reserved: bool
    intents: int
    problem: Problem | None = None

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Reservation:
        """Read a fleet's ``reservation``."""
        problem = data.get("problem")
        return cls(
            reserved=bool(data["reserved"]),
            intents=int(data["intents"]),
            problem=None if problem is None else Problem.from_json(problem),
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
    reservation: Reservation | None = None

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
            reservation=_reservation(data.get("reservation")),
        )
