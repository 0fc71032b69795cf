"""Exact distances from many points to polygon boundaries, over edges bucketed on a coarse grid.

Every ring edge of every obstacle is registered in the square buckets it passes through.
A query searches rings of buckets around the point's bucket, outwards, and stops once no bucket
left can hold an edge closer than the best found: the answer is the exact point-to-segment
distance, as shapely's, at a small part of its cost for thousands of points.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numba
import numpy as np
import shapely

from planner.core.jit import IEEE_KERNEL, INLINE
from planner.core.types import Bounds
from planner.geometry.grid import Grid
from planner.geometry.primitives import (
    box_gap,
    cell_index,
    point_segment_distance,
    segments_distance,
)
from planner.geometry.raster import Edges, index_edges

__all__ = ["EdgeIndex", "first_visit", "ring_edge_owners"]


@numba.njit(**IEEE_KERNEL)
def _distances(edges, starts, members, origin, bucket, rows, cols, points, out):
    for i in range(points.shape[0]):
        px, py = points[i, 0], points[i, 1]
        u, v = (px - origin[0]) / bucket, (py - origin[1]) / bucket
        col = min(max(int(math.floor(u)), 0), cols - 1)
        row = min(max(int(math.floor(v)), 0), rows - 1)
        outside = max(0.0, col - u, u - col - 1.0, row - v, v - row - 1.0) * bucket
        best = np.inf
        for ring in range(max(rows, cols) + 1):
            if best <= ring * bucket - bucket - outside:
                break
            for r in range(max(row - ring, 0), min(row + ring, rows - 1) + 1):
                step = 1 if r in (row - ring, row + ring) else 2 * ring
                for c in range(col - ring, col + ring + 1, max(step, 1)):
                    if c < 0 or c >= cols:
                        continue
                    b = r * cols + c
                    for k in range(starts[b], starts[b + 1]):
                        e = members[k]
                        ax, ay, bx, by = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
                        best = min(best, point_segment_distance(px, py, ax, ay, bx, by))
        out[i] = best


_WINDOW_POINTS = 8  # points of a path that share one gathering of nearby edges


@numba.njit(**IEEE_KERNEL)
def _window_bounds(points, i, n, ref_x, ref_y, ref_d):
    """The next window ``[i, j)`` of points, its box, and a radius holding each one's nearest edge.

    Distance is 1-Lipschitz, so each point's distance is at most the reference's plus the way
    to it (widened for rounding).
    """
    j = min(n, i + _WINDOW_POINTS)
    x0, y0, x1, y1 = np.inf, np.inf, -np.inf, -np.inf
    far = 0.0
    for k in range(i, j):
        x, y = points[k, 0], points[k, 1]
        x0, y0, x1, y1 = min(x0, x), min(y0, y), max(x1, x), max(y1, y)
        far = max(far, math.hypot(x - ref_x, y - ref_y))
    radius = (ref_d + far) * (1.0 + 1e-9) + 1e-9
    return j, x0, y0, x1, y1, radius


@numba.njit(**INLINE)
def first_visit(stamp, e, mark):
    """Whether gathering ``mark`` meets edge ``e`` first (``stamp[e]``, the last to meet it)."""
    if stamp[e] == mark:
        return False
    stamp[e] = mark
    return True


@numba.njit(**IEEE_KERNEL)
def _path_distances(edges, starts, members, origin, bucket, rows, cols, points, out, stamp, cands):
    """Exact distances of points along a path: each window of points reads the edges near it.

    The first point is searched ring by ring (:func:`_distances`); each later window takes the
    edges within the radius of :func:`_window_bounds` of its box (one gathering, deduplicated
    by ``stamp``), which holds every point's nearest edge: the values are those of
    :func:`_distances`, the minimum of the same distances over a set that holds the nearest.
    """
    n = points.shape[0]
    _distances(edges, starts, members, origin, bucket, rows, cols, points[:1], out[:1])
    i, mark = 1, 0
    while i < n:
        ref_x, ref_y, ref_d = points[i - 1, 0], points[i - 1, 1], out[i - 1]
        j, x0, y0, x1, y1, radius = _window_bounds(points, i, n, ref_x, ref_y, ref_d)
        c0 = cell_index(x0 - radius, origin[0], bucket, cols)
        c1 = cell_index(x1 + radius, origin[0], bucket, cols)
        r0 = cell_index(y0 - radius, origin[1], bucket, rows)
        r1 = cell_index(y1 + radius, origin[1], bucket, rows)
        mark += 1
        count = 0
        for r in range(r0, r1 + 1):
            for c in range(c0, c1 + 1):
                b = r * cols + c
                for k in range(starts[b], starts[b + 1]):
                    e = members[k]
                    if not first_visit(stamp, e, mark):
                        continue
                    ax, ay, bx, by = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
                    if box_gap(ax, ay, bx, by, x0, y0, x1, y1) <= radius:
                        cands[count] = e
                        count += 1
        for k in range(i, j):
            px, py = points[k, 0], points[k, 1]
            guess = out[k - 1] + math.hypot(px - points[k - 1, 0], py - points[k - 1, 1])
            out[k] = _nearest_of(edges, cands, count, px, py, guess)
        i = j


@numba.njit(**IEEE_KERNEL)
def _nearest_of(edges, cands, count, px, py, guess):
    """The least distance from a point to the candidate edges; ``guess`` bounds it from above.

    The guess is the previous point's distance plus the way from it (distance is 1-Lipschitz).

    An edge whose box is farther than the best so far (with room for rounding) cannot hold
    a smaller distance and is not measured: the minimum is that over all the candidates.
    """
    best, bound = np.inf, guess * (1.0 + 1e-9) + 1e-9
    for q in range(count):
        e = cands[q]
        ax, ay, bx, by = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
        dx = max(min(ax, bx) - px, px - max(ax, bx), 0.0)
        dy = max(min(ay, by) - py, py - max(ay, by), 0.0)
        if dx > bound or dy > bound or dx * dx + dy * dy > bound * bound:
            continue
        best = min(best, point_segment_distance(px, py, ax, ay, bx, by))
        bound = min(bound, best * (1.0 + 1e-9) + 1e-9)
    return best


@numba.njit(**IEEE_KERNEL)
def _polyline_distance(edges, starts, members, origin, bucket, rows, cols, points, bound):
    """Smallest distance from a polyline to any edge, given an upper ``bound`` on it."""
    best = bound
    for i in range(points.shape[0] - 1):
        ax, ay, bx, by = points[i, 0], points[i, 1], points[i + 1, 0], points[i + 1, 1]
        c0 = cell_index(min(ax, bx) - best, origin[0], bucket, cols)
        c1 = cell_index(max(ax, bx) + best, origin[0], bucket, cols)
        r0 = cell_index(min(ay, by) - best, origin[1], bucket, rows)
        r1 = cell_index(max(ay, by) + best, origin[1], bucket, rows)
        for r in range(r0, r1 + 1):
            for c in range(c0, c1 + 1):
                b = r * cols + c
                for k in range(starts[b], starts[b + 1]):
                    e = members[k]
                    cx, cy, dx, dy = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
                    best = min(best, segments_distance(ax, ay, bx, by, cx, cy, dx, dy))
                    if best == 0.0:  # it crosses or touches an edge
                        return 0.0
    return best


@dataclass(frozen=True, eq=False)
class EdgeIndex:
    """The obstacles' ring edges (E x 4: ax, ay, bx, by), bucketed in squares of ``bucket_m``.

    >>> index = EdgeIndex.over([shapely.box(0, 0, 2, 2)], Bounds(-5, -5, 5, 5), bucket_m=2.0)
    >>> index.distances(np.array([[4.0, 1.0], [3.0, 5.0], [1.0, 1.5]])).round(6).tolist()
    [2.0, 3.162278, 0.5]
    """

    edges: np.ndarray
    starts: np.ndarray
    members: np.ndarray
    origin: np.ndarray
    bucket_m: float
    rows: int
    cols: int

    @classmethod
    def over(
        cls, geometries: Sequence[shapely.Geometry], bounds: Bounds, bucket_m: float = 8.0
    ) -> EdgeIndex:
        """Index the ring edges of ``geometries`` on buckets covering ``bounds``."""
        edges = _ring_edges(geometries)
        cols = max(1, math.ceil(bounds.width_m / bucket_m))
        rows = max(1, math.ceil(bounds.height_m / bucket_m))
        origin = np.array([bounds.min_x, bounds.min_y])
        buckets = Grid(bounds.min_x, bounds.min_y, float(bucket_m), rows, cols)
        in_cells = (edges - np.tile(origin, 2)) / bucket_m  # the buckets an edge crosses only
        sign = np.ones(len(edges), dtype=np.int8)
        starts, members = index_edges(
            buckets, Edges(in_cells[:, 0], in_cells[:, 1], in_cells[:, 2], in_cells[:, 3], sign)
        )
        return cls(edges, starts, members, origin, float(bucket_m), rows, cols)

    @property
    def kernel_arrays(self) -> tuple:
        """The index's arrays as the kernels take them (edges, buckets, their grid)."""
        return (
            self.edges,
            self.starts,
            self.members,
            self.origin,
            self.bucket_m,
            self.rows,
            self.cols,
        )

    @property
    def nbytes(self) -> int:
        """Memory held by the index arrays."""
        return int(self.edges.nbytes + self.starts.nbytes + self.members.nbytes)

    def distances(self, points: np.ndarray) -> np.ndarray:
        """Exact distance (m) from each point (N x 2) to the nearest edge; ``inf`` if none."""
        points = np.ascontiguousarray(np.atleast_2d(points), dtype=float)
        out = np.full(len(points), np.inf)
        if len(self.edges):
            _distances(*self.kernel_arrays, points, out)
        return out

    def path_distances(self, points: np.ndarray) -> np.ndarray:
        """As :meth:`distances`, the same values, for points in order along a path.

        Neighbours share their search: cheap for many points close together (a resampled path).

        >>> index = EdgeIndex.over([shapely.box(0, 0, 2, 2)], Bounds(-5, -5, 5, 5), bucket_m=2.0)
        >>> path = np.array([[4.0, 1.0], [3.0, 5.0], [1.0, 1.5]])
        >>> bool((index.path_distances(path) == index.distances(path)).all())
        True
        """
        points = np.ascontiguousarray(np.atleast_2d(points), dtype=float)
        out = np.full(len(points), np.inf)
        if len(self.edges) and len(points):
            stamp = np.zeros(len(self.edges), dtype=np.int64)
            cands = np.empty(len(self.edges), dtype=np.int64)
            _path_distances(*self.kernel_arrays, points, out, stamp, cands)
        return out

    def polyline_distance(self, points: np.ndarray, upper_bound_m: float = np.inf) -> float:
        """Exact smallest distance (m) from a polyline to any edge (0 where it crosses one).

        ``upper_bound_m`` (the distance of any point of the line) narrows the search; without
        one the line's first vertex gives it.

        >>> index = EdgeIndex.over([shapely.box(0, 0, 2, 2)], Bounds(-5, -5, 5, 5), bucket_m=2.0)
        >>> index.polyline_distance(np.array([[-4.0, 3.0], [4.0, 3.0], [4.0, -4.0]]))
        1.0
        """
        points = np.ascontiguousarray(np.atleast_2d(points), dtype=float)
        if not len(self.edges):
            return np.inf
        if not np.isfinite(upper_bound_m):
            upper_bound_m = float(self.distances(points[:1])[0])
        return float(_polyline_distance(*self.kernel_arrays, points, float(upper_bound_m)))


def _ring_edges(geometries: Sequence[shapely.Geometry]) -> np.ndarray:
    """Every edge (E x 4) of every polygon ring, holes included."""
    if not len(geometries):
        return np.zeros((0, 4))
    rings = shapely.get_rings(shapely.get_parts(np.asarray(geometries, dtype=object)))
    coords, ring_of = shapely.get_coordinates(rings, return_index=True)
    same_ring = ring_of[:-1] == ring_of[1:]
    return np.hstack([coords[:-1][same_ring], coords[1:][same_ring]])


def ring_edge_owners(geometries: Sequence[shapely.Geometry]) -> np.ndarray:
    """The index in ``geometries`` of each edge of :func:`_ring_edges`, in its order.

    >>> ring_edge_owners([shapely.box(0, 0, 1, 1), shapely.box(2, 0, 3, 1)]).tolist()
    [0, 0, 0, 0, 1, 1, 1, 1]
    """
    if not len(geometries):
        return np.zeros(0, dtype=np.int64)
    parts, part_of = shapely.get_parts(np.asarray(geometries, dtype=object), return_index=True)
    rings, ring_part = shapely.get_rings(parts, return_index=True)
    _, ring_of = shapely.get_coordinates(rings, return_index=True)
    same_ring = ring_of[:-1] == ring_of[1:]
    return part_of[ring_part[ring_of[:-1][same_ring]]].astype(np.int64)
