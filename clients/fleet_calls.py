"""The call of fleet planning: its request body and how to read its answer.

Both clients send this :class:`~clients.base.Call` (``SkyrouteClient.fleet_plan``). A mission
is a :class:`Mission` or a mapping of the service's fields. The intents' calls are
:mod:`clients.intent_calls`.

>>> body = fleet_body([Mission("east", (10, 100), (190, 100)),
...     {"id": "west", "start": [190, 100], "goal": [10, 100], "priority": 1}], map_id="demo")
>>> body["missions"][0], body["missions"][1]["priority"]
({'id': 'east', 'start': [10.0, 100.0], 'goal': [190.0, 100.0]}, 1)
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from clients.base import Call, Point, answer_json, map_reference, planner_settings, point_json
from clients.fleet_results import FleetResult

__all__ = ["Mission", "fleet_body", "fleet_plan_call"]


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
    reserve: bool | None = None,
) -> dict[str, Any]:
    """The JSON body of ``POST /v1/fleet/plan`` (``departure_at``: UNIX seconds, default now).

    ``reserve``: keep every plan as an airspace intent, or none (atomically).
    """
    body = map_reference(map, map_id)
    body["missions"] = [m.to_json() if isinstance(m, Mission) else dict(m) for m in missions]
    body.update(planner_settings(algorithm, planner))
    if departure_at is not None:
        body["departure_at"] = float(departure_at)
    if avoid_intents is not None:
        body["avoid_intents"] = bool(avoid_intents)
    if reserve is not None:
        body["reserve"] = bool(reserve)
    return body


def fleet_plan_call(
    missions: Iterable[Mission | Mapping[str, Any]], **options: Any
) -> Call[FleetResult]:
    """``POST /v1/fleet/plan`` (``options``: those of :func:`fleet_body`)."""
    body = fleet_body(missions, **options)
    return Call("POST", "/v1/fleet/plan", lambda r: FleetResult.from_json(answer_json(r)), body)
