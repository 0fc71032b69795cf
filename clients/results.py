"""Typed answers of the planning calls: a plan, its metrics and baselines, a batch's outcomes.

Frozen dataclasses read from the service's JSON, units in the names. The waypoints they hold
are :class:`~clients.waypoints.Waypoint` values and their problems
:class:`~clients.problem_results.Problem` values; both are importable from here too. Points
are in the frame of the map they belong to: ``x``, ``y`` in metres on a local map, longitude
and latitude in degrees on a GeoJSON map (``frame == "wgs84"``). Times are seconds after
departure (the JSON's ``t`` is :attr:`Waypoint.t_s`). Figures the client does not know yet (a
newer service) are kept in ``extra``.

>>> plan = Plan.from_json({"map_id": "demo", "frame": "local", "algorithm": "astar",
...     "status": "reached", "reached": True,
...     "waypoints": [{"x": 0, "y": 0, "t": 0}, {"x": 3, "y": 4, "t": 1.25}],
...     "metrics": {"length_m": 5.0, "min_clearance_m": 2.0, "waypoint_count": 2}})
>>> plan.waypoints[-1], plan.metrics.length_m, plan.points
(Waypoint(x=3.0, y=4.0, t_s=1.25, z_m=None), 5.0, ((0.0, 0.0), (3.0, 4.0)))
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

from clients.problem_results import FieldError, Problem, Suggestion
from clients.reading import frozen, optional_float
from clients.waypoints import Waypoint

__all__ = [
    "Baseline",
    "BatchItem",
    "BatchResult",
    "FieldError",
    "Metrics",
    "Plan",
    "Problem",
    "Suggestion",
    "Waypoint",
]


@dataclass(frozen=True)
class Metrics:
    """Figures of a path, measured by the service on the final polyline.

    For a plan at a level the clearance figures are in 3D, over the flown path with its
    vertical legs; ``extra`` holds the level's own figures as the service names them
    (``min_clearance_horizontal_m``, ``nearest_obstacle``, ``cruise_m``, ...).
    """

    length_m: float
    min_clearance_m: float | None = None
    mean_clearance_m: float | None = None
    danger_share: float = 0.0
    waypoint_count: int = 0
    max_turn_deg: float = 0.0
    flight_time_s: float = 0.0
    planning_ms: float = 0.0
    expanded_nodes: int = 0
    detours_tried: int = 0
    detours_kept: int = 0
    extra: Mapping[str, Any] = dataclasses.field(default_factory=dict)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Metrics:
        """Read the metrics object; figures this class does not name go to ``extra``."""
        counts = {"waypoint_count", "expanded_nodes", "detours_tried", "detours_kept"}
        measures = {"danger_share", "max_turn_deg", "flight_time_s", "planning_ms"}
        values: dict[str, Any] = {"length_m": float(data["length_m"])}
        for name in ("min_clearance_m", "mean_clearance_m"):
            values[name] = optional_float(data.get(name))
        values.update({name: int(data[name]) for name in counts if name in data})
        values.update({name: float(data[name]) for name in measures if name in data})
        known = counts | measures | {"length_m", "min_clearance_m", "mean_clearance_m"}
        values["extra"] = frozen({k: v for k, v in data.items() if k not in known})
        return cls(**values)

    def to_json(self) -> dict[str, Any]:
        """The metrics object as the service writes it."""
        data = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "extra"}
        return {**data, **self.extra}


@dataclass(frozen=True)
class Baseline:
    """A baseline algorithm's outcome on the same problem: its metrics, or its problem."""

    algorithm: str
    reached: bool
    status: str | None = None
    metrics: Metrics | None = None
    error: Problem | None = None

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Baseline:
        """Read one entry of ``baselines``."""
        return cls(
            algorithm=str(data["algorithm"]),
            reached=bool(data.get("reached", False)),
            status=data.get("status"),
            metrics=Metrics.from_json(data["metrics"]) if data.get("metrics") else None,
            error=Problem.from_json(data["error"]) if data.get("error") else None,
        )


@dataclass(frozen=True)
class Plan:
    """A plan: timed waypoints in the map's frame, its metrics, and the compared baselines."""

    map_id: str
    frame: str
    algorithm: str
    status: str
    reached: bool
    waypoints: tuple[Waypoint, ...]
    metrics: Metrics
    baselines: Mapping[str, Baseline] = dataclasses.field(default_factory=dict)
    extra: Mapping[str, Any] = dataclasses.field(default_factory=dict)

    @property
    def points(self) -> tuple[tuple[float, float], ...]:
        """The path's ``(x, y)`` points, without times."""
        return tuple((w.x, w.y) for w in self.waypoints)

    def to_json(self) -> dict[str, Any]:
        """The plan as the service's JSON answer (what :meth:`from_json` reads)."""
        return {
            "map_id": self.map_id,
            "frame": self.frame,
            "algorithm": self.algorithm,
            "status": self.status,
            "reached": self.reached,
            "waypoints": [w.to_json() for w in self.waypoints],
            "metrics": self.metrics.to_json(),
            "baselines": {
                name: {
                    "algorithm": b.algorithm,
                    "status": b.status,
                    "reached": b.reached,
                    "metrics": b.metrics.to_json() if b.metrics else None,
                    "error": dict(b.error.raw) if b.error else None,
                }
                for name, b in self.baselines.items()
            },
            **self.extra,
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Plan:
        """Read the JSON answer of ``POST /v1/plan``."""
        known = {f.name for f in fields(cls)}
        return cls(
            map_id=str(data["map_id"]),
            frame=str(data["frame"]),
            algorithm=str(data["algorithm"]),
            status=str(data["status"]),
            reached=bool(data["reached"]),
            waypoints=tuple(Waypoint.from_json(w) for w in data["waypoints"]),
            metrics=Metrics.from_json(data["metrics"]),
            baselines=frozen(
                {name: Baseline.from_json(b) for name, b in (data.get("baselines") or {}).items()}
            ),
            extra=frozen({k: v for k, v in data.items() if k not in known}),
        )


@dataclass(frozen=True)
class BatchItem:
    """One pair's outcome in a batch: its plan (waypoints and metrics) or its problem."""

    index: int
    id: str | None
    reached: bool
    status: str | None = None
    waypoints: tuple[Waypoint, ...] = ()
    metrics: Metrics | None = None
    error: Problem | None = None

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> BatchItem:
        """Read one entry of a batch's ``results``."""
        return cls(
            index=int(data["index"]),
            id=data.get("id"),
            reached=bool(data.get("reached", False)),
            status=data.get("status"),
            waypoints=tuple(Waypoint.from_json(w) for w in data.get("waypoints") or ()),
            metrics=Metrics.from_json(data["metrics"]) if data.get("metrics") else None,
            error=Problem.from_json(data["error"]) if data.get("error") else None,
        )


@dataclass(frozen=True)
class BatchResult:
    """The outcomes of a batch, in the order of the pairs."""

    map_id: str
    frame: str
    succeeded: int
    failed: int
    results: tuple[BatchItem, ...]

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> BatchResult:
        """Read the answer of ``POST /v1/plan/batch``."""
        return cls(
            map_id=str(data["map_id"]),
            frame=str(data["frame"]),
            succeeded=int(data["succeeded"]),
            failed=int(data["failed"]),
            results=tuple(BatchItem.from_json(item) for item in data["results"]),
        )
