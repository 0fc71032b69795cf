"""The calls of fleet planning and airspace intents: their request bodies and how to read them.

Both clients send these :class:`~clients.base.Call` values (``SkyrouteClient.fleet_plan``,
``create_intent``, ``list_intents``, ``delete_intent``). A mission is a :class:`Mission` or a
mapping of the service's fields; an intent's waypoints are :class:`~clients.results.Waypoint`
values (a plan's, as they came) or ``{"x", "y", "t"}`` mappings.

>>> body = fleet_body([Mission("east", (10, 100), (190, 100)),
...     {"id": "west", "start": [190, 100], "goal": [10, 100], "priority": 1}], map_id="demo")
>>> body["missions"][0], body["missions"][1]["priority"]
({'id': 'east', 'start': [10.0, 100.0], 'goal': [190.0, 100.0]}, 1)
>>> intent_body([Waypoint(8, 8, 0), {"x": 58, "y": 8, "t": 12.5}], uav={"radius_m": 0.5})
{'waypoints': [{'x': 8, 'y': 8, 't': 0}, {'x': 58, 'y': 8, 't': 12.5}], 'uav': {'radius_m': 0.5}}
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any
from urllib.parse import quote

from clients.base import Call, Point, answer_json, map_reference, planner_settings, point_json
from clients.fleet_results import Airspace, FleetResult, Intent
from clients.results import Waypoint

__all__ = [
    "airspace_call",
    "Mission",
    "create_intent_call",
    "delete_intent_call",
    "fleet_body",
    "fleet_plan_call",
    "intent_body",
    "list_intents_call",
]


@dataclass(frozen=True)
class Mission:
    """One UAV's trip in a fleet: unique ``id``, ``departure_s`` on the fleet's clock.

    Higher ``priority`` plans first (ties: the order given); ``uav`` holds the service's
    vehicle fields (``radius_m``, ``speed_mps``, ...), its defaults when None.
    """

    id: str
    start: Point
    goal: Point
    departure_s: float = 0.0
    priority: int = 0
    uav: Mapping[str, Any] | None = None

    def to_json(self) -> dict[str, Any]:
        """The mission as the request writes it; only what differs from the defaults."""
        data: dict[str, Any] = {
            "id": self.id,
            "start": point_json(self.start, "start"),
            "goal": point_json(self.goal, "goal"),
        }
        if self.departure_s:
            data["departure_s"] = float(self.departure_s)
        if self.priority:
            data["priority"] = int(self.priority)
        if self.uav:
            data["uav"] = dict(self.uav)
        return data


def fleet_body(
    missions: Iterable[Mission | Mapping[str, Any]],
    *,
    map: Mapping[str, Any] | None = None,
    map_id: str | None = None,
    algorithm: str | None = None,
    planner: Mapping[str, Any] | None = None,
    departure_at: float | None = None,
    avoid_intents: bool | None = None,
) -> dict[str, Any]:
    """The JSON body of ``POST /v1/fleet/plan`` (``departure_at``: UNIX seconds, default now)."""
    body = map_reference(map, map_id)
    body["missions"] = [m.to_json() if isinstance(m, Mission) else dict(m) for m in missions]
    body.update(planner_settings(algorithm, planner))
    if departure_at is not None:
        body["departure_at"] = float(departure_at)
    if avoid_intents is not None:
        body["avoid_intents"] = bool(avoid_intents)
    return body


def intent_body(
    waypoints: Iterable[Waypoint | Mapping[str, Any]],
    *,
    uav: Mapping[str, Any] | None = None,
    departure_at: float | None = None,
) -> dict[str, Any]:
    """The JSON body of ``POST /v1/airspace/{map_id}/intents``."""
    body: dict[str, Any] = {
        "waypoints": [w.to_json() if isinstance(w, Waypoint) else dict(w) for w in waypoints]
    }
    if uav:
        body["uav"] = dict(uav)
    if departure_at is not None:
        body["departure_at"] = float(departure_at)
    return body


def _intents_path(map_id: str) -> str:
    return f"/v1/airspace/{quote(map_id, safe='')}/intents"


def fleet_plan_call(
    missions: Iterable[Mission | Mapping[str, Any]], **options: Any
) -> Call[FleetResult]:
    """``POST /v1/fleet/plan`` (``options``: those of :func:`fleet_body`)."""
    body = fleet_body(missions, **options)
    return Call("POST", "/v1/fleet/plan", lambda r: FleetResult.from_json(answer_json(r)), body)


def create_intent_call(
    map_id: str, waypoints: Iterable[Waypoint | Mapping[str, Any]], **options: Any
) -> Call[Intent]:
    """``POST /v1/airspace/{map_id}/intents``: 409 ``intent_conflict`` names the intent met."""
    body = intent_body(waypoints, **options)
    return Call("POST", _intents_path(map_id), lambda r: Intent.from_json(answer_json(r)), body)


def list_intents_call(map_id: str) -> Call[tuple[Intent, ...]]:
    """``GET /v1/airspace/{map_id}/intents``: the caller's own active intents, ordered by id."""
    return Call("GET", _intents_path(map_id), lambda r: Airspace.from_json(answer_json(r)).intents)


def airspace_call(map_id: str) -> Call[Airspace]:
    """``GET /v1/airspace/{map_id}/intents``: the caller's intents and the others' airspace."""
    return Call("GET", _intents_path(map_id), lambda r: Airspace.from_json(answer_json(r)))


def delete_intent_call(map_id: str, intent_id: str, ovn: str) -> Call[None]:
    """``DELETE /v1/airspace/{map_id}/intents/{intent_id}?ovn=`` (404 ``unknown_intent``)."""
    path = f"{_intents_path(map_id)}/{quote(intent_id, safe='')}?ovn={quote(ovn, safe='')}"
    return Call("DELETE", path, lambda r: None)
