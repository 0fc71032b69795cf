"""Fields over the grid: clearance (a lower bound, in metres) and the repulsive potential."""

from __future__ import annotations

import math

import numba
import numpy as np

from planner.grid import Grid
from planner.raster import Raster

__all__ = ["clearance_field", "repulsive_potential", "step_cost_multiplier"]

_SAFETY_M = 1e-6  # float rounding never lifts a refined bound above the true distance


def clearance_field(raster: Raster, grid: Grid, refine_below_m: float = 4.0) -> np.ndarray:
    """Lower bound (float32, metres) on the distance from each cell centre to any obstacle.

    First from the grid: the raster is conservative (every obstacle point lies in a blocked
    cell, see :mod:`planner.raster`), so the distance between centres minus half a cell
    diagonal never overestimates. Free cells whose bound is below ``refine_below_m`` then get
    their exact distance to the polygons' edges, searched outwards cell by cell through the
    raster's cell -> edge index until no nearer edge can remain. Blocked cells get a negative
    value; with no obstacle at all the field is ``inf``.

    >>> import shapely
    >>> from planner.grid import Bounds
    >>> from planner.raster import rasterise
    >>> grid = Grid.over(Bounds(0, 0, 5, 1), resolution_m=1.0)
    >>> field = clearance_field(rasterise(grid, [shapely.box(0.0, 0.0, 0.6, 1.0)]), grid)
    >>> np.round(field, 2)
    array([[-0.71,  0.9 ,  1.9 ,  2.9 ,  3.9 ]], dtype=float32)
    """
    blocked = raster.blocked
    if not blocked.any():
        return np.full(blocked.shape, np.inf, dtype=np.float32)
    res = grid.resolution_m
    field = np.sqrt(_squared_distance_cells(blocked)) * res - res * math.sqrt(0.5)
    reach_cells = refine_below_m / res + 2.5  # the nearest edge of a cell to refine is closer
    offsets = _offsets_by_distance(math.ceil(reach_cells))
    edges = raster.edges
    _refine(
        field, blocked, raster.cell_start, raster.edge_ids,
        edges.u0, edges.v0, edges.u1, edges.v1, *offsets, refine_below_m, res, _SAFETY_M,
    )  # fmt: skip
    return field.astype(np.float32)


@numba.njit(nogil=True, cache=True)
def _squared_distance_cells(blocked):
    """Squared distance (cells) from each centre to the nearest blocked centre (exact EDT).

    Felzenszwalb and Huttenlocher's two passes: along each column, then the lower envelope of
    parabolas along each row; about ten operations per cell.
    """
    rows, cols = blocked.shape
    big = float(rows + cols) ** 2 + 1.0
    column = np.empty((rows, cols))
    last = np.full(cols, -1, dtype=np.int64)
    for r in range(rows):  # row by row (memory order), one "last blocked row" per column
        for c in range(cols):
            if blocked[r, c]:
                last[c] = r
            column[r, c] = r - last[c] if last[c] >= 0 else np.inf
    last[:] = -1
    for r in range(rows - 1, -1, -1):
        for c in range(cols):
            if blocked[r, c]:
                last[c] = r
            if last[c] >= 0:
                column[r, c] = min(column[r, c], last[c] - r)
    out = np.empty((rows, cols))
    sites = np.empty(cols, dtype=np.int64)
    starts = np.empty(cols + 1)
    heights = np.empty(cols)
    for r in range(rows):
        for c in range(cols):
            g = column[r, c]
            heights[c] = g * g if g < np.inf else big
        count = 0
        sites[0] = 0
        starts[0], starts[1] = -np.inf, np.inf
        for q in range(1, cols):
            while True:
                p = sites[count]
                s = ((heights[q] + q * q) - (heights[p] + p * p)) / (2.0 * (q - p))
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
            out[r, c] = d * d + heights[sites[k]]
    return out


def _offsets_by_distance(radius: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cell offsets (rows, cols) within ``radius`` cells, nearest first, with their distance."""
    span = np.arange(-radius, radius + 1)
    rows, cols = (a.ravel() for a in np.meshgrid(span, span, indexing="ij"))
    distance = np.hypot(rows, cols)
    keep = distance <= radius
    order = np.argsort(distance[keep], kind="stable")
    return rows[keep][order], cols[keep][order], distance[keep][order]


@numba.njit(nogil=True, cache=True)
def _segment_distance(x, y, u0, v0, u1, v1):
    du, dv = u1 - u0, v1 - v0
    length2 = du * du + dv * dv
    t = 0.0 if length2 == 0.0 else min(max(((x - u0) * du + (y - v0) * dv) / length2, 0.0), 1.0)
    return math.hypot(x - (u0 + t * du), y - (v0 + t * dv))


@numba.njit(nogil=True, cache=True)
def _nearest_edge(r, c, cell_start, edge_ids, u0, v0, u1, v1, off_r, off_c, off_d, rows, cols):
    """Distance (cells) from the centre of (r, c) to the nearest indexed edge, or a lower bound."""
    half = math.sqrt(0.5)
    x, y = c + 0.5, r + 0.5
    best = np.inf
    for k in range(len(off_d)):
        if off_d[k] - half >= best:  # every edge point in the rest is at least this far
            return best
        rr, cc = r + off_r[k], c + off_c[k]
        if rr < 0 or rr >= rows or cc < 0 or cc >= cols:
            continue
        cell = rr * cols + cc
        for j in range(cell_start[cell], cell_start[cell + 1]):
            e = edge_ids[j]
            best = min(best, _segment_distance(x, y, u0[e], v0[e], u1[e], v1[e]))
    return min(best, off_d[-1] - half)


@numba.njit(nogil=True, cache=True)
def _refine(field, blocked, cell_start, edge_ids, u0, v0, u1, v1, off_r, off_c, off_d,
            below_m, res, safety_m):  # fmt: skip
    rows, cols = blocked.shape
    for r in range(rows):
        for c in range(cols):
            if blocked[r, c] or field[r, c] >= below_m:
                continue
            nearest = _nearest_edge(
                r, c, cell_start, edge_ids, u0, v0, u1, v1, off_r, off_c, off_d, rows, cols
            )
            field[r, c] = max(field[r, c], nearest * res - safety_m)


def repulsive_potential(
    clearance_m: np.ndarray, danger_distance_m: float, floor_m: float
) -> np.ndarray:
    """The APF repulsion ``0.5 * (1/d - 1/rho)**2`` for ``d < rho``, else 0 (unit gain).

    ``d`` is the clearance, held at ``floor_m`` or above so that the field stays finite.

    >>> repulsive_potential(np.array([1.0, 2.0, 6.0, 9.0]), 6.0, 1.0).round(4)
    array([0.3472, 0.0556, 0.    , 0.    ])
    """
    d = np.maximum(clearance_m, floor_m)
    potential = 0.5 * (1.0 / d - 1.0 / danger_distance_m) ** 2
    return np.where(d < danger_distance_m, potential, 0.0)


def step_cost_multiplier(
    clearance_m: np.ndarray, danger_distance_m: float, floor_m: float, weight: float
) -> np.ndarray:
    """Per-cell factor ``1 + weight * potential`` (float32) applied to A* step lengths.

    >>> step_cost_multiplier(np.array([1.0, 6.0]), 6.0, 1.0, weight=2.0).round(4)
    array([1.6944, 1.    ], dtype=float32)
    """
    potential = repulsive_potential(clearance_m, danger_distance_m, floor_m)
    return (1.0 + weight * potential).astype(np.float32)
