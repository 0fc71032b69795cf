"""Coarse-to-fine grid search: a route over blocks of cells, then A* in a band around it.

A* on a city grid expands most cells whose cost so far plus the octile distance to the goal
stays below the path's cost; with buildings in the way (the cost is about 1.1 times the
octile distance) that is a wide lens of the map. Here a search over blocks of
``block_cells`` x ``block_cells`` cells (:class:`BlockGrid`, a sixteenth of the cells at 4)
finds the route first, and the cell search then runs only in the blocks within
``band_blocks`` of that route (:class:`planner.search.astar.Band`). The answer is a path of the same
grid, with the same free cells and the same steps: only its cost may be above the optimum,
where the best path leaves the band. Where the band holds no path (the block route went
through a block whose free cells are not joined inside it), the search falls back to the
whole grid, so the search finds a path whenever the grid has one; where the block grid has
no route, the grid has none either (the blocks are a relaxation of it).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numba
import numpy as np

from planner.core.deadline import Deadline
from planner.core.errors import GoalUnreachableError
from planner.core.jit import KERNEL
from planner.search.astar import MOVE_STEPS, Band, GridPath, SearchGrid, astar_search

__all__ = ["BlockGrid", "CorridorOutcome", "CorridorPath", "corridor_search"]

_ROW_STEP = MOVE_STEPS[:, 0].copy()
_COL_STEP = MOVE_STEPS[:, 1].copy()
_STEP_BIT = np.zeros((3, 3), dtype=np.uint8)  # the bit of step (d_row, d_col) at [d_row + 1, ...]
_STEP_BIT[_ROW_STEP + 1, _COL_STEP + 1] = 1 << np.arange(8)


class CorridorOutcome(StrEnum):
    """Where the cell search found its path: inside the band, or on the whole grid."""

    BAND = "band"
    WHOLE_GRID = "whole_grid"


@dataclass(frozen=True)
class CorridorPath:
    """A :func:`corridor_search` result: the path (its expansions: blocks and cells) and where."""

    path: GridPath
    outcome: CorridorOutcome


@numba.njit(**KERNEL)
def _block_fields(free, cost, use_cost, rows, cols, block):
    """Per padded block (flat): whether it holds a free cell, and its crossing factor.

    The factor is the least mean factor along a row or a column of the block whose cells are
    all free (what a path crossing the block straight pays per cell), else the mean factor of
    its free cells. Blocks past the grid's last row or column have only the cells inside it.
    """
    block_rows, block_cols = -(-rows // block), -(-cols // block)
    passable = np.zeros((block_rows + 2) * (block_cols + 2), dtype=np.bool_)
    factors = np.ones(passable.size, dtype=np.float32)
    for b_row in range(block_rows):
        for b_col in range(block_cols):
            r0, c0 = b_row * block, b_col * block
            r1, c1 = min(r0 + block, rows), min(c0 + block, cols)
            total, count, best = 0.0, 0, np.inf
            for r in range(r0, r1):  # rows of the block, and its free cells
                line, whole = 0.0, True
                for c in range(c0, c1):
                    i = (r + 1) * (cols + 2) + c + 1
                    factor = cost[i] if use_cost else 1.0
                    if free[i]:
                        total += factor
                        count += 1
                        line += factor
                    else:
                        whole = False
                if whole:
                    best = min(best, line / (c1 - c0))
            for c in range(c0, c1):  # columns of the block
                line, whole = 0.0, True
                for r in range(r0, r1):
                    i = (r + 1) * (cols + 2) + c + 1
                    line += cost[i] if use_cost else 1.0
                    whole = whole and free[i]
                if whole:
                    best = min(best, line / (r1 - r0))
            if count > 0:
                b = (b_row + 1) * (block_cols + 2) + b_col + 1
                passable[b] = True
                factors[b] = best if best < np.inf else total / count
    return passable, factors


def _exit_table() -> np.ndarray:
    """Block step bits of a cell's step bits, per place of the cell in its block.

    The place is ``3 * row_side + col_side``, a side being 0 on the block's first row (or
    column), 2 on its last, 1 between: a step leaves the block only across a side it is on.
    """
    table = np.zeros((9, 256), dtype=np.uint8)
    for place in range(9):
        row_side, col_side = divmod(place, 3)
        for k, (d_row, d_col) in enumerate(MOVE_STEPS.tolist()):
            out_row = d_row if (row_side, d_row) in ((0, -1), (2, 1)) else 0
            out_col = d_col if (col_side, d_col) in ((0, -1), (2, 1)) else 0
            if out_row or out_col:
                with_k = (np.arange(256) >> k) & 1 == 1
                table[place, with_k] |= _STEP_BIT[out_row + 1, out_col + 1]
    return table


_EXITS = _exit_table()


@numba.njit(**KERNEL)
def _block_steps(moves, exits, row_side, col_side, block, block_cols, size):
    """Per padded block (flat), bit k set where a fine step leads from it to its k-th neighbour.

    ``moves`` are the fine grid's step bits (padded, flat); the block bits are their images,
    read from ``exits`` by the place of each cell in its block (``row_side``, ``col_side``).
    """
    rows, cols = row_side.size, col_side.size
    bits = np.zeros(size, dtype=np.uint8)
    for r in range(rows):
        first = (r // block + 1) * (block_cols + 2) + 1
        for c in range(cols):
            place = 3 * row_side[r] + col_side[c]
            if place != 4:  # a cell inside its block has no step out of it
                allowed = moves[(r + 1) * (cols + 2) + c + 1]
                bits[first + c // block] |= exits[place, allowed]
    return bits


def _sides(count: int, block: int) -> np.ndarray:
    """Per row (or column): 0 on a block's first, 2 on its last, 1 between."""
    inside = np.arange(count) % block
    return np.where(inside == 0, 0, np.where(inside == block - 1, 2, 1)).astype(np.int64)


@dataclass(frozen=True, eq=False)
class BlockGrid:
    """A search grid coarsened to square blocks of ``block_cells`` cells a side.

    A block is passable when it holds a free cell, and a step joins two blocks where a step
    of the fine grid joins a cell of one to a cell of the other: every fine path maps to a
    block route, so where the blocks have no route the fine grid has no path. A block's cost
    factor is what a path crossing it straight pays per cell (see :func:`_block_fields`), so
    that the block route keeps to the streets the cell route would take. ``row_block`` and
    ``col_block`` give the block of a padded fine cell, as :class:`planner.search.astar.Band`
    reads them.

    >>> free = np.ones((6, 6), dtype=bool)
    >>> free[:, 2] = False  # a wall down the middle of the second column of blocks
    >>> blocks = BlockGrid.of(SearchGrid.of(free), 4)
    >>> (blocks.coarse.rows, blocks.coarse.cols), bool(blocks.coarse.is_free(1, 0))
    ((2, 2), True)
    """

    coarse: SearchGrid
    block_cells: int
    row_block: np.ndarray
    col_block: np.ndarray

    @classmethod
    def of(cls, fine: SearchGrid, block_cells: int) -> BlockGrid:
        """The blocks of ``fine``, with a scratch pool of their own for the block searches."""
        block = int(block_cells)
        block_rows, block_cols = -(-fine.rows // block), -(-fine.cols // block)
        passable, factors = _block_fields(
            fine.free, fine.cost, fine.use_cost, fine.rows, fine.cols, block
        )
        shape = (block_rows + 2, block_cols + 2)
        if block < 2:
            raise ValueError(f"blocks need at least 2 cells a side, not {block}")
        steps = _block_steps(
            fine.moves,
            _EXITS,
            _sides(fine.rows, block),
            _sides(fine.cols, block),
            block,
            block_cols,
            passable.size,
        )
        passable, factors = passable.reshape(shape), factors.reshape(shape)
        coarse = SearchGrid.of(
            passable[1:-1, 1:-1], factors[1:-1, 1:-1] if fine.use_cost else None, moves=steps
        )
        row_block = ((np.arange(fine.rows + 2) - 1) // block + 1) * (block_cols + 2)
        col_block = (np.arange(fine.cols + 2) - 1) // block + 1
        return cls(coarse, block, row_block.astype(np.int64), col_block.astype(np.int64))

    @property
    def nbytes(self) -> int:
        """Most memory the blocks hold: their arrays and their scratch pool's idle sets."""
        arrays = self.coarse.nbytes + self.row_block.nbytes + self.col_block.nbytes
        return int(arrays + self.coarse.scratch.nbytes)

    def block_of(self, cell: tuple[int, int]) -> tuple[int, int]:
        """The (unpadded) block of an unpadded fine cell."""
        return (int(cell[0]) // self.block_cells, int(cell[1]) // self.block_cells)

    def band(self, route: np.ndarray, band_blocks: int) -> Band:
        """The blocks within ``band_blocks`` (a square) of a block route (N x 2, unpadded)."""
        marked = np.zeros(self.coarse.free.size, dtype=np.uint8)
        _mark_around(route, self.coarse.cols + 2, int(band_blocks), marked)
        return Band(marked, self.row_block, self.col_block)


@numba.njit(**KERNEL)
def _mark_around(route, padded_cols, reach, marked):
    """Mark the padded blocks within ``reach`` of each route block (clipped to the grid)."""
    padded_rows = marked.size // padded_cols
    for i in range(route.shape[0]):
        row, col = route[i, 0] + 1, route[i, 1] + 1
        for r in range(max(row - reach, 0), min(row + reach, padded_rows - 1) + 1):
            for c in range(max(col - reach, 0), min(col + reach, padded_cols - 1) + 1):
                marked[r * padded_cols + c] = 1


def corridor_search(
    fine: SearchGrid,
    blocks: BlockGrid,
    start: tuple[int, int],
    goal: tuple[int, int],
    band_blocks: int,
    deadline: Deadline | None = None,
) -> CorridorPath:
    """A path of ``fine`` from ``start`` to ``goal``: blocks first, then cells in their band.

    Raises :class:`GoalUnreachableError` when the blocks have no route (then the cells have
    none); falls back to the whole grid when the band holds no path. The expansions counted
    are those of the block search and of the cell search that found the path (not those of
    a band search that found none). ``deadline`` is checked by each search.

    >>> free = np.ones((12, 12), dtype=bool)
    >>> free[0:6, 6] = False  # a wall down from the top, open below row 5
    >>> fine = SearchGrid.of(free)
    >>> found = corridor_search(fine, BlockGrid.of(fine, 4), (0, 0), (0, 11), 1)
    >>> found.outcome.value, found.path.cells[-1].tolist()
    ('band', [0, 11])

    Down to row 9 the wall leaves the band (block rows 0 and 1) without a path: the blocks
    of the wall's column hold free cells on both sides, so the block route runs straight
    through, and the whole grid finds the way round below.

    >>> free[0:10, 6] = False
    >>> fine = SearchGrid.of(free)
    >>> found = corridor_search(fine, BlockGrid.of(fine, 4), (0, 0), (0, 11), 1)
    >>> found.outcome.value, int(found.path.cells[:, 0].max())
    ('whole_grid', 10)
    """
    try:
        route = astar_search(
            blocks.coarse, blocks.block_of(start), blocks.block_of(goal), deadline=deadline
        )
    except GoalUnreachableError:
        raise GoalUnreachableError(f"no free path joins cell {start} and cell {goal}") from None
    band = blocks.band(route.cells, band_blocks)
    outcome = CorridorOutcome.BAND
    try:
        found = astar_search(fine, start, goal, deadline=deadline, band=band)
    except GoalUnreachableError:
        outcome = CorridorOutcome.WHOLE_GRID
        found = astar_search(fine, start, goal, deadline=deadline)
    expanded = route.expanded_nodes + found.expanded_nodes
    return CorridorPath(GridPath(found.cells, found.cost, found.length_cells, expanded), outcome)
