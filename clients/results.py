"""Typed answers of the service: frozen dataclasses read from its JSON, units in the names.

Points are in the frame of the map they belong to: ``x``, ``y`` in metres on a local map,
longitude and latitude in degrees on a GeoJSON map (``frame == "wgs84"``). Times are seconds
after departure (the JSON's ``t`` is :attr:`Waypoint.t_s`). Figures the client does not know yet
(a newer service) are kept in ``extra``.

>>> plan = Plan.from_json({"map_id": "demo", "frame": "local", "algorithm": "astar",
...     "status": "reached", "reached": True,
...     "waypoints": [{"x": 0, "y": 0, "t": 0}, {"x": 3, "y": 4, "t": 1.25}],
...     "metrics": {"length_m": 5.0, "min_clearance_m": 2.0, "waypoint_count": 2}})
>>> plan.waypoints[-1], plan.metrics.length_m, plan.points
(Waypoint(x=3.0, y=4.0, t_s=1.25), 5.0, ((0.0, 0.0), (3.0, 4.0)))
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, fields
from types import MappingProxyType
from typing import Any

__all__ = [
    "Baseline",
    "BatchItem",
    "BatchResult",
    "FieldError",
    "Metrics",
    "Plan",
    "Problem",
    "Waypoint",
]


def _frozen(mapping: Mapping[str, Any]) -> Mapping[str, Any]:
    return MappingProxyType(dict(mapping))


def _optional_float(value: Any) -> float | None:
    return None if value is None else float(value)


@dataclass(frozen=True)
class FieldError:
    """One validation failure: where (a path into the request body), what, and its kind."""

    field: str
    message: str
    type: str


@dataclass(frozen=True)
class Problem:
    """A problem answer (RFC 9457) with the service's stable ``code``."""

    status: int
    code: str
    title: str = ""
    detail: str = ""
    type: str = ""
    field: str | None = None
    instance: str | None = None
    obstacle_id: str | None = None
    intent_id: str | None = None
    time_s: float | None = None
    errors: tuple[FieldError, ...] = ()
    extra: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    raw: Mapping[str, Any] = dataclasses.field(default_factory=dict, repr=False)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Problem:
        """Read a problem+json body; unknown members go to ``extra``."""
        known = {f.name for f in fields(cls)}
        errors = tuple(
            FieldError(str(e.get("field", "")), str(e.get("message", "")), str(e.get("type", "")))
            for e in data.get("errors") or ()
        )
        return cls(
            status=int(data.get("status", 0)),
            code=str(data.get("code", "unknown")),
            title=str(data.get("title", "")),
            detail=str(data.get("detail", "")),
            type=str(data.get("type", "")),
            field=data.get("field"),
            instance=data.get("instance"),
            obstacle_id=data.get("obstacle_id"),
            intent_id=data.get("intent_id"),
            time_s=_optional_float(data.get("time_s")),
            errors=errors,
            extra=_frozen({k: v for k, v in data.items() if k not in known}),
            raw=_frozen(data),
        )


@dataclass(frozen=True)
class Waypoint:
    """A point of the path and its arrival time ``t_s`` (seconds after departure).

    The JSON member ``t`` is the attribute ``t_s`` here, named with its unit like every
    figure of the client; :meth:`from_json` and :meth:`to_json` map one to the other.

    >>> waypoint = Waypoint.from_json({"x": 3, "y": 4, "t": 1.25})
    >>> waypoint.t_s, waypoint.to_json()
    (1.25, {'x': 3.0, 'y': 4.0, 't': 1.25})
    """

    x: float
    y: float
    t_s: float

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Waypoint:
        """Read ``{"x", "y", "t"}``."""
        return cls(float(data["x"]), float(data["y"]), float(data["t"]))

    def to_json(self) -> dict[str, float]:
        """``{"x", "y", "t"}``, as the service writes it and reads it (an intent's waypoints)."""
        return {"x": self.x, "y": self.y, "t": self.t_s}


@dataclass(frozen=True)
class Metrics:
    """Figures of a path, measured by the service on the final polyline."""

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
            values[name] = _optional_float(data.get(name))
        values.update({name: int(data[name]) for name in counts if name in data})
        values.update({name: float(data[name]) for name in measures if name in data})
        known = counts | measures | {"length_m", "min_clearance_m", "mean_clearance_m"}
        values["extra"] = _frozen({k: v for k, v in data.items() if k not in known})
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
            baselines=_frozen(
                {name: Baseline.from_json(b) for name, b in (data.get("baselines") or {}).items()}
            ),
            extra=_frozen({k: v for k, v in data.items() if k not in known}),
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
