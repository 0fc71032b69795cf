"""Typed answers of fleet planning: each mission's deconflicted plan, and the fleet's figures.

Times: ``departure_at`` is UNIX seconds (the clock every replica shares); a mission's
``departure_s`` is seconds on the fleet's clock, whose zero is the fleet's ``departure_at``; a
waypoint's ``t_s`` (the JSON's ``t``) is seconds after its own mission's departure. Points are in
the map's frame, as in a plan.

>>> item = FleetItem.from_json({"index": 0, "id": "east", "departure_s": 2.0, "reached": True,
...     "waypoints": [{"x": 10, "y": 100, "t": 0}, {"x": 190, "y": 100, "t": 36}]})
>>> item.waypoints[-1].t_s, item.method is None
(36.0, True)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from clients.results import Metrics, Problem, Waypoint, _optional_float

__all__ = ["FleetItem", "FleetResult"]


def _waypoints(data: Any) -> tuple[Waypoint, ...]:
    return tuple(Waypoint.from_json(w) for w in data or ())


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
