"""The static side of a time-aware search: its grid's free mask, steps and cost, and its ends.

:class:`SearchInputs` is the search grid (or the finer move grid) of a problem's map as the SIPP
kernel (:mod:`planner.timed.sipp`) takes it, padded and flat, over the potential cost of
:func:`potential_cost`; :func:`end_cells` the cells a leg from or to an endpoint may use, and
:func:`check_joined` the typed error of an endpoint neither grid joins.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from planner.core.config import Algorithm
from planner.geometry.fields import PotentialCost
from planner.geometry.grid import Grid
from planner.problem.endpoints import joining_cells, not_joined_error
from planner.problem.problem import PlanningProblem
from planner.problem.route import potential_cost as configured_cost
from planner.search.astar import MOVE_STEPS, SearchGrid
from planner.search.corridor import BlockGrid
from planner.timed.intervals import CLEAR, SafeIntervals, resolve

__all__ = ["SearchInputs", "check_joined", "end_cells", "potential_cost"]

Point = tuple[float, float]


def potential_cost(problem: PlanningProblem) -> PotentialCost | None:
    """The potential of the search's cost (:func:`planner.problem.route.potential_cost`).

    Only ``astar_apf`` weights its steps by the potential (and only with a positive weight).
    """
    config = problem.config
    if config.algorithm is not Algorithm.ASTAR_APF:
        return None
    return configured_cost(config, problem.required_clearance_m)


@dataclass(frozen=True)
class SearchInputs:
    """The static side of a search: the padded free mask, allowed steps and cost (flat), the grid.

    ``moves`` holds the A* grid's bit per allowed step of each padded cell
    (:data:`planner.search.astar.MOVE_STEPS`); ``search`` is that A* grid itself: the map's
    :meth:`~planner.PlanningMap.search_grid`, or with ``fine`` its finer
    :meth:`~planner.PlanningMap.move_grid`.
    """

    free: np.ndarray
    moves: np.ndarray
    cost: np.ndarray
    use_cost: bool
    grid: Grid
    search: SearchGrid
    fine: bool = False

    @property
    def steps(self) -> tuple[np.ndarray, np.ndarray, bool]:
        """``(moves, cost, use_cost)``: each cell's allowed steps and their cost, for a kernel."""
        return (self.moves, self.cost, self.use_cost)

    @classmethod
    def of(cls, problem: PlanningProblem, fine: bool = False) -> SearchInputs:
        """The map's cached padded A* grid, its free mask as uint8 (1 where free)."""
        city = problem.city
        make = city.move_grid if fine else city.search_grid
        grid = make(problem.required_clearance_m, potential_cost(problem))
        free = grid.free.view(np.uint8)
        return cls(free, grid.moves, grid.cost, grid.use_cost, city.grid, grid, fine)

    def blocks(self, problem: PlanningProblem, block_cells: int) -> BlockGrid:
        """The corridor's block grid over the same A* grid."""
        city = problem.city
        make = city.move_blocks if self.fine else city.search_blocks
        return make(problem.required_clearance_m, potential_cost(problem), block_cells)

    def joins(self, problem: PlanningProblem, point: Point) -> bool:
        """Whether ``point`` sits in a free cell or a clear straight leg reaches one."""
        if self.free[self.cell_id(point)]:
            return True
        free = self.free.reshape(self.grid.rows + 2, self.grid.cols + 2)[1:-1, 1:-1] != 0
        required, radius = problem.required_clearance_m, problem.config.join_radius_cells
        return len(joining_cells(problem.city, point, free, required, radius)) > 0

    def within(self, window: tuple[int, int, int, int]) -> SearchInputs:
        """A copy whose free cells and steps are those in ``window`` (rows, columns; end out)."""
        row0, row1, col0, col1 = (index + 1 for index in window)  # padded
        shape = (self.grid.rows + 2, self.grid.cols + 2)
        inside = (slice(row0, row1), slice(col0, col1))
        free, moves = np.zeros(shape, dtype=np.uint8), np.zeros(shape, dtype=np.uint8)
        free[inside] = self.free.reshape(shape)[inside]
        moves[inside] = self.moves.reshape(shape)[inside]
        rows, cols = moves[row0:row1], moves[:, col0:col1]  # views
        edges = {
            (-1, 0): rows[0, col0:col1],
            (1, 0): rows[-1, col0:col1],
            (0, -1): cols[row0:row1, 0],
            (0, 1): cols[row0:row1, -1],
        }
        for k, (d_row, d_col) in enumerate(MOVE_STEPS.tolist()):
            for way in ((d_row, 0), (0, d_col)):
                if way != (0, 0):  # no step leaves the window
                    edges[way] &= np.uint8(0xFF ^ (1 << k))
        return replace(self, free=free.ravel(), moves=moves.ravel())

    def cell_id(self, point: Point) -> int:
        """The padded flat index of the cell that holds a world point."""
        row, col = self.grid.cell_of(*point)
        return (row + 1) * (self.grid.cols + 2) + col + 1


def end_cells(
    inputs: SearchInputs, problem: PlanningProblem, point: Point, intervals: SafeIntervals
) -> np.ndarray:
    """Cells a leg from or to ``point`` may use: its own when free, else those a clear leg reaches.

    A point whose cell is not free (a valid endpoint near a wall, a replan from the middle of a
    path) or near a mover joins the free cells whose straight leg from it keeps the required
    clearance, exact (:func:`planner.problem.endpoints.joining_cells`), within
    ``config.join_radius_cells``.
    """
    city = problem.city
    cell = inputs.cell_id(point)
    row, col = city.grid.cell_of(*point)
    status = intervals.status[cell] or resolve(cell, row, col, intervals.arrays())
    if inputs.free[cell] and status == CLEAR:
        return np.array([cell], dtype=np.int64)
    pc = inputs.grid.cols + 2
    free = inputs.free.reshape(inputs.grid.rows + 2, pc)[1:-1, 1:-1] != 0
    required, radius = problem.required_clearance_m, problem.config.join_radius_cells
    cells = joining_cells(city, point, free, required, radius)
    return ((cells[:, 0] + 1) * pc + cells[:, 1] + 1).astype(np.int64)


def check_joined(problem: PlanningProblem, point: Point, which: str) -> None:
    """Raise :class:`~planner.core.errors.PointNotJoinedError` where neither grid joins ``point``.

    Neither the search grid nor the finer move grid holds its cell or a clear leg to one within
    ``config.join_radius_cells`` (:meth:`SearchInputs.joins`): no search from or to it can
    start, whatever moves, and the answer is the static route's
    (:func:`planner.problem.endpoints.join_cell`).
    """
    for fine in (False, True):
        if SearchInputs.of(problem, fine).joins(problem, point):
            return
    required, radius = problem.required_clearance_m, problem.config.join_radius_cells
    raise not_joined_error(problem.city, point, which, required, radius)
