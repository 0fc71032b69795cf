"""The JSON bodies of the plan requests: points, the map reference, the planner's settings.

:class:`PlanOptions` holds what a plan call may say besides its two points (the options of
``client.plan(start, goal, **options)``, also those of the replanning stream and session);
:func:`plan_body` writes only what differs from the service's defaults.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = ["PlanOptions", "Point", "map_reference", "plan_body", "planner_settings", "point_json"]

Point = Sequence[float]


def point_json(value: Point, name: str) -> list[float]:
    """``value`` as two floats; ``name`` says which point a ValueError is about."""
    if len(value) != 2:
        raise ValueError(f"{name} must be two numbers (x, y) or (lon, lat), not {value!r}")
    return [float(value[0]), float(value[1])]


def map_reference(map: Mapping[str, Any] | None, map_id: str | None) -> dict[str, Any]:
    """``{"map": ...}`` or ``{"map_id": ...}``: exactly one of them must be given."""
    if (map is None) == (map_id is None):
        raise ValueError("give exactly one of map= (a map document) and map_id= (a registered id)")
    return {"map": dict(map)} if map is not None else {"map_id": map_id}


def planner_settings(algorithm: str | None, planner: Mapping[str, Any] | None) -> dict[str, Any]:
    """``{"planner": ...}`` with the algorithm in it, or nothing when both are unset."""
    settings = dict(planner or {})
    if algorithm is not None:
        settings["algorithm"] = algorithm
    return {"planner": settings} if settings else {}


@dataclass(frozen=True)
class PlanOptions:
    """A plan call's options: ``map`` or ``map_id`` (one of them), the rest optional.

    ``algorithm`` and ``planner`` (a dict of the service's planner fields), ``compare``
    (baseline names), ``uav`` (a dict), ``moving_obstacles`` (tracks), ``departure_at`` (UNIX
    seconds) and ``authorizations`` (zone ids) for the zones that hold, and the answer's
    ``format``. An unknown option is a TypeError.
    """

    map: Mapping[str, Any] | None = None
    map_id: str | None = None
    algorithm: str | None = None
    compare: Iterable[str] = ()
    uav: Mapping[str, Any] | None = None
    planner: Mapping[str, Any] | None = None
    moving_obstacles: Sequence[Mapping[str, Any]] | None = None
    departure_at: float | None = None
    authorizations: Sequence[str] = ()
    format: str = "json"


def plan_body(start: Point, goal: Point, options: PlanOptions) -> dict[str, Any]:
    """The JSON body of ``POST /v1/plan``; only what differs from the service's defaults.

    >>> plan_body((8, 8), (392, 388), PlanOptions(map_id="demo", compare=["astar"]))
    {'map_id': 'demo', 'start': [8.0, 8.0], 'goal': [392.0, 388.0], 'compare': ['astar']}
    """
    body = map_reference(options.map, options.map_id)
    body.update(start=point_json(start, "start"), goal=point_json(goal, "goal"))
    body.update(planner_settings(options.algorithm, options.planner))
    if options.uav:
        body["uav"] = dict(options.uav)
    if options.compare:
        body["compare"] = list(options.compare)
    if options.moving_obstacles:
        body["moving_obstacles"] = [dict(track) for track in options.moving_obstacles]
    if options.departure_at is not None:
        body["departure_at"] = float(options.departure_at)
    if options.authorizations:
        body["authorizations"] = list(options.authorizations)
    if options.format != "json":
        body["format"] = options.format
    return body
