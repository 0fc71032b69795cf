"""The coarse level of a city: cells that may hold a free point, and the route over them.

A coarse cell is blocked only where it lies wholly inside an obstacle (no free point at any
clearance), so the coarse level over-approximates the free space: a fine path crosses a chain
of 8-adjacent coarse cells that hold a point of it, and no route at the coarse level proves
that no path exists. A cell that an obstacle's edge crosses costs ``EDGE_CELL_COST`` times a
clear one, so that the route keeps to the streets the coarse cells can see.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from planner.core.deadline import Deadline
from planner.core.errors import GoalUnreachableError
from planner.core.types import Bounds
from planner.geometry.grid import Grid
from planner.geometry.raster import inside_cells, polygon_edges, rasterise_edges
from planner.search.astar import SearchGrid, astar_search

__all__ = ["EDGE_CELL_COST", "CoarseLevel", "coarse_level"]

EDGE_CELL_COST = 20.0


@dataclass(frozen=True, eq=False)
class CoarseLevel:
    """The coarse grid over the whole city and its search grid (``free``: may hold a free point)."""

    grid: Grid
    free: np.ndarray
    search: SearchGrid

    @property
    def nbytes(self) -> int:
        """Memory held (bytes), the search's scratch arrays aside."""
        return int(self.free.nbytes + self.search.nbytes)

    def route(
        self, start: Sequence[float], goal: Sequence[float], deadline: Deadline
    ) -> np.ndarray:
        """The coarse route (cell centres, N x 2 metres) from the start's cell to the goal's.

        Raises :class:`GoalUnreachableError` when the coarse level joins them by no route: then
        no path at any clearance does.
        """
        first, last = self.grid.cell_of(*start), self.grid.cell_of(*goal)
        if not (self.free[first] and self.free[last]):
            which = "start" if not self.free[first] else "goal"
            raise GoalUnreachableError(f"the {which} lies deep inside an obstacle")
        try:
            path = astar_search(self.search, first, last, deadline=deadline)
        except GoalUnreachableError as error:
            raise GoalUnreachableError(
                "no route joins start and goal even at the coarse level, which keeps every "
                "free point: no path exists"
            ) from error
        return self.grid.centers_of(path.cells)


def coarse_level(
    bounds: Bounds, geometries: Sequence[shapely.Geometry], *, max_cells: int, min_cell_m: float
) -> CoarseLevel:
    """The coarse level of ``geometries`` over ``bounds`` in at most ``max_cells`` cells."""
    cell_m = max(min_cell_m, math.sqrt(bounds.width_m * bounds.height_m / max_cells))
    grid = Grid.over(bounds, cell_m * (1 + 1e-9))
    edges = polygon_edges(grid, geometries)
    free = ~inside_cells(grid, edges)
    crossed = rasterise_edges(grid, edges).blocked & free
    cost = np.where(crossed, np.float32(EDGE_CELL_COST), np.float32(1.0))
    return CoarseLevel(grid, free, SearchGrid.of(free, cost))
