"""The clearance field: a lower bound (metres) on each cell centre's distance to any obstacle.

First from the grid: the raster is conservative (every obstacle point lies in a blocked cell,
see :mod:`planner.geometry.raster`), so the distance between centres minus half a cell
diagonal never overestimates. Free cells whose bound is below ``refine_below_m`` then get their
exact distance to the polygons' edges, found edge by edge over the cells near each edge.

A large field (:data:`_MIN_SPLIT_CELLS`) is made on the cores this process may run on (at
most :data:`_MAX_PARTS`): the distance transform's pass along the columns in bands of columns,
then bands of rows of at most :data:`_BAND_CELLS` cells, each on its own (the pass along its
rows, its nearest edges, its refinement), as many at once as there are cores, every kernel
releasing the GIL. A band's working arrays (20 B a cell) live only while it is made, so the
transient memory is that of the bands in flight, not of the whole field. Every cell is
computed by the same arithmetic whatever the bands, so the field is the same to the bit on any
number of cores and bands.
"""

from __future__ import annotations

import math
import os
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numba
import numpy as np

from planner.core.jit import KERNEL
from planner.geometry.grid import Grid
from planner.geometry.primitives import point_segment_distance, point_segment_sq
from planner.geometry.raster import Raster

__all__ = ["clearance_field"]

_SAFETY_M = 1e-6  # float rounding never lifts a refined bound above the true distance
_MIN_SPLIT_CELLS = 250_000  # a smaller field is made in one band
_BAND_CELLS = 1 << 19  # the most cells of a band of rows in a larger field
_MAX_PARTS = 4


def clearance_field(
    raster: Raster, grid: Grid, refine_below_m: float = 4.0, *, bands: int | None = None
) -> np.ndarray:
    """Lower bound (float32, metres) on the distance from each cell centre to any obstacle.

    Blocked cells get a negative value; with no obstacle at all the field is ``inf``.
    ``bands``: the bands of rows (by default as the module docstring says); the bands of
    columns are as many, up to one per core.

    >>> import shapely
    >>> from planner.geometry.grid import Bounds
    >>> from planner.geometry.raster import rasterise
    >>> grid = Grid.over(Bounds(0, 0, 5, 1), resolution_m=1.0)
    >>> field = clearance_field(rasterise(grid, [shapely.box(0.0, 0.0, 0.6, 1.0)]), grid)
    >>> np.round(field, 2)
    array([[-0.71,  0.9 ,  1.9 ,  2.9 ,  3.9 ]], dtype=float32)
    """
    blocked = raster.blocked
    if not blocked.any():
        return np.full(blocked.shape, np.inf, dtype=np.float32)
    rows, cols = blocked.shape
    cores = _cores() if rows * cols >= _MIN_SPLIT_CELLS else 1
    if bands is None:
        bands = 1 if cores == 1 else max(cores, math.ceil(rows * cols / _BAND_CELLS))
    bands = max(1, min(bands, rows))
    res = grid.resolution_m
    # A refined cell's nearest blocked centre is within refine_below_m / res + half a diagonal
    # (cells), and an edge passes within half a diagonal of that centre: this reach finds it.
    reach_cells = refine_below_m / res + 1.5
    column = np.empty((rows, cols), dtype=np.int32)
    field = np.empty((rows, cols), dtype=np.float32)
    segments = raster.edges.segments

    def columns(band: tuple[int, int]) -> None:
        _column_distances(blocked, column, *band)

    def band_of_rows(band: tuple[int, int]) -> None:
        low, high = band
        best_sq = np.empty((high - low, cols))
        bound = np.empty((high - low, cols))
        _grid_bounds(blocked, column, low, high, res, refine_below_m, bound, best_sq)
        best_edge = np.full((high - low, cols), -1, dtype=np.int32)
        _nearest_edges(best_sq, best_edge, low, *segments, reach_cells)
        _refine(bound, best_sq, best_edge, low, *segments, reach_cells, res, _SAFETY_M)
        field[low:high] = bound

    _run(columns, _bands(cols, min(bands, cores)), cores)
    _run(band_of_rows, _bands(rows, bands), cores)
    return field


def _cores() -> int:
    """The cores this process may run on (a container's cpuset), up to four."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return max(1, min(cores or 1, _MAX_PARTS))


def _bands(count: int, parts: int) -> list[tuple[int, int]]:
    """``count`` indices in ``parts`` contiguous bands, as even as they go."""
    edges = np.linspace(0, count, parts + 1).round().astype(int)
    return [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:], strict=True) if b > a]


_POOL: dict[int, ThreadPoolExecutor] = {}  # by process: a forked child makes its own
_POOL_LOCK = threading.Lock()


def _pool() -> ThreadPoolExecutor:
    with _POOL_LOCK:
        pid = os.getpid()
        if pid not in _POOL:
            _POOL[pid] = ThreadPoolExecutor(_MAX_PARTS - 1, thread_name_prefix="clearance")
        return _POOL[pid]


def _run(
    work: Callable[[tuple[int, int]], None], bands: list[tuple[int, int]], at_once: int
) -> None:
    """``work`` on every band, ``at_once`` at a time: this thread and the pool take the next."""
    pending, lock = iter(bands), threading.Lock()

    def drain() -> None:
        while True:
            with lock:
                band = next(pending, None)
            if band is None:
                return
            work(band)

    others = [_pool().submit(drain) for _ in range(min(at_once, len(bands)) - 1)]
    try:
        drain()
    finally:
        for done in others:
            done.result()


@numba.njit(**KERNEL)
def _column_distances(blocked, column, c0, c1):
    """Columns ``c0:c1`` of the distance (cells) from each centre to a blocked one in its column.

    Integer steps down, then up; capped at one more than the grid's rows plus columns.
    """
    rows, cols = blocked.shape
    far = rows + cols + 1  # farther (cells) than any blocked centre along a column
    for c in range(c0, c1):
        column[0, c] = 0 if blocked[0, c] else far
    for r in range(1, rows):  # row by row (memory order)
        for c in range(c0, c1):
            column[r, c] = 0 if blocked[r, c] else min(column[r - 1, c] + 1, far)
    for r in range(rows - 2, -1, -1):
        for c in range(c0, c1):
            column[r, c] = min(column[r, c], column[r + 1, c] + 1)


@numba.njit(**KERNEL)
def _grid_bounds(blocked, column, r0, r1, res, refine_below_m, bound, best_sq):
    """Rows ``r0:r1``: the grid's bound (m) of each cell, ``best_sq`` inf where to refine, else -1.

    The bound is the distance between the cell's centre and the nearest blocked centre (an
    exact Euclidean distance transform: Felzenszwalb and Huttenlocher's lower envelope of
    parabolas along each row over :func:`_column_distances`) less half a cell diagonal; a cell
    is refined when it is free and its bound is below ``refine_below_m``.
    """
    rows, cols = blocked.shape
    far = rows + cols + 1
    half_diagonal_m = res * math.sqrt(0.5)
    big = float(rows + cols) ** 2 + 1.0
    sites = np.empty(cols, dtype=np.int64)
    starts = np.empty(cols + 1)
    heights = np.empty(cols)
    for r in range(r0, r1):
        for c in range(cols):
            g = column[r, c]
            heights[c] = float(g) * g if g < far else big
        count = 0
        sites[0] = 0
        starts[0], starts[1] = -np.inf, np.inf
        for q in range(1, cols):
            lifted = heights[q] + q * q
            while True:
                p = sites[count]
                s = (lifted - (heights[p] + p * p)) / (2.0 * (q - p))
                if s <= starts[count] and count > 0:
                    count -= 1
                    continue
                break
            if s <= starts[count]:  # count == 0: the new parabola replaces the first
                sites[0] = q
                starts[1] = np.inf
                continue
            count += 1
            sites[count] = q
            starts[count] = s
            starts[count + 1] = np.inf
        k = 0
        for c in range(cols):
            while starts[k + 1] < c:
                k += 1
            d = c - sites[k]
            value = math.sqrt(d * d + heights[sites[k]]) * res - half_diagonal_m
            bound[r - r0, c] = value
            refined = not blocked[r, c] and value < refine_below_m
            best_sq[r - r0, c] = np.inf if refined else -1.0


@numba.njit(**KERNEL)
def _nearest_edges(best_sq, best_edge, r_first, u0, v0, u1, v1, reach):
    """Per cell to refine (``best_sq`` finite), the nearest edge within ``reach`` cells.

    The band holds rows ``r_first`` on. Edge by edge, row by row over the band's cells whose
    centres may lie within ``reach`` of it: the work is about the edges' length times the
    reach, not the refined cells times the cells around each. ``best_sq`` holds squared
    distances (cells), ``best_edge`` the edges.
    """
    rows, cols = best_sq.shape
    for e in range(len(u0)):
        a_u, a_v, b_u, b_v = u0[e], v0[e], u1[e], v1[e]
        du, dv = b_u - a_u, b_v - a_v
        r0 = max(int(math.floor(min(a_v, b_v) - reach)), r_first)
        r1 = min(int(math.floor(max(a_v, b_v) + reach)), r_first + rows - 1)
        for r in range(r0, r1 + 1):
            y = r + 0.5
            t_lo, t_hi = 0.0, 1.0
            if dv != 0.0:  # the part of the edge within ``reach`` of this row's centre line
                t_a, t_b = (y - reach - a_v) / dv, (y + reach - a_v) / dv
                t_lo, t_hi = max(min(t_a, t_b), 0.0), min(max(t_a, t_b), 1.0)
            elif abs(a_v - y) > reach:
                continue
            if t_lo > t_hi:
                continue
            u_lo, u_hi = a_u + t_lo * du, a_u + t_hi * du
            c0 = max(int(math.floor(min(u_lo, u_hi) - reach)), 0)
            c1 = min(int(math.floor(max(u_lo, u_hi) + reach)), cols - 1)
            for c in range(c0, c1 + 1):
                held = best_sq[r - r_first, c]
                if held < 0.0:  # not refined
                    continue
                d2 = point_segment_sq(c + 0.5, y, a_u, a_v, b_u, b_v)
                if d2 < held:
                    best_sq[r - r_first, c] = d2
                    best_edge[r - r_first, c] = e


@numba.njit(**KERNEL)
def _refine(bound, best_sq, best_edge, r_first, u0, v0, u1, v1, cap_cells, res, safety_m):
    """Raise each refined cell's bound to its exact edge distance (at most ``cap_cells``)."""
    rows, cols = bound.shape
    for r in range(rows):
        for c in range(cols):
            if best_sq[r, c] < 0.0:
                continue
            nearest = cap_cells
            e = best_edge[r, c]
            if e >= 0:
                y = r_first + r + 0.5
                d = point_segment_distance(c + 0.5, y, u0[e], v0[e], u1[e], v1[e])
                nearest = min(d, cap_cells)
            bound[r, c] = max(bound[r, c], nearest * res - safety_m)
