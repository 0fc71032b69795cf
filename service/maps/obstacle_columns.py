"""A local map's obstacles column by column: what the planner's obstacles are made from.

A map read back from the state store is validated into a model of some hundred bytes a vertex.
Had its obstacles been made while that model lived, the objects they keep would have filled the
holes of the model's memory, and the allocator could give little of it back once the model was
dropped (for a city, as much again as the city itself holds). So the obstacles are first read
into a few arrays (:func:`obstacle_columns`), the model is dropped, and only then are they made
(:func:`obstacles_of`), in fresh memory. ``BENCHMARKS.md`` section 8 measures what a worker
keeps.

>>> from service.schemas import LocalMap
>>> local = LocalMap.model_validate({"bounds": [0, 0, 10, 10], "obstacles": [
...     {"id": "a", "polygon": [[1, 1], [3, 1], [3, 3]], "height_m": 20},
...     {"kind": "no_fly", "polygon": [[5, 5], [8, 5], [8, 8]], "floor_m": 10}]})
>>> [(o.id, o.kind.value, o.base_m, o.top_m) for o in obstacles_of(obstacle_columns(local), 0.0)]
[('a', 'building', 0.0, 20.0), ('1', 'no_fly', 10.0, inf)]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

from planner import ActivePeriod, InvalidMapError, Obstacle, ObstacleKind, read_periods
from service.schemas import LocalMap, ObstacleIn

__all__ = ["ObstacleColumns", "obstacle_columns", "obstacles_of"]

_KINDS = tuple(ObstacleKind)
_CODES = {kind.value: code for code, kind in enumerate(_KINDS)}


@dataclass(frozen=True)
class ObstacleColumns:
    """Every obstacle of a local map, by column: no object an obstacle.

    ``names`` are every name end to end, each ending at its ``name_ends``; ``counts`` are the
    outlines' vertices (``vertices`` holds them all, in order); ``tops`` are NaN where a
    building has none (the map's default holds); holes and active periods are kept for the few
    obstacles that have them, by index.
    """

    names: str
    name_ends: np.ndarray
    counts: np.ndarray
    vertices: np.ndarray
    kinds: np.ndarray
    bases: np.ndarray
    tops: np.ndarray
    weights: np.ndarray
    holes: dict[int, list[list[tuple[float, float]]]]
    periods: dict[int, tuple[ActivePeriod, ...]]

    @property
    def vertex_count(self) -> int:
        """Every vertex: the outlines' and the holes'."""
        in_holes = sum(len(ring) for rings in self.holes.values() for ring in rings)
        return int(self.counts.sum()) + in_holes


def obstacle_columns(map_in: LocalMap) -> ObstacleColumns:
    """The map's obstacles read into columns (the model may be dropped after)."""
    items = map_in.obstacles
    names = [item.id or str(index) for index, item in enumerate(items)]
    heights = np.array([_heights(item) for item in items], dtype=float).reshape(-1, 2)
    flat = [point for item in items for point in item.polygon]
    return ObstacleColumns(
        "".join(names),
        np.cumsum([len(name) for name in names], dtype=np.int64),
        np.array([len(item.polygon) for item in items], dtype=np.int64),
        np.array(flat, dtype=float).reshape(-1, 2),
        np.array([_CODES[item.kind] for item in items], dtype=np.int8),
        heights[:, 0],
        heights[:, 1],
        np.array([item.weight or 0.0 for item in items], dtype=float),
        {i: _holes(item) for i, item in enumerate(items) if item.holes},
        {i: _periods(item, names[i]) for i, item in enumerate(items) if item.active is not None},
    )


def _holes(item: ObstacleIn) -> list[list[tuple[float, float]]]:
    return [[(float(x), float(y)) for x, y in hole] for hole in item.holes]


def _heights(item: ObstacleIn) -> tuple[float, float]:
    """``(base_m, top_m)``: a building's underside and roof, a zone's floor and ceiling.

    A building without a roof (NaN here) takes the map's default height, a zone without a
    ceiling none.
    """
    if item.kind != "building":
        return item.floor_m or 0.0, item.ceiling_m or math.inf
    return item.min_height_m or 0.0, item.height_m or math.nan


def _periods(item: ObstacleIn, name: str) -> tuple[ActivePeriod, ...]:
    """A zone's active periods, read by the planner's one rule."""
    return read_periods([period.model_dump() for period in item.active or ()], name)


def obstacles_of(columns: ObstacleColumns, default_top_m: float) -> list[Obstacle]:
    """The planner's obstacles; those without holes are made in one vectorised call.

    ``default_top_m`` is the height of a building that gives none (inf: a wall).
    """
    ends = columns.name_ends.tolist()
    names = [columns.names[a:b] for a, b in zip([0, *ends[:-1]], ends, strict=True)] if ends else []
    polygons = _polygons(columns, names)
    tops = np.where(np.isnan(columns.tops), default_top_m, columns.tops).tolist()
    return [
        Obstacle(
            name,
            polygon,
            _KINDS[code],
            base,
            top,
            columns.periods.get(index, ()),
            weight=weight,
        )
        for index, (name, polygon, code, base, top, weight) in enumerate(
            zip(
                names,
                polygons,
                columns.kinds.tolist(),
                columns.bases.tolist(),
                tops,
                columns.weights.tolist(),
                strict=True,
            )
        )
    ]


def _polygons(columns: ObstacleColumns, names: list[str]) -> list[shapely.Geometry]:
    """Each obstacle's polygon: the plain ones from the vertex array at once, then the holed."""
    count = len(columns.counts)
    plain = np.ones(count, dtype=bool)
    plain[list(columns.holes)] = False
    polygons: list[shapely.Geometry] = [None] * count
    if plain.any():  # one array of every vertex: no array an obstacle
        keep = np.repeat(plain, columns.counts)
        owners = np.repeat(np.arange(int(plain.sum())), columns.counts[plain])
        rings = shapely.linearrings(columns.vertices[keep], indices=owners)
        made = shapely.polygons(rings)
        for at, polygon in zip(np.flatnonzero(plain).tolist(), made, strict=True):
            polygons[at] = polygon
    ends = np.cumsum(columns.counts)
    for index, holes in columns.holes.items():
        outline = columns.vertices[ends[index] - columns.counts[index] : ends[index]]
        try:
            polygons[index] = shapely.Polygon(outline, holes)
        except (ValueError, shapely.errors.GEOSException) as error:
            raise InvalidMapError(
                f"obstacle {names[index]!r} is not a valid polygon", obstacle_id=names[index]
            ) from error
    return polygons
