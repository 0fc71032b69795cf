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
(Waypoint(x=3.0, y=4.0, t_s=1.25, z_m=None), 5.0, ((0.0, 0.0), (3.0, 4.0)))
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, fields
from types import MappingProxyType
from typing import Any

from clients.utm import Volume4D, volumes_of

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
class Suggestion:
    """A refused intent's way out (409 ``intent_conflict``): the intent to post instead.

    ``body`` is the intent as the service wrote it (waypoints with ``z``, ``departure_at``,
    ``uav``, ``state``, ``priority``): posted at once (:meth:`SkyrouteClient.post_suggestion
    <clients.SkyrouteClient.post_suggestion>`) it is accepted unless the airspace changed
    meanwhile. ``extents`` are the F3548 volumes it makes (None on a map without a
    georeference); ``later_s`` is how much later than the refused intent it arrives.

    >>> s = Suggestion.from_json({"body": {"waypoints": [{"x": 1, "y": 2, "z": 30, "t": 0}],
    ...     "departure_at": 100.0}, "extents": None, "reserved_area_time_m2s": 5.0,
    ...     "arrival_at": 160.0, "later_s": 12.0, "planning_ms": 40.0})
    >>> s.waypoints, s.departure_at, s.later_s
    ((Waypoint(x=1.0, y=2.0, t_s=0.0, z_m=30.0),), 100.0, 12.0)
    """

    body: Mapping[str, Any]
    extents: tuple[Volume4D, ...] | None
    reserved_area_time_m2s: float
    arrival_at: float
    later_s: float
    planning_ms: float = 0.0

    @property
    def waypoints(self) -> tuple[Waypoint, ...]:
        """The suggested path (its body's waypoints), ``t_s`` after its departure."""
        return tuple(Waypoint.from_json(w) for w in self.body.get("waypoints") or ())

    @property
    def departure_at(self) -> float | None:
        """Its departure, UNIX seconds (its body's)."""
        return _optional_float(self.body.get("departure_at"))

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Suggestion:
        """Read a problem's ``suggestion``."""
        return cls(
            body=_frozen(data["body"]),
            extents=volumes_of(data.get("extents")),
            reserved_area_time_m2s=float(data.get("reserved_area_time_m2s") or 0.0),
            arrival_at=float(data["arrival_at"]),
            later_s=float(data["later_s"]),
            planning_ms=float(data.get("planning_ms") or 0.0),
        )


@dataclass(frozen=True)
class Problem:
    """A problem answer (RFC 9457) with the service's stable ``code``.

    The airspace's problems carry more: ``intent_conflict`` the UNIX time the two intents meet
    (``conflict_at``) and a ``suggestion`` (or, when there is none, ``suggestion_reason``);
    ``stale_ovn`` the intent's ``current_version``.
    """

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
    conflict_at: float | None = None
    current_version: int | None = None
    suggestion: Suggestion | None = None
    suggestion_reason: str | None = None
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
        suggestion = data.get("suggestion")
        version = data.get("current_version")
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
            conflict_at=_optional_float(data.get("conflict_at")),
            current_version=None if version is None else int(version),
            suggestion=None if suggestion is None else Suggestion.from_json(suggestion),
            suggestion_reason=data.get("suggestion_reason"),
            errors=errors,
            extra=_frozen({k: v for k, v in data.items() if k not in known}),
            raw=_frozen(data),
        )


@dataclass(frozen=True)
class Waypoint:
    """A point of the path, its arrival time ``t_s`` (seconds after departure), its height.

    The JSON member ``t`` is the attribute ``t_s`` here, and ``z`` is ``z_m`` (metres above
    the map's ground; None where the answer gives none: a flat plan), named with their units
    like every figure of the client; :meth:`from_json` and :meth:`to_json` map one to the other.

    >>> waypoint = Waypoint.from_json({"x": 3, "y": 4, "t": 1.25})
    >>> waypoint.t_s, waypoint.to_json(), Waypoint(3, 4, 1.25, 30).to_json()
    (1.25, {'x': 3.0, 'y': 4.0, 't': 1.25}, {'x': 3, 'y': 4, 't': 1.25, 'z': 30})
    """

    x: float
    y: float
    t_s: float
    z_m: float | None = None

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Waypoint:
        """Read ``{"x", "y", "t"}`` and its ``z`` if it has one."""
        return cls(
            float(data["x"]), float(data["y"]), float(data["t"]), _optional_float(data.get("z"))
        )

    def to_json(self) -> dict[str, float]:
        """``{"x", "y", "t"}`` (and ``z`` when known), as the service writes and reads it."""
        data = {"x": self.x, "y": self.y, "t": self.t_s}
        if self.z_m is not None:
            data["z"] = self.z_m
        return data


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
