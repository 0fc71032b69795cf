"""Building a planning map: cut the obstacles to the map, rasterise them, compute the clearance.

The map it builds is a :class:`~planner.problem.maps.PlanningMap`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from planner.core.config import APFConfig
from planner.core.deadline import Deadline
from planner.core.errors import MapTooComplexError
from planner.core.types import Bounds, Obstacle
from planner.geometry.clearance_field import clearance_field
from planner.geometry.grid import Grid
from planner.geometry.obstacles import ObstacleLike, as_obstacles
from planner.geometry.raster import edge_work, polygon_edges, rasterise_edges
from planner.geometry.soft_zones import soft_weights
from planner.geometry.world import World, as_bounds, clip_obstacles
from planner.problem.maps import PlanningMap

__all__ = ["DEFAULT_MARGIN_M", "CheckedObstacles", "build_map"]

DEFAULT_MARGIN_M = APFConfig().danger_distance_m


@dataclass(frozen=True)
class CheckedObstacles:
    """Obstacles that :func:`as_obstacles` returned (a city's): taken as they are, unchecked."""

    items: tuple[Obstacle, ...]

    def __iter__(self) -> Iterator[Obstacle]:
        return iter(self.items)


def build_map(
    obstacles: Iterable[ObstacleLike],
    *,
    bounds: Bounds | Sequence[float],
    resolution: float = 1.0,
    max_cells: int | None = None,
    max_edge_cells: int | None = None,
    margin_m: float = DEFAULT_MARGIN_M,
    deadline: Deadline | None = None,
    keep_search_arrays: bool = True,
    scratch_of: PlanningMap | None = None,
) -> PlanningMap:
    """Validate the obstacles, cut them to the map, rasterise them and compute the clearance field.

    Obstacles are cut to the bounds widened by ``margin_m`` (the danger distance by default)
    before anything else, so the work never follows a polygon beyond the map: it is about the
    grid's cells plus the cells the cut edges cross. ``max_cells`` bounds the grid and
    ``max_edge_cells`` those crossings (:class:`MapTooComplexError`), both checked before the
    work they bound; ``deadline`` is checked between the stages. ``keep_search_arrays`` and
    ``scratch_of``: see :class:`PlanningMap`. :class:`CheckedObstacles` are not checked
    again. Soft zones (``ObstacleKind.SOFT``) are no obstacles: they are left out of the
    clearance and rasterised into ``soft_weights``.

    >>> city = build_map([[(4, 4), (6, 4), (6, 6), (4, 6)]], bounds=(0, 0, 10, 10))
    >>> city.grid.shape
    (10, 10)
    >>> bool(city.free_mask(1.1)[0, 0]), bool(city.free_mask(1.1)[5, 5])
    (True, False)
    >>> huge = [[(-1e7, -1e7), (1e7, -1e7), (0, 1e7)]]  # cut to the map, not rasterised whole
    >>> bool(build_map(huge, bounds=(0, 0, 100, 100)).clearance_m.max() < 0)
    True
    """
    started = time.perf_counter()
    deadline = deadline or Deadline.never()
    checked_bounds = as_bounds(bounds)
    grid = Grid.over(checked_bounds, resolution, max_cells)  # before any work on the polygons
    deadline.check("map build")
    pad = math.ceil(max(margin_m, 0.0) / grid.resolution_m)
    padded = grid.padded(pad)
    margin = pad * grid.resolution_m
    box = Bounds(
        checked_bounds.min_x - margin,
        checked_bounds.min_y - margin,
        checked_bounds.max_x + margin,
        checked_bounds.max_y + margin,
    )
    given = obstacles.items if isinstance(obstacles, CheckedObstacles) else as_obstacles(obstacles)
    kept, clipped = clip_obstacles(given, box)
    deadline.check("map build")
    geometries = [o.geometry for o in kept if not o.is_soft]
    edges = polygon_edges(padded, geometries)
    work = edge_work(padded, edges)
    if max_edge_cells is not None and work > max_edge_cells:  # before any index or raster
        raise MapTooComplexError(work, max_edge_cells)
    world = World.indexed(checked_bounds, kept, box, clipped)
    deadline.check("map build")
    raster = rasterise_edges(padded, edges)
    deadline.check("map build")
    field = clearance_field(raster, padded)[pad : pad + grid.rows, pad : pad + grid.cols]
    if world.clipped:  # what was cut away lies beyond the clip box
        field = np.minimum(field, _distance_to_outside(grid, world.clip_box))
    deadline.check("map build")
    clearance = np.ascontiguousarray(field, dtype=np.float32)
    weights = soft_weights(grid, world.soft_zones)
    build_ms = (time.perf_counter() - started) * 1e3
    return PlanningMap(
        world, grid, clearance, build_ms, keep_search_arrays, scratch_of, soft_weights=weights
    )


def _distance_to_outside(grid: Grid, box: Bounds) -> np.ndarray:
    """Distance (m, float32) from each cell centre to the nearest point outside ``box``."""
    res = grid.resolution_m
    ys = grid.min_y + (np.arange(grid.rows) + 0.5) * res
    xs = grid.min_x + (np.arange(grid.cols) + 0.5) * res
    along_y = np.minimum(ys - box.min_y, box.max_y - ys).astype(np.float32)
    along_x = np.minimum(xs - box.min_x, box.max_x - xs).astype(np.float32)
    return np.maximum(np.minimum.outer(along_y, along_x), 0.0)
