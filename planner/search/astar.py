"""Grid A*: 8-connected, octile heuristic, no corner cutting, optional potential-weighted cost.

The search is a numba kernel (:mod:`planner.search.astar_kernel`) over flat cell indices with an
indexed 4-ary heap (:mod:`planner.search.heap`: each cell is in the heap at most once, keyed by
``f`` then by larger ``g``) and a per-cell table of allowed steps, run in bounded chunks so
that a deadline can stop it between chunks. It releases the GIL, and takes its working arrays
from the grid's pool (:mod:`planner.search.scratch`). Here are the grid, the band a search
may keep to, and the facade.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from planner.core.deadline import Deadline
from planner.core.errors import GoalUnreachableError, PointInObstacleError, PointOutOfBoundsError
from planner.core.jit import KERNEL
from planner.search.astar_kernel import BUDGET, EXHAUSTED, expand, trace
from planner.search.scratch import ScratchPool

__all__ = ["MOVE_STEPS", "Band", "GridPath", "SearchGrid", "astar_search"]

_ROW_STEP = np.array([-1, 1, 0, 0, -1, -1, 1, 1], dtype=np.int64)
_COL_STEP = np.array([0, 0, -1, 1, -1, 1, -1, 1], dtype=np.int64)
MOVE_STEPS = np.column_stack([_ROW_STEP, _COL_STEP])  # (row, col) of step k: bit k of a move mask
_CHUNK_EXPANSIONS = 200_000


@dataclass(frozen=True)
class GridPath:
    """An A* result: cells (N x 2 ``(row, col)``), cost and length in cell units, work done."""

    cells: np.ndarray
    cost: float
    length_cells: float
    expanded_nodes: int


@dataclass(frozen=True, eq=False)
class Band:
    """The cells a search may enter: those whose block, in a grid of blocks, is marked.

    ``marked`` holds a flag per block (flat); the block of padded cell ``(row, col)`` is
    ``row_block[row] + col_block[col]`` (:mod:`planner.search.corridor` makes them).
    """

    marked: np.ndarray  # flat uint8 per block
    row_block: np.ndarray  # int64 per padded row: the flat index of its row of blocks
    col_block: np.ndarray  # int64 per padded column: its column of blocks

    @property
    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(marked, row_block, col_block)``, as the kernels take them."""
        return (self.marked, self.row_block, self.col_block)


_NO_BAND = Band(np.zeros(1, np.uint8), np.zeros(1, np.int64), np.zeros(1, np.int64))


@dataclass(frozen=True, eq=False)
class SearchGrid:
    """The free cells and step-cost factors, padded with a blocked border, ready for the kernel.

    Made once per (map, clearance, potential) and reused by every search on it. ``scratch``
    lends the searches their working arrays; grids of one map share one pool. ``moves`` holds
    a bit per step of :data:`MOVE_STEPS` for each padded cell, and the kernel takes exactly
    the steps whose bit is set: by default a step joins two free cells, a diagonal one only
    where both cells beside it are free (no corner cutting); :mod:`planner.search.moves` gives
    others.
    """

    free: np.ndarray  # flat bool, (rows + 2) * (cols + 2)
    moves: np.ndarray  # flat uint8 of the same size: bit k set where step k is allowed
    cost: np.ndarray  # flat float32 of the same size, or one element when unused
    use_cost: bool
    rows: int
    cols: int
    scratch: ScratchPool

    @property
    def steps(self) -> tuple[np.ndarray, np.ndarray, bool]:
        """``(moves, cost, use_cost)``: each cell's allowed steps and their cost, for a kernel."""
        return (self.moves, self.cost, self.use_cost)

    @classmethod
    def of(
        cls,
        free: np.ndarray,
        cost_multiplier: np.ndarray | None = None,
        scratch: ScratchPool | None = None,
        moves: np.ndarray | None = None,
    ) -> SearchGrid:
        """Pad ``free`` (and the cost factors, when given) with one blocked cell all round.

        ``scratch`` is the pool to draw working arrays from (one of the padded size), else a
        new one. ``moves``, when given, is already padded and flat
        (:func:`planner.search.moves.centre_moves`); else it is made from ``free``.
        """
        rows, cols = free.shape
        padded = np.zeros((rows + 2, cols + 2), dtype=np.bool_)
        padded[1:-1, 1:-1] = free
        cost = np.ones(1, dtype=np.float32)
        if cost_multiplier is not None:
            cost = np.ones(padded.shape, dtype=np.float32)
            cost[1:-1, 1:-1] = cost_multiplier
        if scratch is None or scratch.cells != padded.size:
            scratch = ScratchPool(padded.size)
        if moves is None:
            moves = _allowed_moves(padded).ravel()
        moves = np.ascontiguousarray(moves, dtype=np.uint8)
        flat = padded.ravel()
        return cls(flat, moves, cost.ravel(), cost_multiplier is not None, rows, cols, scratch)

    @staticmethod
    def padded_cells(shape: tuple[int, int]) -> int:
        """How many cells the padded grid of an unpadded ``shape`` has."""
        return (shape[0] + 2) * (shape[1] + 2)

    @property
    def nbytes(self) -> int:
        """Memory held by the padded arrays (not the scratch pool, which the map counts)."""
        return int(self.free.nbytes + self.moves.nbytes + self.cost.nbytes)

    def is_free(self, row: int, col: int) -> bool:
        """Whether an (unpadded) cell is free."""
        return bool(self.free[(row + 1) * (self.cols + 2) + col + 1])


@numba.njit(**KERNEL)
def _allowed_moves(padded):
    """Per cell, bit k set where step k (``_ROW_STEP[k]``, ``_COL_STEP[k]``) is allowed.

    A step needs a free cell and a free target; a diagonal one also both cells beside it (no
    corner cutting). ``padded`` has a blocked border, so no step leaves the grid.

    >>> free = np.zeros((4, 4), dtype=bool)
    >>> free[1:3, 1:3] = True
    >>> free[2, 2] = False
    >>> int(_allowed_moves(free)[1, 1]) == (1 << 1) | (1 << 3)  # down and right only
    True
    """
    rows, cols = padded.shape
    moves = np.zeros((rows, cols), dtype=np.uint8)
    for r in range(1, rows - 1):
        for c in range(1, cols - 1):
            if not padded[r, c]:
                continue
            bits = 0
            for k in range(8):
                d_row, d_col = _ROW_STEP[k], _COL_STEP[k]
                if not padded[r + d_row, c + d_col]:
                    continue
                if k >= 4 and not (padded[r + d_row, c] and padded[r, c + d_col]):
                    continue
                bits |= 1 << k
            moves[r, c] = bits
    return moves


def _check_cell(grid: SearchGrid, cell: tuple[int, int], which: str) -> int:
    """The padded flat index of a free cell, or the typed error that says why it is not one."""
    row, col = int(cell[0]), int(cell[1])
    if not (0 <= row < grid.rows and 0 <= col < grid.cols):
        raise PointOutOfBoundsError(
            f"{which} cell {cell} is outside the {grid.rows} x {grid.cols} grid",
            which=which,
            point=cell,
        )
    if not grid.is_free(row, col):
        raise PointInObstacleError(
            f"{which} cell {cell} is blocked", which=which, point=cell, obstacle_id="grid"
        )
    return (row + 1) * (grid.cols + 2) + col + 1


def astar_search(
    free: np.ndarray | SearchGrid,
    start: tuple[int, int],
    goal: tuple[int, int],
    cost_multiplier: np.ndarray | None = None,
    deadline: Deadline | None = None,
    band: Band | None = None,
) -> GridPath:
    """Shortest 8-connected path over the ``free`` cells without cutting corners.

    ``free`` is a boolean grid or a prepared :class:`SearchGrid` (which carries its own cost
    factors). ``cost_multiplier`` (one factor >= 1 per cell) weights each step by the mean
    factor of its two cells; without it the cost is the octile length. With ``band`` the
    search enters only the band's cells (the shortest path among them). Raises
    :class:`GoalUnreachableError` when no path exists; ``deadline`` is checked between chunks.

    >>> free = np.ones((3, 4), dtype=bool)
    >>> free[0:2, 1] = False
    >>> path = astar_search(free, (0, 0), (0, 3))
    >>> path.cells.tolist()
    [[0, 0], [1, 0], [2, 0], [2, 1], [2, 2], [1, 3], [0, 3]]
    >>> round(path.length_cells, 6)
    6.414214
    """
    deadline = deadline or Deadline.never()
    grid = free if isinstance(free, SearchGrid) else SearchGrid.of(free, cost_multiplier)
    start_index = _check_cell(grid, start, "start")
    goal_index = _check_cell(grid, goal, "goal")
    cols = grid.cols + 2
    fence = band or _NO_BAND
    within = (*fence.arrays, band is not None)
    with grid.scratch.lend() as scratch:
        scratch.g[start_index] = 0.0
        scratch.parent[start_index] = start_index
        scratch.heap[0], scratch.key[0] = start_index, 0.0
        scratch.slot[start_index] = 1
        state = scratch.state
        state[:] = (1, 0, BUDGET)
        while state[2] == BUDGET:
            deadline.check("A* search")
            expand(*grid.steps, within, cols, goal_index, scratch.arrays, state, _CHUNK_EXPANSIONS)
        if state[2] == EXHAUSTED:
            raise GoalUnreachableError(f"no free path joins cell {start} and cell {goal}")
        path_cells, length = trace(scratch.parent, start_index, goal_index, cols)
        cost = float(scratch.g[goal_index])
        expanded = int(state[1])
    return GridPath(path_cells - 1, cost, float(length), expanded)
