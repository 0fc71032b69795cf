"""Movers cut into linear pieces from the departure time, and the coarse mask of where they reach.

Each track is cut into linear pieces from ``t0`` on (the hold before its first sample, the
segments between samples, and the constant-velocity ray after the last, clipped where it leaves
the map for good): rows of :data:`PIECE` numbers. A coarse mask of blocks of :data:`BLOCK` x
:data:`BLOCK` cells names the movers (bit ``k % 64``) whose pieces may come within reach of a
block, built by sweeping each piece. :mod:`planner.timed.intervals` resolves cells from both.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from planner.core.jit import IEEE_KERNEL, INLINE
from planner.geometry.sampling import axis_exit

__all__ = ["BLOCK", "PIECE", "block_index", "cut_pieces", "mark_blocks", "mover_bit"]

BLOCK = 8  # cells per side of a block of the coarse mask (a power of two)
_SHIFT = 3
# scalars: min_x, min_y, resolution, t0, edge reach, danger, origin x, origin y, speed
S_MIN_X, S_MIN_Y, S_RES, S_T0, S_EDGE, S_DANGER, S_OX, S_OY, S_SPEED = range(9)
# pieces: mover, from, to, start x, y, end x, y, velocity x, y
PIECE = 9


@numba.njit(**INLINE)
def mover_bit(k):
    """The bit of mover ``k`` in the masks (movers beyond 64 share bits: a superset)."""
    return np.uint64(1) << np.uint64(k % 64)


@numba.njit(**INLINE)
def block_index(row, col, block_cols):
    """The coarse block of an unpadded cell."""
    return (row >> _SHIFT) * block_cols + (col >> _SHIFT)


@numba.njit(**IEEE_KERNEL)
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
    exit_s = min(axis_exit(px, wx, box[0], box[2]), axis_exit(py, wy, box[1], box[3]))
    if exit_s <= 0:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    return True, start, start + exit_s, px, py, wx, wy


@numba.njit(**IEEE_KERNEL)
def cut_pieces(movers, rows, cols, scalars):
    """Every track's pieces from ``t0`` (rows of :data:`PIECE`) and each track's offsets."""
    times, positions, offsets, velocities, required = movers
    min_x, min_y, res, t0 = scalars[S_MIN_X], scalars[S_MIN_Y], scalars[S_RES], scalars[S_T0]
    count = offsets.shape[0] - 1
    table = np.empty((offsets[count] + count, PIECE))
    starts = np.zeros(count + 1, dtype=np.int64)
    n = 0
    for k in range(count):
        reach = required[k] + max(scalars[S_EDGE], scalars[S_DANGER])
        box = (min_x - reach, min_y - reach, min_x + cols * res + reach, min_y + rows * res + reach)
        for p in range(-1, offsets[k + 1] - offsets[k]):
            ok, ta, tb, px, py, wx, wy = _piece(
                times, positions, offsets, velocities, k, p, t0, box
            )
            if not ok:
                continue
            span = 0.0 if tb == np.inf else tb - ta
            table[n, 0], table[n, 1], table[n, 2] = k, ta, tb
            table[n, 3], table[n, 4] = px, py
            table[n, 5], table[n, 6] = px + wx * span, py + wy * span
            table[n, 7], table[n, 8] = wx, wy
            n += 1
        starts[k + 1] = n
    return table[:n].copy(), starts


@numba.njit(**IEEE_KERNEL)
def mark_blocks(pieces, required, rows, cols, scalars, blocks, block_cols):
    """Set each block's bit of every mover that may come within reach of one of its cells.

    A window sweeps each piece in steps of a block; a window the mover has left before the UAV
    could come near it (at cruise speed from the origin) is skipped.
    """
    min_x, min_y, res, t0 = scalars[S_MIN_X], scalars[S_MIN_Y], scalars[S_RES], scalars[S_T0]
    ox0, oy0, speed = scalars[S_OX], scalars[S_OY], scalars[S_SPEED]
    step_s = scalars[S_EDGE] / speed
    block_m = BLOCK * res
    block_rows = blocks.shape[0] // block_cols
    for n in range(pieces.shape[0]):
        k = int(pieces[n, 0])
        ta, tb, px, py = pieces[n, 1], pieces[n, 2], pieces[n, 3], pieces[n, 4]
        qx, qy, wx, wy = pieces[n, 5], pieces[n, 6], pieces[n, 7], pieces[n, 8]
        reach = required[k] + max(scalars[S_EDGE], scalars[S_DANGER])
        span = 0.0 if tb == np.inf else tb - ta
        samples = int(math.ceil(math.hypot(qx - px, qy - py) / block_m)) + 1
        win = reach + 0.5 * block_m
        mover_speed = math.hypot(wx, wy)
        bit = mover_bit(k)
        for si in range(samples):
            f = si / (samples - 1) if samples > 1 else 0.0
            sx, sy = px + f * (qx - px), py + f * (qy - py)
            if mover_speed > 0:
                leaves = ta + f * span + (win + reach) / mover_speed
                nearest = math.hypot(sx - ox0, sy - oy0) - win
                if leaves < t0 + nearest / speed - step_s:
                    continue
            c0 = max(0, int(math.floor((sx - win - min_x) / res)))
            c1 = min(cols - 1, int(math.floor((sx + win - min_x) / res)))
            r0 = max(0, int(math.floor((sy - win - min_y) / res)))
            r1 = min(rows - 1, int(math.floor((sy + win - min_y) / res)))
            if c1 < c0 or r1 < r0:
                continue
            for br in range(r0 >> _SHIFT, min(r1 >> _SHIFT, block_rows - 1) + 1):
                for bc in range(c0 >> _SHIFT, min(c1 >> _SHIFT, block_cols - 1) + 1):
                    blocks[br * block_cols + bc] |= bit
