"""Soft zones as costs: their per-cell weight grid, its reading along segments, exact lengths.

A soft zone is flown through at a price: each metre inside it costs its ``weight`` besides the
metre itself, so a path's *weighted length* is its length plus, for every soft zone, the
zone's weight times the path's length inside it (overlapping zones add their weights). The
grid holds at each cell the summed weight of the zones that contain its centre (0 outside
them); the search adds it to its step-cost factor, and the later passes read it along a
segment as piecewise constant over the cells (:func:`segment_weighted_length`). The metrics
measure the same exactly, on the polygons (:func:`soft_lengths`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numba
import numpy as np
import shapely

from planner.core.jit import IEEE_KERNEL
from planner.core.types import Obstacle
from planner.geometry.grid import Grid
from planner.geometry.primitives import cell_index

__all__ = [
    "path_weighted_lengths",
    "segment_weighted_length",
    "soft_lengths",
    "soft_weights",
]

_SAMPLES_PER_CELL = 4  # pieces per cell length along a segment, each priced at its middle


def soft_weights(grid: Grid, zones: Sequence[Obstacle]) -> np.ndarray | None:
    """Per cell (float32), the summed weight of the zones holding its centre; None if no zone.

    >>> from planner.core.types import Bounds, ObstacleKind
    >>> grid = Grid.over(Bounds(0, 0, 4, 3), resolution_m=1.0)
    >>> park = Obstacle("park", shapely.box(0.8, 0.0, 2.6, 3.0), ObstacleKind.SOFT, weight=2.0)
    >>> soft_weights(grid, [park]).tolist()
    [[0.0, 2.0, 2.0, 0.0], [0.0, 2.0, 2.0, 0.0], [0.0, 2.0, 2.0, 0.0]]
    >>> soft_weights(grid, []) is None
    True
    """
    if not zones:
        return None
    weights = np.zeros(grid.shape, dtype=np.float32)
    res = grid.resolution_m
    for zone in zones:
        rows, cols = grid.window(zone.geometry.bounds, 0.0)
        if zone.weight == 0 or rows.start == rows.stop or cols.start == cols.stop:
            continue
        xs = grid.min_x + (np.arange(cols.start, cols.stop) + 0.5) * res
        ys = grid.min_y + (np.arange(rows.start, rows.stop) + 0.5) * res
        inside = shapely.contains_xy(zone.geometry, *np.meshgrid(xs, ys))
        weights[rows, cols] += np.float32(zone.weight) * inside
    return weights


@numba.njit(**IEEE_KERNEL)
def segment_weighted_length(weights, min_x, min_y, res, ax, ay, bx, by):
    """The weighted length (m) of segment a-b: its length times 1 + the weight of each piece.

    The segment is cut into pieces of at most a quarter cell, each priced by the weight of the
    cell that holds its middle (clamped to the grid).
    """
    length = math.hypot(bx - ax, by - ay)
    if length == 0.0:
        return 0.0
    pieces = max(1, int(math.ceil(length * _SAMPLES_PER_CELL / res)))
    rows, cols = weights.shape
    extra = 0.0
    for k in range(pieces):
        t = (k + 0.5) / pieces
        col = cell_index(ax + t * (bx - ax), min_x, res, cols)
        row = cell_index(ay + t * (by - ay), min_y, res, rows)
        extra += weights[row, col]
    return length * (1.0 + extra / pieces)


@numba.njit(**IEEE_KERNEL)
def path_weighted_lengths(weights, min_x, min_y, res, points):
    """The weighted length of each segment of a polyline (N - 1 values)."""
    out = np.empty(max(points.shape[0] - 1, 0))
    for i in range(points.shape[0] - 1):
        ax, ay, bx, by = points[i, 0], points[i, 1], points[i + 1, 0], points[i + 1, 1]
        out[i] = segment_weighted_length(weights, min_x, min_y, res, ax, ay, bx, by)
    return out


def soft_lengths(zones: Sequence[Obstacle], points: np.ndarray) -> tuple[float, float]:
    """Exactly, the polyline's length inside the soft zones (their union) and its extra cost.

    The extra cost is the sum over the zones of weight times length inside: the weighted
    length is the length plus it.

    >>> from planner.core.types import ObstacleKind
    >>> a = Obstacle("a", shapely.box(2, -1, 4, 1), ObstacleKind.SOFT, weight=1.0)
    >>> b = Obstacle("b", shapely.box(3, -1, 6, 1), ObstacleKind.SOFT, weight=0.5)
    >>> soft_lengths([a, b], np.array([[0.0, 0.0], [10.0, 0.0]]))
    (4.0, 3.5)
    """
    if not zones or len(points) < 2:
        return 0.0, 0.0
    line = shapely.LineString(points)
    geometries = [zone.geometry for zone in zones]
    inside = float(shapely.intersection(line, shapely.union_all(geometries)).length)
    lengths = shapely.length(shapely.intersection(line, np.asarray(geometries, dtype=object)))
    extra = float(sum(zone.weight * float(part) for zone, part in zip(zones, lengths, strict=True)))
    return inside, extra
