"""Typed answers about registered maps: a map's summary, and its document with the content.

>>> summary = MapSummary.from_json({"map_id": "demo", "frame": "local",
...     "bounds_m": [0, 0, 100, 100], "grid": {"rows": 100, "cols": 100, "resolution_m": 1.0},
...     "obstacle_count": 3, "vertex_count": 12, "build_ms": 4.5})
>>> summary.grid_rows, summary.origin_lonlat, summary.created
(100, None, False)
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

__all__ = ["MapDocument", "MapSummary"]


@dataclass(frozen=True)
class MapSummary:
    """A registered map: its id and what the service built from it (``created``: built now)."""

    map_id: str
    frame: str
    bounds_m: tuple[float, float, float, float]
    grid_rows: int
    grid_cols: int
    resolution_m: float
    obstacle_count: int
    vertex_count: int
    build_ms: float
    origin_lonlat: tuple[float, float] | None = None
    created: bool = False

    @classmethod
    def from_json(cls, data: Mapping[str, Any], *, created: bool = False) -> MapSummary:
        """Read the answer of ``POST /v1/maps`` (or the summary part of ``GET``)."""
        origin = data.get("origin")
        min_x, min_y, max_x, max_y = (float(v) for v in data["bounds_m"])
        return cls(
            map_id=str(data["map_id"]),
            frame=str(data["frame"]),
            bounds_m=(min_x, min_y, max_x, max_y),
            grid_rows=int(data["grid"]["rows"]),
            grid_cols=int(data["grid"]["cols"]),
            resolution_m=float(data["grid"]["resolution_m"]),
            obstacle_count=int(data["obstacle_count"]),
            vertex_count=int(data["vertex_count"]),
            build_ms=float(data["build_ms"]),
            origin_lonlat=(float(origin["lon"]), float(origin["lat"])) if origin else None,
            created=created,
        )


@dataclass(frozen=True)
class MapDocument:
    """A registered map's summary and its canonical content (local map or GeoJSON)."""

    summary: MapSummary
    map: Mapping[str, Any] = dataclasses.field(default_factory=dict)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> MapDocument:
        """Read the answer of ``GET /v1/maps/{map_id}``."""
        return cls(MapSummary.from_json(data), data["map"])
