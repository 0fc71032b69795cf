"""The world: map bounds and its polygon obstacles (checked by ``obstacles``), exact distances."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any

import numpy as np
import shapely

from planner.core.errors import InvalidMapError
from planner.core.types import Bounds, Obstacle
from planner.geometry.edges import EdgeIndex, ring_edge_owners
from planner.geometry.obstacles import ObstacleLike, as_obstacles

__all__ = ["World", "as_bounds", "clip_obstacles", "polyline_of"]


def polyline_of(waypoints: np.ndarray) -> shapely.Geometry:
    """The polyline through ``waypoints`` (N x 2), a point when there is one.

    >>> polyline_of(np.array([[0.0, 1.0]])).geom_type
    'Point'
    """
    return shapely.LineString(waypoints) if len(waypoints) > 1 else shapely.Point(waypoints[0])


def as_bounds(bounds: Bounds | Sequence[float]) -> Bounds:
    """Read bounds given as :class:`Bounds` or ``(min_x, min_y, max_x, max_y)``.

    >>> as_bounds((0, 0, 10, 5))
    Bounds(min_x=0.0, min_y=0.0, max_x=10.0, max_y=5.0)
    >>> as_bounds((0, 0, 0, 5))
    Traceback (most recent call last):
    ...
    planner.core.errors.InvalidMapError: bounds must have min < max on both axes, ...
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


def clip_obstacles(obstacles: Sequence[Obstacle], box: Bounds) -> tuple[tuple[Obstacle, ...], bool]:
    """The checked obstacles cut to ``box`` (those wholly outside dropped); the flag: any was cut.

    An obstacle wholly inside the box is kept as it is (the same object): only those that
    reach past it are cut and made again.

    >>> far = Obstacle("wall", shapely.box(-1e6, 2, 1e6, 3))
    >>> clipped, cut = clip_obstacles([far], Bounds(0, 0, 10, 10))
    >>> clipped[0].geometry.bounds, cut
    ((0.0, 2.0, 10.0, 3.0), True)
    """
    if not obstacles:
        return (), False
    geometries = np.asarray([o.geometry for o in obstacles], dtype=object)
    extents = shapely.bounds(geometries)
    inside = (
        (extents[:, 0] >= box.min_x)
        & (extents[:, 1] >= box.min_y)
        & (extents[:, 2] <= box.max_x)
        & (extents[:, 3] <= box.max_y)
    )
    if inside.all():
        return tuple(obstacles), False
    window = shapely.box(box.min_x, box.min_y, box.max_x, box.max_y)
    cut = geometries.copy()
    cut[~inside] = shapely.intersection(geometries[~inside], window)
    kept = []
    for obstacle, geometry, whole in zip(obstacles, cut, inside, strict=True):
        if whole:  # a checked obstacle inside the box is kept as it is
            kept.append(obstacle)
            continue
        polygonal = [
            part
            for part in shapely.get_parts(geometry)
            if isinstance(part, shapely.Polygon) and part.area > 0
        ]
        if polygonal:
            merged = polygonal[0] if len(polygonal) == 1 else shapely.MultiPolygon(polygonal)
            kept.append(replace(obstacle, geometry=merged))
    return tuple(kept), True


@dataclass(frozen=True, eq=False)
class World:
    """Bounds and obstacles, with spatial indexes for exact distance queries.

    ``tree`` indexes the polygons (shapely), ``edges`` their ring edges for fast exact distances
    from many points outside them. ``soft_zones`` are the soft zones (a cost inside, no
    obstacle: neither indexed nor in any distance); ``members`` are the obstacles then the soft
    zones, and the masks that choose some of a map's zones (a level's, a time's), ``bases_m``,
    ``tops_m`` and ``ruled`` run over them: ``ruled`` holds the indices of the zones that hold
    only in periods or only without an authorisation (:mod:`planner.core.zones`). Obstacles are kept
    as cut to ``clip_box`` (the bounds widened by a margin): distances from points inside the
    bounds are exact up to that margin (and at least the margin beyond it). ``clipped`` says
    whether any obstacle reached past it.
    """

    bounds: Bounds
    obstacles: tuple[Obstacle, ...]
    tree: Any
    edges: EdgeIndex
    clip_box: Bounds
    clipped: bool = False
    soft_zones: tuple[Obstacle, ...] = ()
    bases_m: np.ndarray = field(init=False, repr=False)
    tops_m: np.ndarray = field(init=False, repr=False)
    ruled: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        members = self.members
        bases = np.fromiter((o.base_m for o in members), float, len(members))
        tops = np.fromiter((o.top_m for o in members), float, len(members))
        ruled = [i for i, o in enumerate(members) if o.active or o.authorization is not None]
        object.__setattr__(self, "bases_m", bases)
        object.__setattr__(self, "tops_m", tops)
        object.__setattr__(self, "ruled", np.asarray(ruled, dtype=int))

    @property
    def members(self) -> tuple[Obstacle, ...]:
        """The obstacles, then the soft zones: what a mask over the map's zones runs over."""
        return self.obstacles + self.soft_zones if self.soft_zones else self.obstacles

    @cached_property
    def edge_owners(self) -> np.ndarray:
        """The obstacle (index in :attr:`obstacles`) of each of :attr:`edges`' edges, once asked."""
        return ring_edge_owners([o.geometry for o in self.obstacles])

    @property
    def has_heights(self) -> bool:
        """Whether any obstacle ends below or above: a finite top or a raised underside."""
        return bool(np.isfinite(self.tops_m).any() or (self.bases_m > 0).any())

    @classmethod
    def create(
        cls,
        obstacles: Iterable[ObstacleLike],
        bounds: Bounds | Sequence[float],
        clip_margin_m: float = 6.0,
    ) -> World:
        """Validate the inputs, cut them to the bounds plus ``clip_margin_m`` and index them."""
        extent = as_bounds(bounds)
        box = Bounds(
            extent.min_x - clip_margin_m,
            extent.min_y - clip_margin_m,
            extent.max_x + clip_margin_m,
            extent.max_y + clip_margin_m,
        )
        kept, clipped = clip_obstacles(as_obstacles(obstacles), box)
        return cls.indexed(extent, kept, box, clipped)

    @classmethod
    def indexed(
        cls, bounds: Bounds, obstacles: tuple[Obstacle, ...], box: Bounds, clipped: bool
    ) -> World:
        """The world of obstacles already checked and cut to ``box``: index them.

        The soft zones among them are kept apart, in their order (:attr:`soft_zones`).
        """
        hard = tuple(o for o in obstacles if not o.is_soft)
        soft = tuple(o for o in obstacles if o.is_soft)
        geometries = [o.geometry for o in hard]
        tree = shapely.STRtree(geometries)
        edges = EdgeIndex.over(geometries, box)
        return cls(bounds, hard, tree, edges, box, clipped, soft)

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
        line = polyline_of(waypoints)
        _, dist = self.tree.query_nearest(line, return_distance=True, all_matches=False)
        return float(dist[0]) if len(dist) else float("inf")
