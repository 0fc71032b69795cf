"""The reusable planning map: world, grid and clearance field, built once per map."""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planner.astar import SearchGrid
from planner.fields import clearance_field, step_cost_multiplier
from planner.grid import Grid, boundary_samples, rasterise
from planner.types import Bounds
from planner.world import ObstacleLike, World, as_bounds

__all__ = ["PlanningMap", "build_map"]

_MAX_CACHED_FIELDS = 8
_BOUNDARY_SPACING = 0.2  # boundary samples per cell size: refines the field to 0.1 cells


@dataclass(frozen=True, eq=False)
class PlanningMap:
    """A map ready for planning; share it between plans (and threads) freely.

    ``clearance_m`` is a lower bound on the distance from each cell centre to an obstacle.
    Derived fields (the free mask for a clearance, the A* cost for a potential) are computed on
    first use and kept, a few at a time.
    """

    world: World
    grid: Grid
    clearance_m: np.ndarray
    build_ms: float
    _derived: dict[tuple[object, ...], Any] = field(default_factory=dict, repr=False)
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    @property
    def nbytes(self) -> int:
        """Memory held by the grid fields (the clearance field and the derived ones)."""
        with self._lock:
            derived = sum(item.nbytes for item in self._derived.values())
        return int(self.clearance_m.nbytes + derived)

    @property
    def cell_half_diagonal_m(self) -> float:
        """Largest distance from a point of a cell to its centre."""
        return self.grid.resolution_m * math.sqrt(0.5)

    def free_mask(self, required_m: float) -> np.ndarray:
        """Cells whose whole square keeps ``required_m`` from every obstacle, centre in bounds.

        The last row and column may overhang the bounds; a path never runs through a centre
        outside them.
        """
        return self._derive(("free", required_m), lambda: self._free(required_m))

    def _free(self, required_m: float) -> np.ndarray:
        free = self.clearance_m - self.cell_half_diagonal_m >= required_m
        grid, bounds = self.grid, self.world.bounds
        res = grid.resolution_m
        free[:, grid.min_x + (np.arange(grid.cols) + 0.5) * res > bounds.max_x] = False
        free[grid.min_y + (np.arange(grid.rows) + 0.5) * res > bounds.max_y, :] = False
        return free

    def cost_multiplier(self, danger_m: float, floor_m: float, weight: float) -> np.ndarray:
        """The A* step-cost factor ``1 + weight * potential`` of every cell."""
        return self._derive(
            ("cost", danger_m, floor_m, weight),
            lambda: step_cost_multiplier(self.clearance_m, danger_m, floor_m, weight),
        )

    def search_grid(self, required_m: float, cost: tuple[float, float, float] | None) -> SearchGrid:
        """The padded A* grid at a clearance, weighted by ``cost = (danger, floor, weight)``."""
        return self._derive(
            ("search", required_m, cost),
            lambda: SearchGrid.of(
                self.free_mask(required_m), None if cost is None else self.cost_multiplier(*cost)
            ),
        )

    def _derive(self, key: tuple[object, ...], make):
        with self._lock:
            cached = self._derived.get(key)
        if cached is None:
            cached = make()  # outside the lock: two threads may both make it, both get it right
            with self._lock:
                if len(self._derived) >= _MAX_CACHED_FIELDS:
                    self._derived.pop(next(iter(self._derived)))
                self._derived[key] = cached
        return cached


def build_map(
    obstacles: Iterable[ObstacleLike],
    *,
    bounds: Bounds | Sequence[float],
    resolution: float = 1.0,
    max_cells: int | None = None,
) -> PlanningMap:
    """Validate the obstacles, rasterise them and compute the clearance field.

    >>> city = build_map([[(4, 4), (6, 4), (6, 6), (4, 6)]], bounds=(0, 0, 10, 10))
    >>> city.grid.shape
    (10, 10)
    >>> bool(city.free_mask(1.1)[0, 0]), bool(city.free_mask(1.1)[5, 5])
    (True, False)
    """
    started = time.perf_counter()
    checked_bounds = as_bounds(bounds)
    grid = Grid.over(checked_bounds, resolution, max_cells)  # before any work on the polygons
    world = World.create(obstacles, checked_bounds)
    geometries = [o.geometry for o in world.obstacles]
    spacing = _BOUNDARY_SPACING * grid.resolution_m
    boundary = boundary_samples(geometries, spacing)
    blocked = rasterise(grid, geometries, boundary)
    clearance = clearance_field(blocked, grid, boundary, spacing)
    return PlanningMap(world, grid, clearance, (time.perf_counter() - started) * 1e3)
