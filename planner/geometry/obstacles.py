"""Obstacles as the planner takes them: polygons checked, repaired, named, with their heights.

Anything obstacle-like (an :class:`~planner.core.types.Obstacle`, a shapely geometry, a ring of
points) becomes an ``Obstacle`` of valid polygons, or :class:`InvalidMapError` naming it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import replace
from typing import TypeAlias

import numpy as np
import shapely

from planner.core.errors import InvalidMapError
from planner.core.types import Obstacle, ObstacleKind

__all__ = ["MAX_SOFT_WEIGHT", "ObstacleLike", "as_obstacles", "check_heights", "check_weight"]

MAX_SOFT_WEIGHT = 1e6  # a soft zone's weight at most: far beyond any detour, finite in float32
ObstacleLike: TypeAlias = Obstacle | shapely.Geometry | Sequence[Sequence[float]]


def _check_holes(geometry: shapely.Geometry, obstacle_id: str) -> None:
    """Refuse a polygon whose hole lies (partly) outside its exterior: it is no courtyard."""
    for part in shapely.get_parts(geometry):
        if not isinstance(part, shapely.Polygon) or not part.interiors:
            continue
        shell = shapely.Polygon(part.exterior)
        for index, ring in enumerate(part.interiors):
            if not shell.covers(shapely.Polygon(ring)):
                raise InvalidMapError(
                    f"obstacle {obstacle_id!r}: hole {index} lies outside its polygon "
                    "(a hole must be inside the exterior ring)",
                    obstacle_id=obstacle_id,
                )


def _repaired(geometry: shapely.Geometry, obstacle_id: str) -> shapely.Geometry:
    """Return the polygonal part of a geometry, repaired with ``make_valid`` if needed.

    A hole outside its exterior is refused rather than repaired into an obstacle of its own.
    """
    if geometry.is_empty:
        raise InvalidMapError(f"obstacle {obstacle_id!r} is empty", obstacle_id=obstacle_id)
    coords = shapely.get_coordinates(geometry)
    if not np.isfinite(coords).all():
        raise InvalidMapError(
            f"obstacle {obstacle_id!r} has a coordinate that is not a finite number",
            obstacle_id=obstacle_id,
        )
    if not geometry.is_valid:
        _check_holes(geometry, obstacle_id)
        try:
            geometry = shapely.make_valid(geometry)
        except shapely.errors.GEOSException as error:
            raise InvalidMapError(
                f"obstacle {obstacle_id!r} is an invalid polygon that cannot be repaired",
                obstacle_id=obstacle_id,
            ) from error
    polygons = [
        part
        for part in shapely.get_parts(geometry)
        if isinstance(part, shapely.Polygon | shapely.MultiPolygon) and part.area > 0
    ]
    if not polygons:
        raise InvalidMapError(
            f"obstacle {obstacle_id!r} has no area and cannot be repaired into a polygon",
            obstacle_id=obstacle_id,
        )
    return polygons[0] if len(polygons) == 1 else shapely.union_all(polygons)


def check_heights(obstacle: Obstacle) -> None:
    """Refuse heights that are not numbers, below the ground, or whose underside is not below.

    >>> check_heights(Obstacle("shed", shapely.box(0, 0, 1, 1), top_m=4.0))
    >>> check_heights(Obstacle("shed", shapely.box(0, 0, 1, 1), base_m=5.0, top_m=4.0))
    Traceback (most recent call last):
    ...
    planner.core.errors.InvalidMapError: obstacle 'shed': its underside (5 m) must be below ...
    """
    base, top = obstacle.base_m, obstacle.top_m
    if math.isnan(top) or not math.isfinite(base) or base < 0 or top <= 0:
        raise InvalidMapError(
            f"obstacle {obstacle.id!r}: heights must be numbers, the underside finite and >= 0 "
            f"and the top above 0 m (got {base:g} m to {top:g} m)",
            obstacle_id=obstacle.id,
        )
    if base >= top:
        raise InvalidMapError(
            f"obstacle {obstacle.id!r}: its underside ({base:g} m) must be below its top "
            f"({top:g} m)",
            obstacle_id=obstacle.id,
        )


def check_weight(obstacle: Obstacle) -> None:
    """Refuse a soft zone's weight that is not a finite number >= 0, or a weight on another kind.

    >>> soft = Obstacle("park", shapely.box(0, 0, 1, 1), ObstacleKind.SOFT, weight=2.0)
    >>> check_weight(soft)
    >>> check_weight(replace(soft, weight=-1.0))
    Traceback (most recent call last):
    ...
    planner.core.errors.InvalidMapError: obstacle 'park': its weight must be a finite number ...
    """
    if not 0 <= obstacle.weight <= MAX_SOFT_WEIGHT:  # NaN is not in it
        raise InvalidMapError(
            f"obstacle {obstacle.id!r}: its weight must be a finite number >= 0 "
            f"(up to {MAX_SOFT_WEIGHT:g}; got {obstacle.weight!r})",
            obstacle_id=obstacle.id,
        )
    if not obstacle.is_soft:
        raise InvalidMapError(
            f"obstacle {obstacle.id!r}: only a soft zone has a weight", obstacle_id=obstacle.id
        )


def _as_obstacle(item: ObstacleLike, index: int) -> Obstacle:
    if isinstance(item, Obstacle):
        return replace(item, geometry=_repaired(item.geometry, item.id))
    obstacle_id = str(index)
    if isinstance(item, shapely.Geometry):
        return Obstacle(obstacle_id, _repaired(item, obstacle_id))
    try:
        coords = np.asarray(item, dtype=float)
        if not np.isfinite(coords).all():
            raise InvalidMapError(
                f"obstacle {obstacle_id!r} has a coordinate that is not a finite number",
                obstacle_id=obstacle_id,
            )
        polygon = shapely.Polygon(coords)
    except (ValueError, TypeError) as error:
        raise InvalidMapError(
            f"obstacle {obstacle_id!r} is not a list of at least three (x, y) points",
            obstacle_id=obstacle_id,
        ) from error
    return Obstacle(obstacle_id, _repaired(polygon, obstacle_id), ObstacleKind.BUILDING)


def as_obstacles(items: Iterable[ObstacleLike]) -> tuple[Obstacle, ...]:
    """Read obstacles given as :class:`Obstacle`, shapely geometries or coordinate lists.

    Self-intersecting polygons are repaired; degenerate ones are rejected.

    >>> bowtie = [(0, 0), (2, 2), (2, 0), (0, 2)]
    >>> round(as_obstacles([bowtie])[0].geometry.area, 6)
    2.0
    >>> as_obstacles([[(0, 0), (1, 1), (2, 2)]])
    Traceback (most recent call last):
    ...
    planner.core.errors.InvalidMapError: obstacle '0' has no area and cannot be ...
    """
    items = list(items)
    ready = _ready_polygons(items)
    for item in items:
        if isinstance(item, Obstacle) and (item.base_m != 0 or item.top_m != math.inf):
            check_heights(item)  # NaN is neither 0 nor infinite: it is checked too
        if isinstance(item, Obstacle) and item.weight != 0:
            check_weight(item)  # NaN is not 0: it is checked too
    return tuple(
        item if ready[index] and isinstance(item, Obstacle) else _as_obstacle(item, index)
        for index, item in enumerate(items)
    )


def _ready_polygons(items: Sequence[ObstacleLike]) -> np.ndarray:
    """Which items are already valid, finite Polygon obstacles with area (checked vectorised)."""
    ready = np.zeros(len(items), dtype=bool)
    given = [i for i, item in enumerate(items) if isinstance(item, Obstacle)]
    if not given:
        return ready
    shapes = [item.geometry for item in items if isinstance(item, Obstacle)]
    geometries = np.empty(len(shapes), dtype=object)
    geometries[:] = shapes
    coords, owner = shapely.get_coordinates(geometries, return_index=True)
    finite = np.ones(len(given), dtype=bool)
    finite[owner[~np.isfinite(coords).all(axis=1)]] = False
    ok = (
        finite
        & (shapely.get_type_id(geometries) == shapely.GeometryType.POLYGON)
        & ~shapely.is_empty(geometries)
        & shapely.is_valid(geometries)
        & (shapely.area(geometries) > 0)
    )
    ready[np.asarray(given)[ok]] = True
    return ready
