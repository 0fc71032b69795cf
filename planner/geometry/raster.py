"""Conservative rasterisation of polygons in one pass over their edges; a cell -> edge index.

The cost is about the grid's cells plus the cells the (clipped) edges cross, whatever the
polygons' shape or their bounding boxes: every edge marks the cells it passes through (a
column-by-column walk) and adds its crossings of the row centre lines to a per-row winding
difference; one prefix sum per row then fills the interiors (nonzero winding, so overlapping
polygons cost nothing extra and holes stay free). :func:`edge_work` bounds that cost from the
edges alone, before any cell is touched.

Cells are half-open (``[col, col + 1)`` in cell units); a point on the grid's far edge counts in
the last cell. Every point of every polygon therefore lies in (the closure of) a blocked cell.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numba
import numpy as np
import shapely

from planner.core.jit import KERNEL
from planner.geometry.grid import Grid

__all__ = [
    "Edges",
    "Raster",
    "edge_work",
    "index_edges",
    "inside_cells",
    "polygon_edges",
    "rasterise",
    "rasterise_edges",
]


@dataclass(frozen=True)
class Edges:
    """Polygon edges in cell units of a grid (``u`` along columns, ``v`` along rows).

    ``winding`` is +1 or -1 per edge: the sign that makes exteriors count counter-clockwise
    and holes clockwise, whatever the rings' own orientation.
    """

    u0: np.ndarray
    v0: np.ndarray
    u1: np.ndarray
    v1: np.ndarray
    winding: np.ndarray

    def __len__(self) -> int:
        return len(self.u0)

    @property
    def segments(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(u0, v0, u1, v1)``: each edge's two ends, as the kernels take them."""
        return (self.u0, self.v0, self.u1, self.v1)


@dataclass(frozen=True)
class Raster:
    """The blocked mask and the edges (in the grid's cell units) that made it."""

    blocked: np.ndarray
    edges: Edges


def polygon_edges(grid: Grid, geometries: Sequence[shapely.Geometry]) -> Edges:
    """Every ring edge of the polygons, in the grid's cell units, with its winding sign.

    >>> grid = Grid.over(__import__("planner").Bounds(0, 0, 4, 4), resolution_m=2.0)
    >>> edges = polygon_edges(grid, [shapely.box(0, 0, 2, 2)])
    >>> len(edges), float(edges.u1.max()), sorted(set(edges.winding.tolist()))
    (4, 1.0, [1])
    """
    parts = shapely.get_parts(np.asarray(geometries, dtype=object))
    parts = parts[shapely.get_type_id(parts) == shapely.GeometryType.POLYGON]
    if len(parts) == 0:
        empty = np.zeros(0)
        return Edges(empty, empty, empty, empty, np.zeros(0, dtype=np.int8))
    rings, owner = shapely.get_rings(parts, return_index=True)
    exterior = np.r_[True, owner[1:] != owner[:-1]]
    coords, ring_of = shapely.get_coordinates(rings, return_index=True)
    same_ring = ring_of[1:] == ring_of[:-1]
    start, end = coords[:-1][same_ring], coords[1:][same_ring]
    edge_ring = ring_of[:-1][same_ring]
    twice_area = np.zeros(len(rings))
    np.add.at(twice_area, edge_ring, start[:, 0] * end[:, 1] - end[:, 0] * start[:, 1])
    wanted = np.where(exterior, 1, -1)
    sign = (wanted * np.where(twice_area >= 0, 1, -1)).astype(np.int8)
    res = grid.resolution_m
    return Edges(
        (start[:, 0] - grid.min_x) / res,
        (start[:, 1] - grid.min_y) / res,
        (end[:, 0] - grid.min_x) / res,
        (end[:, 1] - grid.min_y) / res,
        sign[edge_ring],
    )


def edge_work(grid: Grid, edges: Edges) -> int:
    """An upper bound on the cells the edges mark inside the grid (computed from the edges only).

    >>> grid = Grid.over(__import__("planner").Bounds(0, 0, 10, 10), resolution_m=1.0)
    >>> edge_work(grid, polygon_edges(grid, [shapely.box(-1e6, 2, 1e6, 3)]))
    24
    """
    if len(edges) == 0:
        return 0
    u_lo = np.clip(np.minimum(edges.u0, edges.u1), 0, grid.cols)
    u_hi = np.clip(np.maximum(edges.u0, edges.u1), 0, grid.cols)
    v_lo = np.clip(np.minimum(edges.v0, edges.v1), 0, grid.rows)
    v_hi = np.clip(np.maximum(edges.v0, edges.v1), 0, grid.rows)
    outside = (
        (np.maximum(edges.u0, edges.u1) < 0)
        | (np.minimum(edges.u0, edges.u1) > grid.cols)
        | (np.maximum(edges.v0, edges.v1) < 0)
        | (np.minimum(edges.v0, edges.v1) > grid.rows)
    )
    work = np.floor(u_hi) - np.floor(u_lo) + np.floor(v_hi) - np.floor(v_lo) + 2
    return int(np.sum(np.where(outside, 0, work)))


@numba.njit(**KERNEL)
def _clip(u0, v0, u1, v1, cols, rows):
    """Liang-Barsky: the parameter range [t0, t1] of the segment inside [0, cols] x [0, rows]."""
    t0, t1 = 0.0, 1.0
    du, dv = u1 - u0, v1 - v0
    for p, q in ((-du, u0), (du, cols - u0), (-dv, v0), (dv, rows - v0)):
        if p == 0.0:
            if q < 0.0:
                return 1.0, 0.0
        else:
            t = q / p
            if p < 0.0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
    return t0, t1


@numba.njit(**KERNEL)
def _mark(u0, v0, u1, v1, rows, cols, blocked, pair_cell, pair_edge, edge, count, record):
    """Mark the cells segment ``edge`` passes through; with ``record``, the (cell, edge) pairs.

    Pairs are written from ``count`` on; the new count is returned.
    """
    t0, t1 = _clip(u0, v0, u1, v1, cols, rows)
    if t0 > t1:
        return count
    au, av = u0 + t0 * (u1 - u0), v0 + t0 * (v1 - v0)
    bu, bv = u0 + t1 * (u1 - u0), v0 + t1 * (v1 - v0)
    if au > bu:
        au, av, bu, bv = bu, bv, au, av
    c0 = min(max(int(np.floor(au)), 0), cols - 1)
    c1 = min(max(int(np.floor(bu)), 0), cols - 1)
    slope = (bv - av) / (bu - au) if bu > au else 0.0
    for c in range(c0, c1 + 1):
        if bu > au:
            lo_u, hi_u = max(au, float(c)), min(bu, float(c + 1))
            va, vb = av + (lo_u - au) * slope, av + (hi_u - au) * slope
            if c == c0:
                va = av
            if c == c1:
                vb = bv
            low, high = min(av, bv), max(av, bv)  # rounding never leaves the segment's range
            va, vb = min(max(va, low), high), min(max(vb, low), high)
        else:
            va, vb = av, bv
        r0 = min(max(int(np.floor(min(va, vb))), 0), rows - 1)
        r1 = min(max(int(np.floor(max(va, vb))), 0), rows - 1)
        for r in range(r0, r1 + 1):
            blocked[r, c] = True
            if record:
                if count >= len(pair_cell):  # edge_work bounds the count; never write past it
                    return count
                pair_cell[count] = r * cols + c
                pair_edge[count] = edge
                count += 1
    return count


@numba.njit(**KERNEL)
def _cross(u0, v0, u1, v1, sign, rows, cols, winding):
    """Add the segment's crossings of row centre lines to the per-row winding differences."""
    if v0 == v1:
        return
    lo, hi = min(v0, v1), max(v0, v1)
    direction = sign if v1 > v0 else -sign
    r0 = max(int(np.ceil(lo - 0.5)), 0)
    r1 = min(int(np.ceil(hi - 0.5)) - 1, rows - 1)
    inverse_slope = (u1 - u0) / (v1 - v0)
    for r in range(r0, r1 + 1):
        u = u0 + (r + 0.5 - v0) * inverse_slope
        col = min(max(int(np.ceil(u - 0.5)), 0), cols)
        winding[r, col] += direction


@numba.njit(**KERNEL)
def _index(pair_cell, pair_edge, count, cells):
    """CSR arrays (cell_start, edge_ids) from the first ``count`` (cell, edge) pairs."""
    cell_start = np.zeros(cells + 1, dtype=np.int64)
    for k in range(count):
        cell_start[pair_cell[k] + 1] += 1
    for k in range(cells):
        cell_start[k + 1] += cell_start[k]
    fill = cell_start[:-1].copy()
    edge_ids = np.empty(count, dtype=np.int32)
    for k in range(count):
        edge_ids[fill[pair_cell[k]]] = pair_edge[k]
        fill[pair_cell[k]] += 1
    return cell_start, edge_ids


@numba.njit(**KERNEL)
def _rasterise(u0, v0, u1, v1, sign, rows, cols, capacity, fill):
    """The blocked mask (interiors filled with ``fill``); else the cell -> edge pairs as CSR."""
    blocked = np.zeros((rows, cols), dtype=np.bool_)
    winding = np.zeros((rows, cols + 1 if fill else 1), dtype=np.int32)
    record = not fill
    pair_cell = np.empty(capacity if record else 0, dtype=np.int64)
    pair_edge = np.empty(capacity if record else 0, dtype=np.int32)
    count = 0
    for e in range(len(u0)):
        count = _mark(
            u0[e], v0[e], u1[e], v1[e], rows, cols, blocked, pair_cell, pair_edge, e, count, record
        )
        if fill:
            _cross(u0[e], v0[e], u1[e], v1[e], sign[e], rows, cols, winding)
    if fill:
        for r in range(rows):
            total = 0
            for c in range(cols):
                total += winding[r, c]
                if total != 0:
                    blocked[r, c] = True
    cell_start, edge_ids = _index(pair_cell, pair_edge, count, rows * cols if record else 0)
    return blocked, cell_start, edge_ids


def rasterise(grid: Grid, geometries: Sequence[shapely.Geometry]) -> Raster:
    """The cells that any polygon touches (conservatively), with the edges in cell units.

    >>> from planner import Bounds
    >>> grid = Grid.over(Bounds(0, 0, 6, 4), resolution_m=1.0)
    >>> rasterise(grid, [shapely.box(2.0, 1.0, 3.0, 2.2)]).blocked.astype(int)
    array([[0, 0, 0, 0, 0, 0],
           [0, 0, 1, 1, 0, 0],
           [0, 0, 1, 1, 0, 0],
           [0, 0, 0, 0, 0, 0]])
    """
    return rasterise_edges(grid, polygon_edges(grid, geometries))


def rasterise_edges(grid: Grid, edges: Edges) -> Raster:
    """:func:`rasterise` on edges already in the grid's cell units (see :func:`edge_work`)."""
    winding = edges.winding.astype(np.int32)
    blocked, _, _ = _rasterise(*edges.segments, winding, grid.rows, grid.cols, 0, True)
    return Raster(blocked, edges)


def inside_cells(grid: Grid, edges: Edges) -> np.ndarray:
    """The cells wholly inside the polygons: filled by the rings' winding, touched by no edge.

    The complement of :func:`rasterise`'s cautious mask: a cell marked here holds no free point.

    >>> grid = Grid.over(__import__("planner").Bounds(0, 0, 6, 4), resolution_m=1.0)
    >>> inside_cells(grid, polygon_edges(grid, [shapely.box(0.5, 0.5, 4.5, 3.5)])).astype(int)
    array([[0, 0, 0, 0, 0, 0],
           [0, 1, 1, 1, 0, 0],
           [0, 1, 1, 1, 0, 0],
           [0, 0, 0, 0, 0, 0]])
    """
    winding = edges.winding.astype(np.int32)
    filled, _, _ = _rasterise(
        edges.u0, edges.v0, edges.u1, edges.v1, winding, grid.rows, grid.cols, 0, True
    )
    capacity = edge_work(grid, edges)
    touched, _, _ = _rasterise(
        edges.u0, edges.v0, edges.u1, edges.v1, winding, grid.rows, grid.cols, capacity, False
    )
    return filled & ~touched


def index_edges(grid: Grid, edges: Edges) -> tuple[np.ndarray, np.ndarray]:
    """Only the cell -> edge index (``cell_start``, ``edge_ids``) of edges in cell units.

    Each edge is registered in the cells it passes through, not its bounding box's.

    >>> from planner import Bounds
    >>> grid = Grid.over(Bounds(0, 0, 4, 4), resolution_m=1.0)
    >>> wall = Edges(*(np.array([v]) for v in (0.5, 1.5, 3.5, 1.5)), np.ones(1, np.int8))
    >>> starts, ids = index_edges(grid, wall)
    >>> np.flatnonzero(np.diff(starts)).tolist(), ids.tolist()
    ([4, 5, 6, 7], [0, 0, 0, 0])
    """
    work, winding = edge_work(grid, edges), edges.winding.astype(np.int32)
    _, starts, edge_ids = _rasterise(*edges.segments, winding, grid.rows, grid.cols, work, False)
    return starts, edge_ids
