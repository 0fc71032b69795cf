"""Safe intervals of grid cells, computed lazily: when each cell centre keeps the separation.

Each track is cut into linear pieces from the departure time ``t0`` on, and a coarse mask of
blocks names the movers whose pieces may come within reach of each block
(:mod:`planner.moving.pieces`); it is built once per search, so a cell in a block no mover
reaches costs the search nothing. A cell in a reached block is resolved when the search first
touches it (:func:`resolve`): for each piece of the movers its block names, the times its centre
is closer than the required separation are the roots of a quadratic (exact), and its safe
intervals are the complement of their union in ``[t0, inf)``. Two bit masks per resolved cell
name the movers that come within the longest grid step of the separation (edges there are
checked exactly against them) and within the repulsion's danger distance, and two time windows
(the hull of the times any of them is that near, exact roots too) say when: a step into the cell
outside its edge window keeps the separation (every point of a step is within the longest step
of the centre), and outside its danger window the repulsion there is zero. A piece gone before
the UAV could get near a cell (at cruise speed from its start) is skipped there.

Zones with periods close cells too (:mod:`planner.timed.zone_cells`, which marks their blocks):
a cell one closes is unsafe in its windows, merged with the movers' unsafe times.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numba
import numpy as np

from planner.core.jit import HOT_KERNEL, INLINE
from planner.geometry.grid import Grid
from planner.geometry.primitives import point_segment_distance
from planner.moving.movers import MoverPack
from planner.moving.pieces import (
    BLOCK,
    S_DANGER,
    S_EDGE,
    S_MIN_X,
    S_MIN_Y,
    S_OX,
    S_OY,
    S_RES,
    S_SPEED,
    S_T0,
    block_index,
    cut_pieces,
    mark_blocks,
    mover_bit,
)
from planner.search.timed_scratch import doubled, interval_room
from planner.timed.zone_cells import ZoneTable, mark_zone_blocks

__all__ = ["CLEAR", "SafeIntervals", "resolve", "safe_intervals"]

CLEAR = -1  # status of a resolved cell no mover comes near and no zone closes
_SHRINK_S = 1e-6  # safe intervals are narrowed by this much at each end (float safety)
# cells resolved before the search kernel first checks its room: start and goal, twice (the
# static shortcut of planner.timed.search resolves them, then SIPP again on the pool's status)
_ENDPOINT_RESOLVES = 4


@dataclass(frozen=True, eq=False)
class SafeIntervals:
    """The lazily filled safe intervals of one search (padded grid, blocked border).

    ``status[cell]`` is 0 while unresolved, :data:`CLEAR` for a cell no mover comes near, else
    ``1 + r`` for record ``r``: its intervals are ``lower[records[r, 0]:records[r, 1]]`` to
    ``upper[...]`` (``cells`` names the cell of each), ``masks[r]`` its edge and near movers,
    ``windows[r]`` when they are that near (edge from, to, danger from, to; empty as inf, -inf).
    ``counts`` holds the records and intervals used; :meth:`grown` makes room for more.
    ``zone_cells``, ``zone_offsets`` and ``zone_windows`` are the cells zones with periods
    close and when (:class:`planner.timed.zone_cells.ZoneTable`; empty without such zones).
    """

    scalars: np.ndarray
    pieces: np.ndarray
    piece_offsets: np.ndarray
    required_m: np.ndarray
    blocks: np.ndarray
    block_cols: int
    status: np.ndarray
    records: np.ndarray
    masks: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    cells: np.ndarray
    counts: np.ndarray
    scratch: np.ndarray
    windows: np.ndarray
    zone_cells: np.ndarray
    zone_offsets: np.ndarray
    zone_windows: np.ndarray

    @property
    def count(self) -> int:
        """Number of stored intervals."""
        return int(self.counts[1])

    @property
    def per_cell(self) -> int:
        """The most intervals one cell can have (one more than its pieces and zone windows)."""
        return self.scratch.shape[1]

    def arrays(self) -> tuple:
        """The fields, in their order: the order :func:`resolve` and the search kernel take."""
        return tuple(getattr(self, field.name) for field in fields(self))

    def grown(self) -> SafeIntervals:
        """A copy with twice the room for records and intervals (the used part kept)."""
        used = self.count
        return replace(
            self,
            records=doubled(self.records, len(self.records), np.zeros),
            masks=doubled(self.masks, len(self.masks), np.zeros),
            windows=doubled(self.windows, len(self.windows)),
            lower=doubled(self.lower, used),
            upper=doubled(self.upper, used),
            cells=doubled(self.cells, used),
        )


@numba.njit(**INLINE)
def _inside(ox, oy, wx, wy, radius):
    """When ``|o + w s| < radius`` (``s`` from the piece's start): the roots, or (0, -1)."""
    a = wx * wx + wy * wy
    if a == 0:
        return (0.0, np.inf) if ox * ox + oy * oy < radius * radius else (0.0, -1.0)
    b = 2 * (ox * wx + oy * wy)
    disc = b * b - 4 * a * (ox * ox + oy * oy - radius * radius)
    if disc <= 0:
        return 0.0, -1.0
    root = math.sqrt(disc)
    return (-b - root) / (2 * a), (-b + root) / (2 * a)


@numba.njit(**INLINE)
def _insert(scratch, count, lo, hi):
    """Insert the unsafe time ``(lo, hi)`` among ``count`` sorted by start: the new count."""
    i = count
    while i > 0 and scratch[0, i - 1] > lo:
        scratch[0, i], scratch[1, i] = scratch[0, i - 1], scratch[1, i - 1]
        i -= 1
    scratch[0, i], scratch[1, i] = lo, hi
    return count + 1


@numba.njit(**HOT_KERNEL)
def resolve(cell, row, col, lazy):
    """Resolve a padded cell at unpadded ``(row, col)``: its status (:data:`CLEAR` or ``1 + r``).

    The caller makes sure there is room for one more record and :attr:`SafeIntervals.per_cell`
    more intervals.
    """
    scalars, pieces, piece_offsets, required, blocks, block_cols, status, records, masks, \
        lower, upper, cells, counts, scratch, windows, zone_cells, zone_offsets, \
        zone_windows = lazy  # fmt: skip
    bits = blocks[block_index(row, col, block_cols)]
    if bits == 0:
        status[cell] = CLEAR
        return CLEAR
    res, t0, speed = scalars[S_RES], scalars[S_T0], scalars[S_SPEED]
    edge_reach, danger = scalars[S_EDGE], scalars[S_DANGER]
    cx = scalars[S_MIN_X] + (col + 0.5) * res
    cy = scalars[S_MIN_Y] + (row + 0.5) * res
    from_origin = math.hypot(cx - scalars[S_OX], cy - scalars[S_OY])
    earliest = t0 + (from_origin - edge_reach) / speed
    edge, near = np.uint64(0), np.uint64(0)
    edge_lo, edge_hi, near_lo, near_hi = np.inf, -np.inf, np.inf, -np.inf
    unsafe = 0
    for k in range(piece_offsets.shape[0] - 1):
        bit = mover_bit(k)
        if (bits & bit) == 0:
            continue
        req = required[k]
        reach = req + max(edge_reach, danger)
        for n in range(piece_offsets[k], piece_offsets[k + 1]):
            ta, tb, px, py = pieces[n, 1], pieces[n, 2], pieces[n, 3], pieces[n, 4]
            dist = point_segment_distance(cx, cy, px, py, pieces[n, 5], pieces[n, 6])
            if dist > reach:
                continue
            ox, oy, wx, wy = px - cx, py - cy, pieces[n, 7], pieces[n, 8]
            _, leaves = _inside(ox, oy, wx, wy, reach)
            if min(tb, ta + leaves) < earliest:
                continue  # gone before the UAV can be near
            if dist <= req + edge_reach:
                edge |= bit
                s1, s2 = _inside(ox, oy, wx, wy, req + edge_reach)
                edge_lo, edge_hi = min(edge_lo, ta + s1), max(edge_hi, min(tb, ta + s2))
            if dist <= req + danger:
                near |= bit
                s1, s2 = _inside(ox, oy, wx, wy, req + danger)
                near_lo, near_hi = min(near_lo, ta + s1), max(near_hi, min(tb, ta + s2))
            if dist >= req:
                continue
            s1, s2 = _inside(ox, oy, wx, wy, req)
            lo, hi = max(ta, ta + s1), min(tb, ta + s2)
            if hi <= lo:
                continue
            unsafe = _insert(scratch, unsafe, lo, hi)
    closed = 0  # windows of zones that close the cell
    z = np.searchsorted(zone_cells, cell)
    if z < zone_cells.shape[0] and zone_cells[z] == cell:
        for w in range(zone_offsets[z], zone_offsets[z + 1]):
            lo, hi = max(zone_windows[w, 0], t0), zone_windows[w, 1]
            if hi > lo:
                unsafe = _insert(scratch, unsafe, lo, hi)
                closed += 1
    if edge == 0 and near == 0 and closed == 0:
        status[cell] = CLEAR
        return CLEAR
    r, q = counts[0], counts[1]
    records[r, 0] = q
    masks[r, 0], masks[r, 1] = edge, near
    windows[r, 0], windows[r, 1], windows[r, 2], windows[r, 3] = edge_lo, edge_hi, near_lo, near_hi
    if unsafe == 0:
        lower[q], upper[q], cells[q] = t0, np.inf, cell
        q += 1
    free_from = t0
    for i in range(unsafe):
        lo, hi = scratch[0, i], scratch[1, i]
        if lo - _SHRINK_S > free_from + _SHRINK_S:
            lower[q], upper[q], cells[q] = free_from + _SHRINK_S, lo - _SHRINK_S, cell
            q += 1
        free_from = max(free_from, hi)
    if unsafe and free_from < np.inf:
        lower[q], upper[q], cells[q] = free_from + _SHRINK_S, np.inf, cell
        q += 1
    records[r, 1] = q
    counts[0], counts[1] = r + 1, q
    status[cell] = r + 1
    return r + 1


def safe_intervals(
    movers: MoverPack,
    grid: Grid,
    t0_s: float,
    danger_m: float,
    origin: tuple[float, float, float] = (0.0, 0.0, math.inf),
    room: int | None = None,
    status: np.ndarray | None = None,
    zones: ZoneTable | None = None,
) -> SafeIntervals:
    """The lazy safe intervals of every cell from ``t0_s`` on (none resolved yet).

    ``origin`` (start x, y and cruise speed) lets cells skip the movers gone before the UAV
    could get near them; ``room`` is the first number of records kept room for (by default
    :func:`planner.search.timed_scratch.interval_room` of the padded grid's cells; never less
    than the endpoints' cells need, as they are resolved before the search checks its room);
    ``status`` (zero, one per padded cell) is the array to fill (a pool's), else a new one;
    ``zones`` the cells that zones with periods close
    (:func:`planner.timed.zone_cells.zone_table`).

    >>> from planner.moving.tracks import Track
    >>> from planner.core.types import Bounds
    >>> grid = Grid.over(Bounds(0, 0, 5, 1), 1.0)
    >>> still = Track.from_samples("pole", 0.4, [(0.0, (2.5, 0.5)), (4.0, (2.5, 0.5))])
    >>> found = safe_intervals(MoverPack.of([still], 0.5), grid, 0.0, 0.0)
    >>> [int(resolve(8 + c, 0, c, found.arrays())) for c in range(5)]  # all near it: records
    [1, 2, 3, 4, 5]
    >>> [int(end - first) for first, end in found.records[:5]]  # safe intervals: none at (0, 2)
    [1, 1, 0, 1, 1]
    >>> found.lower[:4].tolist(), found.upper[:4].tolist()  # the others are always safe
    ([0.0, 0.0, 0.0, 0.0], [inf, inf, inf, inf])
    """
    diagonal_m = grid.resolution_m * math.sqrt(2.0)
    scalars = np.array([*grid.frame, t0_s, diagonal_m, danger_m, *origin], dtype=float)
    pieces, piece_offsets = cut_pieces(movers.arrays(), grid.rows, grid.cols, scalars)
    block_cols = -(-grid.cols // BLOCK)
    blocks = np.zeros(block_cols * -(-grid.rows // BLOCK), dtype=np.uint64)
    if movers.count:
        mark_blocks(pieces, movers.required_m, grid.rows, grid.cols, scalars, blocks, block_cols)
    zones = ZoneTable.empty() if zones is None else zones
    mark_zone_blocks(zones.cells, grid.cols, blocks, block_cols)
    size = (grid.rows + 2) * (grid.cols + 2)
    room = max(interval_room(size) if room is None else room, _ENDPOINT_RESOLVES)
    per_cell = len(pieces) + 1 + zones.most_per_cell
    stored = max(2 * room, _ENDPOINT_RESOLVES * per_cell)  # intervals: room for the endpoints
    return SafeIntervals(
        scalars=scalars,
        pieces=pieces,
        piece_offsets=piece_offsets,
        required_m=movers.required_m,
        blocks=blocks,
        block_cols=block_cols,
        status=np.zeros(size, dtype=np.int32) if status is None else status,
        records=np.zeros((room, 2), dtype=np.int64),
        masks=np.zeros((room, 2), dtype=np.uint64),
        lower=np.empty(stored),
        upper=np.empty(stored),
        cells=np.empty(stored, dtype=np.int64),
        counts=np.zeros(2, dtype=np.int64),
        scratch=np.empty((2, per_cell)),
        windows=np.empty((room, 4)),
        zone_cells=zones.cells,
        zone_offsets=zones.offsets,
        zone_windows=zones.windows,
    )
