"""The cells a zone with periods closes while it holds, and their windows, as SIPP reads them.

A zone's cells on a search grid are the cells the search may use without the zone that its
map alone (:class:`planner.problem.zone_windows.TimedZone`) takes away: the cells that are no
node with it (within the required clearance, as the static rasteriser and field mark them),
and both ends of every step it takes away (a step into such a cell, or one that cuts the
clearance's corner). Closing both ends keeps every step that the zone forbids out of its
windows: the UAV leaves a step's first cell and reaches its last outside them, so only a
window shorter than one step's flight could fall inside the step (the plan's exact check of
:mod:`planner.problem.zone_times` then holds that zone throughout). Each such cell is unsafe
in every window of the zones that close it (:mod:`planner.timed.intervals` merges them with
the movers' unsafe times). The table is sorted by cell, windows by start, so a cell's windows
are found by bisection.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.moving.pieces import BLOCK
from planner.problem.problem import PlanningProblem
from planner.search.astar import MOVE_STEPS, SearchGrid

__all__ = ["ZONE_BIT", "ZoneTable", "mark_zone_blocks", "zone_table"]

ZONE_BIT = np.uint64(1) << np.uint64(63)  # a block with cells a zone closes


@dataclass(frozen=True, eq=False)
class ZoneTable:
    """Padded cells (ascending), ``offsets`` into ``windows`` (rows of start, end seconds).

    The windows of ``cells[i]`` are ``windows[offsets[i]:offsets[i + 1]]``, by start.
    """

    cells: np.ndarray
    offsets: np.ndarray
    windows: np.ndarray

    @classmethod
    def empty(cls) -> ZoneTable:
        """No zone: no cell."""
        return cls(np.zeros(0, np.int64), np.zeros(1, np.int64), np.zeros((0, 2)))

    @property
    def most_per_cell(self) -> int:
        """The most windows one cell has (0 without zones)."""
        return int(np.diff(self.offsets).max()) if len(self.cells) else 0

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(cells, offsets, windows)``, as the kernels take them."""
        return (self.cells, self.offsets, self.windows)


def zone_table(problem: PlanningProblem, search: SearchGrid, fine: bool) -> ZoneTable:
    """The cells of ``search`` (the problem's search or, with ``fine``, move grid) its zones close.

    ``search`` is the grid without the zones; each zone's own grid is the same kind.
    """
    if not problem.timed_zones:
        return ZoneTable.empty()
    required = problem.required_clearance_m
    cells, windows = [], []
    for zone in problem.timed_zones:
        alone = zone.alone
        with_zone = alone.move_grid(required, None) if fine else alone.search_grid(required, None)
        closed = np.flatnonzero(_closed(search, with_zone))
        for window in zone.windows_s:
            cells.append(closed)
            windows.append(np.broadcast_to(np.asarray(window, dtype=float), (len(closed), 2)))
    return _table(np.concatenate(cells), np.concatenate(windows))


def _closed(search: SearchGrid, with_zone: SearchGrid) -> np.ndarray:
    """Padded flat mask: nodes of ``search`` the zone takes, and both ends of steps it takes."""
    closed = search.free & ~with_zone.free
    padded_cols = search.cols + 2
    for k, (d_row, d_col) in enumerate(MOVE_STEPS.tolist()):
        bit = np.uint8(1 << k)
        taken = np.flatnonzero(((search.moves & bit) != 0) & ((with_zone.moves & bit) == 0))
        closed[taken] = True
        closed[taken + d_row * padded_cols + d_col] = True
    return closed


def _table(cells: np.ndarray, windows: np.ndarray) -> ZoneTable:
    """Rows of (cell, window) gathered: sorted by cell, then start; one row range per cell."""
    order = np.lexsort((windows[:, 0], cells))
    cells, windows = cells[order], windows[order]
    unique, starts = np.unique(cells, return_index=True)
    offsets = np.append(starts, len(cells)).astype(np.int64)
    return ZoneTable(unique.astype(np.int64), offsets, np.ascontiguousarray(windows))


def mark_zone_blocks(cells: np.ndarray, cols: int, blocks: np.ndarray, block_cols: int) -> None:
    """Set :data:`ZONE_BIT` on the blocks of the padded ``cells`` (``blocks``: the movers' mask).

    The top bit, shared with mover 63: a superset, as movers beyond 64 share bits, so that a
    search without movers resolves the zones' cells. Without such zones nothing changes.
    """
    if len(cells) == 0:
        return
    rows, columns = cells // (cols + 2) - 1, cells % (cols + 2) - 1
    blocks[(rows // BLOCK) * block_cols + columns // BLOCK] |= ZONE_BIT
