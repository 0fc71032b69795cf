"""Exact clearance of path segments, capped, over the obstacles' edge index (not the grid field).

The grid field holds a safe lower bound on the clearance, up to about a cell below the true
distance; a floor taken from it is lower than what the stretch really had, and the exact taut
pass then pulls the stretch down to it. These kernels measure each segment against the
polygons' edges (:class:`planner.geometry.edges.EdgeIndex`), searching only within ``cap`` of
it: a long segment is walked in pieces of one bucket, so each piece reads only the buckets near
it.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from planner.core.jit import IEEE_KERNEL
from planner.geometry.edges import EdgeIndex, _distances, _polyline_distance

__all__ = [
    "exact_segment_clearances",
    "scratch_for",
    "segment_distance_below",
]


@numba.njit(**IEEE_KERNEL)
def segment_distance_below(index, ax, ay, bx, by, cap, scratch):
    """``min(cap, distance from segment a-b to the nearest edge)``, exactly (0 where it crosses).

    ``index`` is the edge index's arrays (edges, starts, members, origin, bucket, rows, cols);
    ``scratch`` has room for the segment's pieces' ends (its length over a bucket, plus 2).
    """
    edges, starts, members, origin, bucket, rows, cols = index
    if edges.shape[0] == 0:
        return cap
    if not math.isfinite(cap):  # the search needs a finite bound: a's own distance is one
        bound = np.empty(1)
        scratch[0, 0], scratch[0, 1] = ax, ay
        _distances(edges, starts, members, origin, bucket, rows, cols, scratch[:1], bound)
        cap = bound[0]
    pieces = max(1, int(math.ceil(math.hypot(bx - ax, by - ay) / bucket)))
    pieces = min(pieces, scratch.shape[0] - 1)
    for k in range(pieces + 1):
        t = k / pieces
        scratch[k, 0], scratch[k, 1] = ax + t * (bx - ax), ay + t * (by - ay)
    return _polyline_distance(edges, starts, members, origin, bucket, rows, cols,
                              scratch[: pieces + 1], cap)  # fmt: skip


@numba.njit(**IEEE_KERNEL)
def _clearances(index, points, cap, scratch):
    """Capped exact clearance of each segment of ``points``."""
    out = np.empty(points.shape[0] - 1)
    for i in range(points.shape[0] - 1):
        out[i] = segment_distance_below(
            index, points[i, 0], points[i, 1], points[i + 1, 0], points[i + 1, 1], cap, scratch
        )
    return out


def scratch_for(index: EdgeIndex, points: np.ndarray) -> np.ndarray:
    """Room for the pieces of the longest segment any two of ``points`` can span."""
    span = float(np.hypot(*(points.max(axis=0) - points.min(axis=0)))) if len(points) else 0.0
    return np.empty((int(span / index.bucket_m) + 3, 2))


def exact_segment_clearances(
    index: EdgeIndex, points: np.ndarray, cap_m: float = np.inf
) -> np.ndarray:
    """Exact clearance (m) of each segment of a polyline, each at most ``cap_m``.

    >>> import shapely
    >>> from planner.core.types import Bounds
    >>> index = EdgeIndex.over([shapely.box(4, 0, 6, 4)], Bounds(0, 0, 10, 10))
    >>> exact_segment_clearances(index, np.array([[0.5, 8.5], [9.5, 8.5]])).tolist()
    [4.5]
    >>> exact_segment_clearances(index, np.array([[0.5, 8.5], [9.5, 8.5]]), 2.0).tolist()
    [2.0]
    """
    points = np.ascontiguousarray(points, dtype=float)
    if len(points) < 2:
        return np.zeros(0)
    return _clearances(index.kernel_arrays, points, float(cap_m), scratch_for(index, points))
