"""Safe intervals of grid cells: when each cell centre keeps the separation from every mover.

Each track is cut into linear pieces from the departure time ``t0`` on (the hold before its
first sample, the segments between samples, and the constant-velocity ray after the last,
clipped where it leaves the map for good). Cells near a piece are visited by sweeping a window
along it; for each, the times its centre is closer than the required separation are the roots
of a quadratic (exact). A cell's safe intervals are the complement of the union of those
times in ``[t0, inf)``; cells no piece comes near have the single interval ``[t0, inf)`` and
are not stored. Two bit masks per cell name the movers (bit ``k % 64``) that ever come within
the longest grid step of the separation (edges there are checked exactly against them) and
within the repulsion's danger distance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from planner.grid import Grid
from planner.movers import MoverPack

__all__ = ["SafeIntervals", "mover_bit", "safe_intervals"]

_SHRINK_S = 1e-6  # safe intervals are narrowed by this much at each end (float safety)


@dataclass(frozen=True, eq=False)
class SafeIntervals:
    """Safe intervals on the padded grid (a blocked border, as the A* kernel uses).

    ``slot[cell]`` is 0 for a cell that is always safe, else ``1 + i`` where the cell's
    intervals are ``lower[offsets[i]:offsets[i + 1]]`` to ``upper[...]`` (``cells`` names
    the cell of each interval); ``edge_movers`` and ``near_movers`` are the per-cell bit masks
    of the movers that come within a grid step of the separation and within the danger
    distance.
    """

    slot: np.ndarray
    offsets: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    cells: np.ndarray
    edge_movers: np.ndarray
    near_movers: np.ndarray

    @property
    def count(self) -> int:
        """Number of stored intervals."""
        return len(self.lower)


@numba.njit(inline="always")
def mover_bit(k):
    """The bit of mover ``k`` in the masks (movers beyond 64 share bits: a superset)."""
    return np.uint64(1) << np.uint64(k % 64)


@numba.njit(inline="always")
def _point_segment(cx, cy, px, py, qx, qy):
    dx, dy = qx - px, qy - py
    dd = dx * dx + dy * dy
    s = 0.0 if dd == 0 else min(max(((cx - px) * dx + (cy - py) * dy) / dd, 0.0), 1.0)
    return math.hypot(cx - px - s * dx, cy - py - s * dy)


@numba.njit(inline="always")
def _exit(value, speed, low, high):
    """Time until a coordinate moving at ``speed`` leaves ``[low, high]`` for good."""
    if speed > 0:
        return (high - value) / speed
    if speed < 0:
        return (low - value) / speed
    return np.inf


@numba.njit(inline="always")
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


@numba.njit(nogil=True, cache=True)
def _piece(times, positions, offsets, velocities, k, p, t0, box):
    """Piece ``p`` of track ``k`` from ``t0`` on: (ok, ta, tb, px, py, wx, wy)."""
    lo, hi = offsets[k], offsets[k + 1]
    last = hi - lo - 1
    if p == -1:  # held at the first position until the first sample
        if times[lo] <= t0:
            return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        return True, t0, times[lo], positions[lo, 0], positions[lo, 1], 0.0, 0.0
    if p < last:
        i = lo + p
        ta, tb = times[i], times[i + 1]
        if tb <= t0:
            return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        wx = (positions[i + 1, 0] - positions[i, 0]) / (tb - ta)
        wy = (positions[i + 1, 1] - positions[i, 1]) / (tb - ta)
        start = max(ta, t0)
        px = positions[i, 0] + wx * (start - ta)
        py = positions[i, 1] + wy * (start - ta)
        return True, start, tb, px, py, wx, wy
    i = hi - 1
    start = max(times[i], t0)
    wx, wy = velocities[k, 0], velocities[k, 1]
    px = positions[i, 0] + wx * (start - times[i])
    py = positions[i, 1] + wy * (start - times[i])
    if wx == 0 and wy == 0:
        return True, start, np.inf, px, py, 0.0, 0.0
    exit_s = min(_exit(px, wx, box[0], box[2]), _exit(py, wy, box[1], box[3]))
    if exit_s <= 0:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    return True, start, start + exit_s, px, py, wx, wy


@numba.njit(nogil=True, cache=True)
def _sweep(
    movers,
    rows,
    cols,
    min_x,
    min_y,
    res,
    t0,
    edge_reach,
    danger,
    origin,
    limits,
    stamp,
    masks,
    free,
):  # noqa: E501
    """Unsafe (cell, from, to) triples of every piece of every track.

    ``origin`` is (x, y, speed): a cell ``c`` cannot be entered before
    ``t0 + |c - origin| / speed``, nor an edge into it left one step earlier, so a piece that
    is within reach of ``c`` only before then is skipped there. Only cells in ``limits``
    (first row, end row, first column, end column) are visited.
    """
    times, positions, offsets, velocities, required = movers
    ox0, oy0, speed = origin
    step_s = edge_reach / speed
    near = np.uint8(2)
    pc = cols + 2
    cap = 1024
    cells = np.empty(cap, dtype=np.int64)
    t_in, t_out = np.empty(cap), np.empty(cap)
    n, uid = 0, 0
    for k in range(offsets.shape[0] - 1):
        req = required[k]
        reach = req + max(edge_reach, danger)
        box = (min_x - reach, min_y - reach, min_x + cols * res + reach, min_y + rows * res + reach)
        for p in range(-1, offsets[k + 1] - offsets[k]):
            ok, ta, tb, px, py, wx, wy = _piece(
                times, positions, offsets, velocities, k, p, t0, box
            )
            if not ok:
                continue
            uid += 1
            span = 0.0 if tb == np.inf else tb - ta
            qx, qy = px + wx * span, py + wy * span
            spacing = max(res, reach)
            samples = int(math.ceil(math.hypot(qx - px, qy - py) / spacing)) + 1
            win = reach + 0.5 * spacing
            mover_speed = math.hypot(wx, wy)
            for si in range(samples):
                f = si / (samples - 1) if samples > 1 else 0.0
                sx, sy = px + f * (qx - px), py + f * (qy - py)
                if mover_speed > 0:  # skip the window if the mover left it before the UAV can come
                    passes = ta + f * span
                    leaves = passes + (win + reach) / mover_speed
                    nearest = math.hypot(sx - ox0, sy - oy0) - win
                    if leaves < t0 + nearest / speed - step_s:
                        continue
                c0 = max(limits[2], int(math.floor((sx - win - min_x) / res)))
                c1 = min(limits[3] - 1, int(math.floor((sx + win - min_x) / res)))
                r0 = max(limits[0], int(math.floor((sy - win - min_y) / res)))
                r1 = min(limits[1] - 1, int(math.floor((sy + win - min_y) / res)))
                for r in range(r0, r1 + 1):
                    for c in range(c0, c1 + 1):
                        cid = (r + 1) * pc + c + 1
                        if stamp[cid] == uid:
                            continue
                        stamp[cid] = uid
                        cx, cy = min_x + (c + 0.5) * res, min_y + (r + 0.5) * res
                        dist = _point_segment(cx, cy, px, py, qx, qy)
                        if dist > reach:
                            continue
                        ox, oy = px - cx, py - cy
                        _, leaves = _inside(ox, oy, wx, wy, reach)
                        earliest = t0 + math.hypot(cx - ox0, cy - oy0) / speed - step_s
                        if min(tb, ta + leaves) < earliest:
                            continue  # gone before the UAV can be near
                        if free[cid] != 0:
                            free[cid] = near
                        if dist <= req + edge_reach:
                            masks[0, cid] |= mover_bit(k)
                        if dist <= req + danger:
                            masks[1, cid] |= mover_bit(k)
                        if dist >= req:
                            continue
                        s1, s2 = _inside(ox, oy, wx, wy, req)
                        lo, hi = max(ta, ta + s1), min(tb, ta + s2)
                        if hi <= lo:
                            continue
                        if n == cap:
                            cap *= 2
                            cells, t_in, t_out = _grow(cells, t_in, t_out, n, cap)
                        cells[n], t_in[n], t_out[n] = cid, lo, hi
                        n += 1
    return cells[:n], t_in[:n], t_out[:n]


@numba.njit(nogil=True, cache=True)
def _grow(cells, t_in, t_out, n, cap):
    new_cells = np.empty(cap, dtype=np.int64)
    new_in, new_out = np.empty(cap), np.empty(cap)
    new_cells[:n], new_in[:n], new_out[:n] = cells[:n], t_in[:n], t_out[:n]
    return new_cells, new_in, new_out


@numba.njit(nogil=True, cache=True)
def _complement(cells, t_in, t_out, t0, slot):
    """Safe intervals per cell from its unsafe ones; fills ``slot``, returns the CSR arrays."""
    by_time = np.argsort(t_in)
    order = by_time[np.argsort(cells[by_time], kind="mergesort")]
    n = len(order)
    offsets = np.zeros(n + 1, dtype=np.int64)
    lower, upper = np.empty(n + 1), np.empty(n + 1)
    group_cells = np.empty(n, dtype=np.int64)
    groups, count, i = 0, 0, 0
    while i < n:
        cell = cells[order[i]]
        group_cells[groups] = cell
        groups += 1
        slot[cell] = groups
        free_from = t0
        while i < n and cells[order[i]] == cell:
            lo, hi = t_in[order[i]], t_out[order[i]]
            if lo - _SHRINK_S > free_from + _SHRINK_S:
                lower[count], upper[count] = free_from + _SHRINK_S, lo - _SHRINK_S
                count += 1
                if count == lower.shape[0]:
                    lower, upper = _grow2(lower, upper, count)
            free_from = max(free_from, hi)
            i += 1
        if free_from < np.inf:
            lower[count], upper[count] = free_from + _SHRINK_S, np.inf
            count += 1
            if count == lower.shape[0]:
                lower, upper = _grow2(lower, upper, count)
        offsets[groups] = count
    interval_cells = np.empty(count, dtype=np.int64)
    for group in range(groups):
        interval_cells[offsets[group] : offsets[group + 1]] = group_cells[group]
    return offsets[: groups + 1].copy(), lower[:count].copy(), upper[:count].copy(), interval_cells


@numba.njit(nogil=True, cache=True)
def _grow2(lower, upper, count):
    new_lower, new_upper = np.empty(2 * count), np.empty(2 * count)
    new_lower[:count], new_upper[:count] = lower[:count], upper[:count]
    return new_lower, new_upper


def safe_intervals(
    movers: MoverPack,
    grid: Grid,
    t0_s: float,
    danger_m: float,
    free: np.ndarray,
    origin: tuple[float, float, float] = (0.0, 0.0, math.inf),
    limits: tuple[int, int, int, int] | None = None,
) -> SafeIntervals:
    """The safe intervals of every cell from ``t0_s`` on, and the mover masks.

    ``free`` (the padded uint8 mask the search uses, flat) is marked in place: 2 on every free
    cell a mover comes near (where masks or intervals may be non-zero). Without movers the
    arrays are placeholders the search never reads. ``origin`` (start x, y and cruise speed)
    lets cells skip the movers gone before the UAV could get near them; ``limits`` (rows and
    columns, end excluded) bound the cells computed (a search kept inside them).

    >>> from planner.tracks import Track
    >>> from planner.types import Bounds
    >>> grid = Grid.over(Bounds(0, 0, 5, 1), 1.0)
    >>> still = Track.from_samples("pole", 0.4, [(0.0, (2.5, 0.5)), (4.0, (2.5, 0.5))])
    >>> free = np.ones(21, dtype=np.uint8)
    >>> found = safe_intervals(MoverPack.of([still], 0.5), grid, 0.0, 0.0, free)
    >>> found.slot.reshape(3, 7)[1].tolist()  # padded row 1: cells within 0.9 m
    [0, 0, 0, 1, 0, 0, 0]
    >>> found.lower.tolist(), found.upper.tolist()  # held forever: never safe again
    ([], [])
    """
    if movers.count == 0:
        empty = np.zeros(1, dtype=np.uint64)
        none = np.zeros(0)
        return SafeIntervals(np.zeros(1, np.int32), np.zeros(1, np.int64), none, none,
                             np.zeros(0, np.int64), empty, empty)  # fmt: skip
    size = (grid.rows + 2) * (grid.cols + 2)
    stamp = np.zeros(size, dtype=np.int32)
    masks = np.zeros((2, size), dtype=np.uint64)
    slot = np.zeros(size, dtype=np.int32)
    cells, t_in, t_out = _sweep(
        movers.arrays(), grid.rows, grid.cols, grid.min_x, grid.min_y, grid.resolution_m,
        float(t0_s), grid.resolution_m * math.sqrt(2.0), float(danger_m), origin,
        limits or (0, grid.rows, 0, grid.cols), stamp, masks, free,
    )  # fmt: skip
    offsets, lower, upper, interval_cells = _complement(cells, t_in, t_out, float(t0_s), slot)
    return SafeIntervals(slot, offsets, lower, upper, interval_cells, masks[0], masks[1])
