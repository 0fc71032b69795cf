"""Grid A*: 8-connected, octile heuristic, no corner cutting, optional potential-weighted cost.

The search is a numba kernel over flat cell indices with an indexed 4-ary heap (each cell is
in the heap at most once, keyed by ``f`` then by larger ``g``) and a per-cell table of allowed
steps, run in bounded chunks so that a deadline can stop it between chunks. It releases the
GIL, and takes its working arrays from the grid's pool (:mod:`planner.search_scratch`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from planner.deadline import Deadline
from planner.errors import GoalUnreachableError, PointInObstacleError, PointOutOfBoundsError
from planner.search_scratch import ScratchPool

__all__ = ["MOVE_STEPS", "Band", "GridPath", "SearchGrid", "astar_search"]

_SQRT2 = math.sqrt(2.0)
_ROW_STEP = np.array([-1, 1, 0, 0, -1, -1, 1, 1], dtype=np.int64)
_COL_STEP = np.array([0, 0, -1, 1, -1, 1, -1, 1], dtype=np.int64)
MOVE_STEPS = np.column_stack([_ROW_STEP, _COL_STEP])  # (row, col) of step k: bit k of a move mask
_UNSEEN, _CLOSED = 0, -1  # else a heap slot is stored as position + 1
_FOUND, _EXHAUSTED, _BUDGET = 0, 1, 2
_CHUNK_EXPANSIONS = 200_000
_TIE = 1e-9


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
    ``row_block[row] + col_block[col]`` (:mod:`planner.corridor` makes them).
    """

    marked: np.ndarray  # flat uint8 per block
    row_block: np.ndarray  # int64 per padded row: the flat index of its row of blocks
    col_block: np.ndarray  # int64 per padded column: its column of blocks


_NO_BAND = Band(np.zeros(1, np.uint8), np.zeros(1, np.int64), np.zeros(1, np.int64))


@dataclass(frozen=True, eq=False)
class SearchGrid:
    """The free cells and step-cost factors, padded with a blocked border, ready for the kernel.

    Made once per (map, clearance, potential) and reused by every search on it. ``scratch``
    lends the searches their working arrays; grids of one map share one pool. ``moves`` holds
    a bit per step of :data:`MOVE_STEPS` for each padded cell, and the kernel takes exactly
    the steps whose bit is set: by default a step joins two free cells, a diagonal one only
    where both cells beside it are free (no corner cutting); :mod:`planner.moves` gives others.
    """

    free: np.ndarray  # flat bool, (rows + 2) * (cols + 2)
    moves: np.ndarray  # flat uint8 of the same size: bit k set where step k is allowed
    cost: np.ndarray  # flat float32 of the same size, or one element when unused
    use_cost: bool
    rows: int
    cols: int
    scratch: ScratchPool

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
        (:func:`planner.moves.centre_moves`); else it is made from ``free``.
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


@numba.njit(nogil=True, cache=True)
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


@numba.njit(nogil=True, cache=True, inline="always")
def _sift_up(heap, slot, i, node, node_key):
    """Place ``node`` (key ``node_key``) at heap position ``i`` or above (a 4-ary heap)."""
    while i > 0:
        parent = (i - 1) >> 2
        if heap[parent, 0] <= node_key:
            break
        heap[i, 0], heap[i, 1] = heap[parent, 0], heap[parent, 1]
        slot[int(heap[i, 1])] = i + 1
        i = parent
    heap[i, 0], heap[i, 1] = node_key, node
    slot[node] = i + 1


@numba.njit(nogil=True, cache=True, inline="always")
def _sift_down(heap, slot, size, node, node_key):
    """Place ``node`` (key ``node_key``) at the root or below, in a 4-ary heap of ``size``."""
    i = 0
    while True:
        first = 4 * i + 1
        if first >= size:
            break
        child, child_key = first, heap[first, 0]
        for other in range(first + 1, min(first + 4, size)):
            if heap[other, 0] < child_key:
                child, child_key = other, heap[other, 0]
        if child_key >= node_key:
            break
        heap[i, 0], heap[i, 1] = child_key, heap[child, 1]
        slot[int(heap[i, 1])] = i + 1
        i = child
    heap[i, 0], heap[i, 1] = node_key, node
    slot[node] = i + 1


@numba.njit(inline="always")
def _octile(row: int, col: int, goal_row: int, goal_col: int) -> float:
    dr = abs(row - goal_row)
    dc = abs(col - goal_col)
    return max(dr, dc) + (_SQRT2 - 1.0) * min(dr, dc)


@numba.njit(nogil=True, cache=True)
def _expand(grid_arrays, band_arrays, cols, goal, g, parent, slot, closed, heap, state, budget):
    """Run up to ``budget`` expansions; ``state`` holds (heap size, expanded, status).

    ``grid_arrays`` are the :class:`SearchGrid`'s ``(moves, cost, use_cost)``: ``moves``
    holds, per cell of the padded grid, one bit per allowed step (see
    :func:`_allowed_moves`), so the kernel reads no neighbour to know where it may go.
    ``band_arrays`` are a :class:`Band`'s arrays and whether to keep to it.
    The heap key is ``f - _TIE * g``: ties in ``f`` go to the deeper node;
    ``_TIE * g`` stays far below the smallest difference between two distinct octile lengths
    of such grids. Expanded cells are listed in ``closed`` (see :mod:`planner.search_scratch`).
    """
    moves, cost, use_cost = grid_arrays
    marked, row_block, col_block, use_band = band_arrays
    goal_row, goal_col = goal // cols, goal % cols
    size, expanded = state[0], state[1]
    for _ in range(budget):
        if size == 0:
            state[0], state[1], state[2] = size, expanded, _EXHAUSTED
            return
        node = int(heap[0, 1])
        size -= 1
        if size > 0:
            _sift_down(heap, slot, size, int(heap[size, 1]), heap[size, 0])
        slot[node] = _CLOSED
        closed[expanded] = node
        expanded += 1
        if node == goal:
            state[0], state[1], state[2] = size, expanded, _FOUND
            return
        row, col = node // cols, node % cols
        g_node = g[node]
        allowed = moves[node]
        for k in range(8):
            if not (allowed >> k) & 1:
                continue
            d_row, d_col = _ROW_STEP[k], _COL_STEP[k]
            nb = node + d_row * cols + d_col
            seen = slot[nb]
            if seen == _CLOSED:
                continue
            if use_band and not marked[row_block[row + d_row] + col_block[col + d_col]]:
                continue
            step = _SQRT2 if k >= 4 else 1.0
            if use_cost:
                step *= 0.5 * (cost[node] + cost[nb])
            new_g = g_node + step
            if seen == _UNSEEN or new_g < g[nb]:
                g[nb] = new_g
                parent[nb] = node
                new_key = new_g + _octile(row + d_row, col + d_col, goal_row, goal_col)
                new_key -= _TIE * new_g
                position = seen - 1
                if seen == _UNSEEN:
                    position = size
                    size += 1
                _sift_up(heap, slot, position, nb, new_key)
    state[0], state[1], state[2] = size, expanded, _BUDGET


@numba.njit(nogil=True, cache=True)
def _trace(parent, start, goal, cols):
    """Cells (N x 2) from start to goal along the parent links, and the octile length."""
    count = 1
    node = goal
    while node != start:
        node = parent[node]
        count += 1
    cells = np.empty((count, 2), dtype=np.int64)  # in padded coordinates
    node = goal
    length = 0.0
    for i in range(count - 1, -1, -1):
        cells[i, 0], cells[i, 1] = node // cols, node % cols
        if i < count - 1:
            diagonal = cells[i, 0] != cells[i + 1, 0] and cells[i, 1] != cells[i + 1, 1]
            length += _SQRT2 if diagonal else 1.0
        node = parent[node]
    return cells, length


def _check_cell(grid: SearchGrid, cell: tuple[int, int], which: str) -> int:
    """The padded flat index of a free cell, or the typed error that says why it is not one."""
    row, col = int(cell[0]), int(cell[1])
    if not (0 <= row < grid.rows and 0 <= col < grid.cols):
        raise PointOutOfBoundsError(
            f"{which} cell {cell} is outside the {grid.rows} x {grid.cols} grid",
            which=which, point=cell,
        )  # fmt: skip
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
    within = (fence.marked, fence.row_block, fence.col_block, band is not None)
    with grid.scratch.lend() as scratch:
        scratch.g[start_index] = 0.0
        scratch.parent[start_index] = start_index
        scratch.heap[0, 0], scratch.heap[0, 1] = 0.0, start_index
        scratch.slot[start_index] = 1
        state = scratch.state
        state[:] = (1, 0, _BUDGET)
        while state[2] == _BUDGET:
            deadline.check("A* search")
            _expand(
                (grid.moves, grid.cost, grid.use_cost), within, cols, goal_index, scratch.g,
                scratch.parent, scratch.slot, scratch.closed, scratch.heap, state,
                _CHUNK_EXPANSIONS,
            )  # fmt: skip
        if state[2] == _EXHAUSTED:
            raise GoalUnreachableError(f"no free path joins cell {start} and cell {goal}")
        path_cells, length = _trace(scratch.parent, start_index, goal_index, cols)
        cost = float(scratch.g[goal_index])
        expanded = int(state[1])
    return GridPath(path_cells - 1, cost, float(length), expanded)
