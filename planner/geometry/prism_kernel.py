"""The kernels of a flown path's 3D clearance: its pieces, their distances to extruded walls.

A wall is a ring edge of an obstacle's footprint (over the edge index's buckets,
:class:`planner.geometry.edges.EdgeIndex`) extruded from the obstacle's underside to its top;
a point at height ``z`` is ``hypot(across, gap)`` from it, ``across`` the distance in plan
view to the edge and ``gap`` the height outside the obstacle's span. The roofs and undersides
are :mod:`planner.geometry.profile3d`'s: these kernels take the walls alone.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from planner.core.jit import IEEE_KERNEL
from planner.geometry.edges import first_visit
from planner.geometry.primitives import box_gap, cell_index, point_segment_distance

__all__ = ["path_walls", "pieces", "wall_distances"]


@numba.njit(**IEEE_KERNEL)
def pieces(points, heights, spacing):
    """The middles (x, y, z) and 3D lengths of the path's pieces of at most ``spacing``."""
    n = points.shape[0] - 1
    counts = np.empty(n, dtype=np.int64)
    for i in range(n):
        dx, dy = points[i + 1, 0] - points[i, 0], points[i + 1, 1] - points[i, 1]
        step = math.sqrt(dx * dx + dy * dy + (heights[i + 1] - heights[i]) ** 2)
        counts[i] = max(1, int(math.ceil(step / spacing)))
    total = counts.sum()
    middles, lengths = np.empty((total, 3)), np.empty(total)
    m = 0
    for i in range(n):
        dx, dy = points[i + 1, 0] - points[i, 0], points[i + 1, 1] - points[i, 1]
        dz = heights[i + 1] - heights[i]
        piece = math.sqrt(dx * dx + dy * dy + dz * dz) / counts[i]
        for k in range(counts[i]):
            fraction = (k + 0.5) / counts[i]
            middles[m, 0] = points[i, 0] + fraction * dx
            middles[m, 1] = points[i, 1] + fraction * dy
            middles[m, 2] = heights[i] + fraction * dz
            lengths[m] = piece
            m += 1
    return middles, lengths


@numba.njit(**IEEE_KERNEL)
def wall_distances(edges, owners, bases, tops, starts, members, origin, bucket, rows, cols, at):
    """The least 3D distance from each point (x, y, z) to the extruded ring edges.

    Rings of buckets outwards from the point's, until no bucket left can hold an edge nearer
    in plan view (a lower bound of the distance in 3D) than the best found.
    """
    out = np.full(at.shape[0], np.inf)
    for i in range(at.shape[0]):
        px, py, pz = at[i, 0], at[i, 1], at[i, 2]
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
                        o = owners[e]
                        gap = max(bases[o] - pz, pz - tops[o], 0.0)
                        if gap >= best:
                            continue
                        ax, ay, bx, by = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
                        across = point_segment_distance(px, py, ax, ay, bx, by)
                        best = min(best, math.sqrt(across * across + gap * gap))
        out[i] = best
    return out


_WINDOW_POINTS = 8  # points of a path that share one gathering of nearby edges


@numba.njit(**IEEE_KERNEL)
def path_walls(edges, owners, bases, tops, starts, members, origin, bucket, rows, cols, at, out):
    """As :func:`wall_distances`, the same values, for points in order along a path.

    The first point is searched ring by ring; each later window of points takes the edges
    whose box is within its radius of the window's box: the previous point's distance plus the
    farthest way (in 3D) from it to a point of the window, which bounds each one's distance (a
    distance is 1-Lipschitz) and so holds its nearest edge (in plan view no nearer than in 3D).
    """
    n = at.shape[0]
    out[:1] = wall_distances(
        edges, owners, bases, tops, starts, members, origin, bucket, rows, cols, at[:1]
    )
    stamp = np.zeros(edges.shape[0], dtype=np.int64)
    cands = np.empty(edges.shape[0], dtype=np.int64)
    i, mark = 1, 0
    while i < n:
        rx, ry, rz, ref = at[i - 1, 0], at[i - 1, 1], at[i - 1, 2], out[i - 1]
        j = min(n, i + _WINDOW_POINTS)
        x0, y0, x1, y1, far = np.inf, np.inf, -np.inf, -np.inf, 0.0
        for k in range(i, j):
            x, y = at[k, 0], at[k, 1]
            x0, y0, x1, y1 = min(x0, x), min(y0, y), max(x1, x), max(y1, y)
            far = max(far, math.sqrt((x - rx) ** 2 + (y - ry) ** 2 + (at[k, 2] - rz) ** 2))
        radius = (ref + far) * (1.0 + 1e-9) + 1e-9
        c0, c1 = (
            cell_index(x0 - radius, origin[0], bucket, cols),
            cell_index(x1 + radius, origin[0], bucket, cols),
        )
        r0, r1 = (
            cell_index(y0 - radius, origin[1], bucket, rows),
            cell_index(y1 + radius, origin[1], bucket, rows),
        )
        mark += 1
        count = 0
        for r in range(r0, r1 + 1):
            for c in range(c0, c1 + 1):
                b = r * cols + c
                for q in range(starts[b], starts[b + 1]):
                    e = members[q]
                    if not first_visit(stamp, e, mark):
                        continue
                    ax, ay, bx, by = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
                    if box_gap(ax, ay, bx, by, x0, y0, x1, y1) <= radius:
                        cands[count] = e
                        count += 1
        for k in range(i, j):
            px, py, pz = at[k, 0], at[k, 1], at[k, 2]
            step = math.sqrt(
                (px - at[k - 1, 0]) ** 2 + (py - at[k - 1, 1]) ** 2 + (pz - at[k - 1, 2]) ** 2
            )
            bound = (out[k - 1] + step) * (1.0 + 1e-9) + 1e-9
            best = np.inf
            for q in range(count):
                e = cands[q]
                o = owners[e]
                gap = max(bases[o] - pz, pz - tops[o], 0.0)
                ax, ay, bx, by = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
                dx = max(min(ax, bx) - px, px - max(ax, bx), 0.0)
                dy = max(min(ay, by) - py, py - max(ay, by), 0.0)
                if dx * dx + dy * dy + gap * gap > bound * bound:
                    continue
                across = point_segment_distance(px, py, ax, ay, bx, by)
                best = min(best, math.sqrt(across * across + gap * gap))
                bound = min(bound, best * (1.0 + 1e-9) + 1e-9)
            out[k] = best
        i = j
