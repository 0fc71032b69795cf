"""Fields over the grid: clearance (a lower bound, in metres) and the repulsive potential."""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from planner.core.jit import IEEE_KERNEL, KERNEL
from planner.geometry.grid import Grid
from planner.geometry.primitives import point_segment_distance, point_segment_sq
from planner.geometry.raster import Raster

__all__ = ["PotentialCost", "clearance_field", "repulsive_potential", "step_cost_multiplier"]

_SAFETY_M = 1e-6  # float rounding never lifts a refined bound above the true distance


def clearance_field(raster: Raster, grid: Grid, refine_below_m: float = 4.0) -> np.ndarray:
    """Lower bound (float32, metres) on the distance from each cell centre to any obstacle.

    First from the grid: the raster is conservative (every obstacle point lies in a blocked
    cell, see :mod:`planner.geometry.raster`), so the distance between centres minus half a cell
    diagonal never overestimates. Free cells whose bound is below ``refine_below_m`` then get
    their exact distance to the polygons' edges, found edge by edge over the cells near each
    edge (:func:`_nearest_edges`). Blocked cells get a negative
    value; with no obstacle at all the field is ``inf``.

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
    res = grid.resolution_m
    # A refined cell's nearest blocked centre is within refine_below_m / res + half a diagonal
    # (cells), and an edge passes within half a diagonal of that centre: this reach finds it.
    reach_cells = refine_below_m / res + 1.5
    field, best_sq = _grid_bounds(blocked, res, res * math.sqrt(0.5), refine_below_m)
    best_edge = np.full(blocked.shape, -1, dtype=np.int32)
    edges = raster.edges
    _nearest_edges(best_sq, best_edge, *edges.segments, reach_cells)
    _refine(field, best_sq, best_edge, *edges.segments, reach_cells, res, _SAFETY_M)
    return field.astype(np.float32)


@numba.njit(**KERNEL)
def _grid_bounds(blocked, res, half_diagonal_m, refine_below_m):
    """The grid's bound (m) of each cell, and ``best_sq``: inf where to refine, else -1.

    The bound is the distance between the cell's centre and the nearest blocked centre (an
    exact Euclidean distance transform) less half a cell diagonal; a cell is refined when it is
    free and its bound is below ``refine_below_m``.
    """
    squared = _squared_distance_cells(blocked)
    rows, cols = blocked.shape
    field = np.empty((rows, cols))
    best_sq = np.empty((rows, cols))
    for r in range(rows):
        for c in range(cols):
            bound = math.sqrt(squared[r, c]) * res - half_diagonal_m
            field[r, c] = bound
            best_sq[r, c] = -1.0 if blocked[r, c] or bound >= refine_below_m else np.inf
    return field, best_sq


@numba.njit(**KERNEL)
def _squared_distance_cells(blocked):
    """Squared distance (cells) from each centre to the nearest blocked centre (exact EDT).

    Felzenszwalb and Huttenlocher's two passes: along each column (integer steps, down then
    up), then the lower envelope of parabolas along each row; about ten operations per cell.
    """
    rows, cols = blocked.shape
    far = rows + cols + 1  # farther (cells) than any blocked centre along a column
    column = np.empty((rows, cols), dtype=np.int32)
    for c in range(cols):
        column[0, c] = 0 if blocked[0, c] else far
    for r in range(1, rows):  # row by row (memory order)
        for c in range(cols):
            column[r, c] = 0 if blocked[r, c] else min(column[r - 1, c] + 1, far)
    for r in range(rows - 2, -1, -1):
        for c in range(cols):
            column[r, c] = min(column[r, c], column[r + 1, c] + 1)
    big = float(rows + cols) ** 2 + 1.0
    out = np.empty((rows, cols))
    sites = np.empty(cols, dtype=np.int64)
    starts = np.empty(cols + 1)
    heights = np.empty(cols)
    for r in range(rows):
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
            out[r, c] = d * d + heights[sites[k]]
    return out


@numba.njit(**KERNEL)
def _nearest_edges(best_sq, best_edge, u0, v0, u1, v1, reach):
    """Per cell to refine (``best_sq`` finite), the nearest edge within ``reach`` cells.

    Edge by edge, row by row over the cells whose centres may lie within ``reach`` of it: the
    work is about the edges' length times the reach, not the refined cells times the cells
    around each. ``best_sq`` holds squared distances (cells), ``best_edge`` the edges.
    """
    rows, cols = best_sq.shape
    for e in range(len(u0)):
        a_u, a_v, b_u, b_v = u0[e], v0[e], u1[e], v1[e]
        du, dv = b_u - a_u, b_v - a_v
        r0 = max(int(math.floor(min(a_v, b_v) - reach)), 0)
        r1 = min(int(math.floor(max(a_v, b_v) + reach)), rows - 1)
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
                held = best_sq[r, c]
                if held < 0.0:  # not refined
                    continue
                d2 = point_segment_sq(c + 0.5, y, a_u, a_v, b_u, b_v)
                if d2 < held:
                    best_sq[r, c] = d2
                    best_edge[r, c] = e


@numba.njit(**KERNEL)
def _refine(field, best_sq, best_edge, u0, v0, u1, v1, cap_cells, res, safety_m):
    """Raise each refined cell's bound to its exact edge distance (at most ``cap_cells``)."""
    rows, cols = field.shape
    for r in range(rows):
        for c in range(cols):
            if best_sq[r, c] < 0.0:
                continue
            nearest = cap_cells
            e = best_edge[r, c]
            if e >= 0:
                d = point_segment_distance(c + 0.5, r + 0.5, u0[e], v0[e], u1[e], v1[e])
                nearest = min(d, cap_cells)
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


class PotentialCost(NamedTuple):
    """What weights an A* step: the repulsion's ``weight`` and the danger band's.

    A cell's factor is ``1 + weight * repulsion + band_weight * [clearance < danger_m]``
    (:func:`step_cost_multiplier`). The band's weight is the price of a metre flown within
    the danger distance, in metres of length: the share of length there is what it buys down.
    """

    danger_m: float
    floor_m: float
    weight: float
    band_weight: float = 0.0


def step_cost_multiplier(clearance_m: np.ndarray, cost: PotentialCost) -> np.ndarray:
    """Per-cell factor (float32) applied to A* step lengths (:class:`PotentialCost`).

    One pass over the cells (:func:`_step_factors`) in the float32 arithmetic of
    :func:`repulsive_potential`, the band added in float64 before the factor is rounded to
    float32: the numbers of ``1 + weight * repulsive_potential(...) + band``, bit for bit.

    >>> step_cost_multiplier(np.array([1.0, 6.0]), PotentialCost(6.0, 1.0, 2.0)).round(4)
    array([1.6944, 1.    ], dtype=float32)
    >>> step_cost_multiplier(np.array([1.0, 6.0]), PotentialCost(6.0, 1.0, 2.0, 0.1)).round(4)
    array([1.7944, 1.    ], dtype=float32)
    """
    clearance = np.ascontiguousarray(clearance_m, dtype=np.float32)
    out = np.empty(clearance.shape, dtype=np.float32)
    rates = np.array([cost.danger_m, cost.floor_m, 1.0 / cost.danger_m, cost.weight], np.float32)
    _step_factors(clearance.reshape(-1), rates, float(cost.band_weight), out.reshape(-1))
    return out


@numba.njit(**IEEE_KERNEL)
def _step_factors(clearance, rates, band_weight, out):
    """``out[i] = 1 + weight * 0.5 * (1/d - 1/rho)**2 (d < rho) + band (clearance < rho)``.

    ``rates`` are rho, the floor of ``d``, ``1/rho`` and the weight, in float32; ``d`` is the
    clearance held at the floor. The repulsion is float32 throughout, the band float64.
    """
    danger, floor, inverse, weight = rates[0], rates[1], rates[2], rates[3]
    one, half, zero = np.float32(1.0), np.float32(0.5), np.float32(0.0)
    for i in range(clearance.size):
        c = clearance[i]
        d = c if c > floor else floor
        potential = zero
        if d < danger:
            x = one / d - inverse
            potential = half * (x * x)
        band = band_weight if c < danger else 0.0
        out[i] = np.float32(np.float64(one + weight * potential) + band)
