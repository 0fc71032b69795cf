"""Reading the clearance field at world points: smooth values, gradients and safe lower bounds.

The field holds, at each cell centre, a lower bound on the distance to the nearest obstacle.
Distance is 1-Lipschitz, so at any point ``x`` the true clearance is at least
``L(c) - |x - c|`` for every centre ``c``; :func:`guaranteed_clearance` takes the best of the
four centres around ``x``. These numba functions are shared by the APF and smoothing kernels.

A line-of-sight check (:func:`segment_keeps`) reads a coarser field first: the smallest value
of each block of cells (:func:`block_minimum`). Where a block's minimum already proves that
every sample inside it passes, the samples there are not read one by one; the answer is the
same as sampling them all.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from planner.core.jit import IEEE_KERNEL, INLINE
from planner.geometry.primitives import cell_index

__all__ = [
    "BLOCK_CELLS",
    "axis_exit",
    "bilinear",
    "block_minimum",
    "gradient",
    "guaranteed_clearance",
    "segment_clearance",
    "segment_clearance_below",
    "segment_keeps",
]

BLOCK_CELLS = 8  # side of the blocks of :func:`block_minimum`, in cells
# a point is at most half a cell diagonal from the centre of the cell that holds it (with room
# for rounding): the bound from that centre alone is at least its value less this many cells
_NEAREST_CENTRE_CELLS = 0.70711


@numba.njit(**IEEE_KERNEL)
def _corner(field, min_x, min_y, res, x, y):
    """Lower-left surrounding centre (row, col), clamped, and the fractions towards the next."""
    rows, cols = field.shape
    u = (x - min_x) / res - 0.5
    v = (y - min_y) / res - 0.5
    col = min(max(int(math.floor(u)), 0), cols - 2) if cols > 1 else 0
    row = min(max(int(math.floor(v)), 0), rows - 2) if rows > 1 else 0
    return row, col, u - col, v - row


@numba.njit(**IEEE_KERNEL)
def bilinear(field, min_x, min_y, res, x, y):
    """Bilinear interpolation of the field at a world point (clamped to the grid)."""
    row, col, fu, fv = _corner(field, min_x, min_y, res, x, y)
    if field.shape[0] < 2 or field.shape[1] < 2:
        return float(field[row, col])
    fu = min(max(fu, 0.0), 1.0)
    fv = min(max(fv, 0.0), 1.0)
    low = field[row, col] * (1 - fu) + field[row, col + 1] * fu
    high = field[row + 1, col] * (1 - fu) + field[row + 1, col + 1] * fu
    return low * (1 - fv) + high * fv


@numba.njit(**IEEE_KERNEL)
def gradient(field, min_x, min_y, res, x, y):
    """Central-difference gradient (d/dx, d/dy) of the interpolated field."""
    h = 0.5 * res
    gx = bilinear(field, min_x, min_y, res, x + h, y) - bilinear(field, min_x, min_y, res, x - h, y)
    gy = bilinear(field, min_x, min_y, res, x, y + h) - bilinear(field, min_x, min_y, res, x, y - h)
    return gx / (2 * h), gy / (2 * h)


@numba.njit(**IEEE_KERNEL)
def guaranteed_clearance(field, min_x, min_y, res, x, y):
    """A lower bound on the true clearance at a world point: max of ``L(c) - |x - c|``."""
    row, col, _, _ = _corner(field, min_x, min_y, res, x, y)
    best = -np.inf
    for dr in range(2):
        for dc in range(2):
            r = min(row + dr, field.shape[0] - 1)
            c = min(col + dc, field.shape[1] - 1)
            cx = min_x + (c + 0.5) * res
            cy = min_y + (r + 0.5) * res
            bound = field[r, c] - math.hypot(x - cx, y - cy)
            best = max(best, bound)
    return best


@numba.njit(**IEEE_KERNEL)
def segment_clearance(field, min_x, min_y, res, ax, ay, bx, by, stop_below):  # noqa: E501
    """A lower bound on the clearance of every point of segment a-b.

    Samples every quarter cell; points between samples are within half a spacing of one.
    Returns early (with a value below ``stop_below``) as soon as the bound drops under it.
    """
    length = math.hypot(bx - ax, by - ay)
    spacing = 0.25 * res
    samples = max(1, int(math.ceil(length / spacing)))
    slack = 0.5 * length / samples
    lowest = np.inf
    for i in range(samples + 1):
        t = i / samples
        bound = guaranteed_clearance(
            field, min_x, min_y, res, ax + t * (bx - ax), ay + t * (by - ay)
        )
        lowest = min(lowest, bound - slack)
        if lowest < stop_below:
            return lowest
    return lowest


@numba.njit(**IEEE_KERNEL)
def block_minimum(field, block):
    """The smallest field value over each ``block`` x ``block`` cells.

    >>> field = np.arange(16, dtype=np.float32).reshape(4, 4)
    >>> block_minimum(field, 2).tolist()
    [[0.0, 2.0], [8.0, 10.0]]
    """
    rows, cols = field.shape
    out = np.full(((rows + block - 1) // block, (cols + block - 1) // block), np.inf)
    for r in range(rows):
        for c in range(cols):
            out[r // block, c // block] = min(out[r // block, c // block], field[r, c])
    return out


@numba.njit(**INLINE)
def axis_exit(a, d, low, high):
    """The parameter at which ``a + t d`` leaves ``[low, high)`` along one axis (inf if never).

    With ``t`` a time and ``d`` a speed, it is the time until a moving coordinate leaves the
    interval for good (:mod:`planner.moving.pieces`).

    >>> axis_exit(1.0, 2.0, 0.0, 5.0), axis_exit(1.0, -0.5, 0.0, 5.0), axis_exit(1.0, 0.0, 0.0, 5.0)
    (2.0, 2.0, inf)
    """
    if d > 0:
        return (high - a) / d
    if d < 0:
        return (low - a) / d
    return np.inf


@numba.njit(**IEEE_KERNEL)
def _past_square(i, samples, ax, ay, dx, dy, col, row, grid, side):
    """The first sample after ``i`` that does not lie in square ``(row, col)`` of ``side`` cells.

    Where rounding puts the last sample the geometry counts in just outside, it steps back:
    sample coordinates (and so the cells that hold them) are monotone along the segment,
    so every sample between ``i`` and one held by the square is held by it too.
    """
    min_x, min_y, res, rows, cols = grid
    low_x, low_y = min_x + col * side * res, min_y + row * side * res
    span = side * res
    leave = min(1.0, axis_exit(ax, dx, low_x, low_x + span), axis_exit(ay, dy, low_y, low_y + span))
    last = max(i, min(samples, int(math.floor(leave * samples))))
    while last > i:
        t = last / samples
        if (cell_index(ax + t * dx, min_x, res, cols) // side == col
                and cell_index(ay + t * dy, min_y, res, rows) // side == row):  # fmt: skip
            break
        last -= 1
    return last + 1


@numba.njit(**IEEE_KERNEL)
def _lowest_below(field, blocks, min_x, min_y, res, ax, ay, bx, by, cap, stop_early):
    """``min(cap, segment_clearance(..., -inf))`` read with the blocks; see :func:`segment_keeps`.

    With ``stop_early`` it returns (a value below ``cap``) at the first sample below ``cap``.
    """
    rows, cols = field.shape
    length = math.hypot(bx - ax, by - ay)
    samples = max(1, int(math.ceil(length / (0.25 * res))))
    slack = 0.5 * length / samples
    inside = (
        min(ax, bx) >= min_x and min(ay, by) >= min_y
        and max(ax, bx) <= min_x + cols * res and max(ay, by) <= min_y + rows * res
    )  # fmt: skip
    proven = cap + slack + _NEAREST_CENTRE_CELLS * res + 1e-9
    grid = (min_x, min_y, res, rows, cols)
    dx, dy = bx - ax, by - ay
    lowest = cap
    i = 0
    while i <= samples:
        t = i / samples
        x, y = ax + t * dx, ay + t * dy
        if inside:
            col, row = cell_index(x, min_x, res, cols), cell_index(y, min_y, res, rows)
            brow, bcol = row // BLOCK_CELLS, col // BLOCK_CELLS
            if blocks[brow, bcol] >= proven:  # every sample in the block
                i = _past_square(i, samples, ax, ay, dx, dy, bcol, brow, grid, BLOCK_CELLS)
                continue
            if field[row, col] >= proven:  # every sample in the cell
                i = _past_square(i, samples, ax, ay, dx, dy, col, row, grid, 1)
                continue
            cx, cy = min_x + (col + 0.5) * res, min_y + (row + 0.5) * res
            if field[row, col] - math.hypot(x - cx, y - cy) - slack >= cap:
                i += 1  # that one of the four bounds already keeps it
                continue
        lowest = min(lowest, guaranteed_clearance(field, min_x, min_y, res, x, y) - slack)
        if stop_early and lowest < cap:
            return lowest
        i += 1
    return lowest


@numba.njit(**IEEE_KERNEL)
def segment_keeps(field, blocks, min_x, min_y, res, ax, ay, bx, by, needed):
    """Whether ``segment_clearance(..., needed) >= needed``: the same samples, the same answer.

    ``blocks`` is :func:`block_minimum` of ``field`` with ``BLOCK_CELLS``. A sample's bound is
    at least the value of the cell that holds it less half a cell diagonal (that cell is one
    of the four :func:`guaranteed_clearance` reads), so where a cell's value, or a block's
    minimum, less that and the sampling slack keeps ``needed``, every sample in it passes and
    the walk jumps to where the segment leaves it. Elsewhere samples are read one by one.
    """
    low = _lowest_below(field, blocks, min_x, min_y, res, ax, ay, bx, by, needed, True)
    return low >= needed


@numba.njit(**IEEE_KERNEL)
def segment_clearance_below(field, blocks, min_x, min_y, res, ax, ay, bx, by, cap):
    """``min(cap, segment_clearance(..., -inf))`` exactly, reading only the samples below ``cap``.

    The samples that the blocks or cells prove keep ``cap`` cannot lower the minimum below it.
    """
    return _lowest_below(field, blocks, min_x, min_y, res, ax, ay, bx, by, cap, False)
