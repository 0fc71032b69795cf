"""The obstacles within a distance of a path, found over the edge index instead of GEOS.

An obstacle is within ``near_m`` of a polyline where one of its ring edges is (the distance
between a segment and a polygon that does not hold it is reached on the boundary), or where it
holds a vertex of the polyline (a segment inside a footprint meets no edge). Each segment takes
the edges of the buckets its box, widened by ``near_m``, overlaps
(:class:`planner.geometry.edges.EdgeIndex`), each edge once, measured exactly
(:func:`planner.geometry.primitives.segments_sq`): the same obstacles as a ``dwithin`` query
on the world's tree, without a GEOS distance per candidate polygon.

>>> from planner.core.types import Obstacle
>>> world = World.create(
...     [Obstacle("a", shapely.box(0, 2, 4, 4)), Obstacle("b", shapely.box(0, 20, 4, 24)),
...      Obstacle("big", shapely.box(10, -50, 90, 50))], (-100, -100, 100, 100))
>>> obstacles_near(world, np.array([[0.0, 0.0], [30.0, 0.0]]), 2.0).tolist()  # a, big
[0, 2]
>>> obstacles_near(world, np.array([[20.0, 0.0], [30.0, 0.0]]), 2.0).tolist()  # inside big
[2]
"""

from __future__ import annotations

import numba
import numpy as np
import shapely

from planner.core.jit import IEEE_KERNEL
from planner.geometry.edges import first_visit
from planner.geometry.primitives import box_gap, cell_index, segments_sq
from planner.geometry.world import World

__all__ = ["obstacles_near"]


def obstacles_near(world: World, points: np.ndarray, near_m: float) -> np.ndarray:
    """The indices (sorted) of the world's obstacles within ``near_m`` of a path (N x 2)."""
    points = np.ascontiguousarray(np.atleast_2d(points)[:, :2], dtype=float)
    count = len(world.obstacles)
    if not count or not len(points):
        return np.zeros(0, dtype=int)
    near = np.zeros(count, dtype=np.bool_)
    index = world.edges
    if len(index.edges):
        _mark_near(*index.kernel_arrays, world.edge_owners, points, float(near_m), near)
    holding = world.tree.query(shapely.points(points), predicate="intersects")[1]
    near[np.asarray(holding, dtype=int)] = True
    return np.flatnonzero(near)


@numba.njit(**IEEE_KERNEL)
def _mark_near(edges, starts, members, origin, bucket, rows, cols, owners, points, near, out):
    """``out[o] = True`` for each owner of an edge within ``near`` of a segment of ``points``."""
    stamp = np.zeros(edges.shape[0], dtype=np.int64)
    limit = near * near
    last = max(points.shape[0] - 1, 1)  # a single point is a segment of no length
    for i in range(last):
        j = min(i + 1, points.shape[0] - 1)
        ax, ay, bx, by = points[i, 0], points[i, 1], points[j, 0], points[j, 1]
        c0 = cell_index(min(ax, bx) - near, origin[0], bucket, cols)
        c1 = cell_index(max(ax, bx) + near, origin[0], bucket, cols)
        r0 = cell_index(min(ay, by) - near, origin[1], bucket, rows)
        r1 = cell_index(max(ay, by) + near, origin[1], bucket, rows)
        mark = i + 1
        for r in range(r0, r1 + 1):
            for c in range(c0, c1 + 1):
                b = r * cols + c
                for q in range(starts[b], starts[b + 1]):
                    e = members[q]
                    if out[owners[e]] or not first_visit(stamp, e, mark):
                        continue
                    ex, ey, fx, fy = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
                    if box_gap(ax, ay, bx, by, ex, ey, fx, fy) > near:
                        continue
                    if segments_sq(ax, ay, bx, by, ex, ey, fx, fy) <= limit:
                        out[owners[e]] = True
