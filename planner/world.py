"""The world: map bounds and polygon obstacles, validated and repaired, with exact distances."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, TypeAlias

import numpy as np
import shapely

from planner.edges import EdgeIndex
from planner.errors import InvalidMapError
from planner.types import Bounds, Obstacle, ObstacleKind

__all__ = ["World", "as_bounds", "as_obstacles"]

ObstacleLike: TypeAlias = Obstacle | shapely.Geometry | Sequence[Sequence[float]]


def as_bounds(bounds: Bounds | Sequence[float]) -> Bounds:
    """Read bounds given as :class:`Bounds` or ``(min_x, min_y, max_x, max_y)``.

    >>> as_bounds((0, 0, 10, 5))
    Bounds(min_x=0.0, min_y=0.0, max_x=10.0, max_y=5.0)
    >>> as_bounds((0, 0, 0, 5))
    Traceback (most recent call last):
    ...
    planner.errors.InvalidMapError: bounds must have min < max on both axes, got (0.0, 0.0, ...)
    """
    if isinstance(bounds, Bounds):
        bounds = (bounds.min_x, bounds.min_y, bounds.max_x, bounds.max_y)
    if len(bounds) != 4:
        raise InvalidMapError("bounds must be (min_x, min_y, max_x, max_y)")
    values = tuple(float(v) for v in bounds)
    if not all(np.isfinite(values)):
        raise InvalidMapError(f"bounds must be finite numbers, got {values}")
    min_x, min_y, max_x, max_y = values
    if not (min_x < max_x and min_y < max_y):
        raise InvalidMapError(f"bounds must have min < max on both axes, got {values}")
    return Bounds(min_x, min_y, max_x, max_y)


def _repaired(geometry: shapely.Geometry, obstacle_id: str) -> shapely.Geometry:
    """Return the polygonal part of a geometry, repaired with ``make_valid`` if needed."""
    if geometry.is_empty:
        raise InvalidMapError(f"obstacle {obstacle_id!r} is empty", obstacle_id=obstacle_id)
    coords = shapely.get_coordinates(geometry)
    if not np.isfinite(coords).all():
        raise InvalidMapError(
            f"obstacle {obstacle_id!r} has a coordinate that is not a finite number",
            obstacle_id=obstacle_id,
        )
    if not geometry.is_valid:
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


def _as_obstacle(item: ObstacleLike, index: int) -> Obstacle:
    if isinstance(item, Obstacle):
        return Obstacle(item.id, _repaired(item.geometry, item.id), item.kind)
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
    planner.errors.InvalidMapError: obstacle '0' has no area and cannot be repaired into a polygon
    """
    return tuple(_as_obstacle(item, index) for index, item in enumerate(items))


@dataclass(frozen=True, eq=False)
class World:
    """Bounds and obstacles, with spatial indexes for exact distance queries.

    ``tree`` indexes the polygons (shapely), ``edges`` their ring edges for fast exact distances
    from many points outside them.
    """

    bounds: Bounds
    obstacles: tuple[Obstacle, ...]
    tree: Any
    edges: EdgeIndex

    @classmethod
    def create(cls, obstacles: Iterable[ObstacleLike], bounds: Bounds | Sequence[float]) -> World:
        """Validate the inputs and index the obstacles."""
        checked = as_obstacles(obstacles)
        geometries = [o.geometry for o in checked]
        extent = as_bounds(bounds)
        return cls(extent, checked, shapely.STRtree(geometries), EdgeIndex.over(geometries, extent))

    def outside_distances(self, points: np.ndarray) -> np.ndarray:
        """Exact distance (m) from each point (N x 2) outside every obstacle to the nearest one.

        As :meth:`distances` for such points (a path's), at a small part of its cost; a point
        inside an obstacle gets its distance to the boundary instead of 0.
        """
        return self.edges.distances(points)

    def distances(self, points: np.ndarray) -> np.ndarray:
        """Exact distance (m) from each point (N x 2) to the nearest obstacle; inf if none."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        if not self.obstacles:
            return np.full(len(points), np.inf)
        geoms = shapely.points(points)
        (point_index, _), dist = self.tree.query_nearest(
            geoms, return_distance=True, all_matches=False
        )
        result = np.full(len(points), np.inf)
        result[point_index] = dist
        return result

    def obstacle_containing(self, x: float, y: float) -> Obstacle | None:
        """The obstacle that contains or touches the point, if any."""
        hits = self.tree.query(shapely.Point(x, y), predicate="intersects")
        return self.obstacles[int(hits[0])] if len(hits) else None

    def polyline_clearance(self, waypoints: np.ndarray) -> float:
        """Exact minimum distance (m) from a polyline to any obstacle."""
        if not self.obstacles:
            return float("inf")
        line = shapely.LineString(waypoints) if len(waypoints) > 1 else shapely.Point(waypoints[0])
        _, dist = self.tree.query_nearest(line, return_distance=True, all_matches=False)
        return float(dist[0]) if len(dist) else float("inf")
