"""Which obstacle edges a vertex's moves in the taut pass can come near: those near its triangle.

A vertex's move is tried against the obstacle edges that can matter to it: those closer than
the largest floor to the triangle spanned by the vertex and its two neighbours (every position
the vertex slides to lies in it, so every segment tried does too). :func:`gather` collects them
from the :class:`planner.geometry.edges.EdgeIndex` buckets;
:func:`planner.geometry.primitives.closer_than` tests a segment against one exactly (distance to
the edge's segment, crossings included), and :mod:`planner.static.taut.walls` says what each
edge's limit is.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from planner.core.jit import INLINE, KERNEL
from planner.geometry.edges import first_visit
from planner.geometry.primitives import cell_index, closer_than, orientation

__all__ = ["gather", "near_triangle"]


@numba.njit(**KERNEL)
def _band_span(tri, low, high):
    """The x-range of triangle ``tri`` (3 x 2) within the band ``low <= y <= high``."""
    x0, x1 = np.inf, -np.inf
    for k in range(3):
        px, py = tri[k, 0], tri[k, 1]
        qx, qy = tri[(k + 1) % 3, 0], tri[(k + 1) % 3, 1]
        if max(py, qy) < low or min(py, qy) > high:
            continue
        if py == qy:
            x0, x1 = min(x0, px, qx), max(x1, px, qx)
            continue
        for y in (max(min(py, qy), low), min(max(py, qy), high)):
            x = px + (qx - px) * (y - py) / (qy - py)
            x0, x1 = min(x0, x), max(x1, x)
    return x0, x1


@numba.njit(**KERNEL)
def near_triangle(cx, cy, dx, dy, tri, margin):
    """Whether segment c-d comes closer than ``margin`` to the (filled) triangle ``tri``."""
    for k in range(3):
        ax, ay = tri[k, 0], tri[k, 1]
        bx, by = tri[(k + 1) % 3, 0], tri[(k + 1) % 3, 1]
        if closer_than(ax, ay, bx, by, cx, cy, dx, dy, margin):
            return True
    px, py = cx, cy  # else it is near only if wholly inside
    inside = 0
    for k in range(3):
        ax, ay = tri[k, 0], tri[k, 1]
        bx, by = tri[(k + 1) % 3, 0], tri[(k + 1) % 3, 1]
        side = orientation(ax, ay, bx, by, px, py)
        inside += 1 if side > 0 else (-1 if side < 0 else 0)
    return abs(inside) == 3


@numba.njit(**KERNEL)
def _outward_sides(tri):
    """Each side of ``tri`` as (nx, ny, c): ``nx x + ny y - c`` is the distance outside it."""
    turn = orientation(tri[0, 0], tri[0, 1], tri[1, 0], tri[1, 1], tri[2, 0], tri[2, 1])
    sign = 1.0 if turn >= 0 else -1.0
    sides = np.zeros((3, 3))
    for k in range(3):
        ax, ay = tri[k, 0], tri[k, 1]
        bx, by = tri[(k + 1) % 3, 0], tri[(k + 1) % 3, 1]
        length = math.hypot(bx - ax, by - ay)
        if length == 0.0:
            sides[k, 2] = -np.inf  # a degenerate side rejects nothing
            continue
        nx, ny = sign * (by - ay) / length, -sign * (bx - ax) / length
        sides[k, 0], sides[k, 1], sides[k, 2] = nx, ny, nx * ax + ny * ay
    return sides


@numba.njit(**INLINE)
def _beyond_a_side(edges, e, sides, margin):
    """Whether both ends of edge ``e`` lie more than ``margin`` outside one side."""
    for k in range(3):
        if sides[k, 2] == -np.inf:
            continue
        nx, ny, c = sides[k, 0], sides[k, 1], sides[k, 2]
        if (nx * edges[e, 0] + ny * edges[e, 1] - c > margin
                and nx * edges[e, 2] + ny * edges[e, 3] - c > margin):  # fmt: skip
            return True
    return False


@numba.njit(**KERNEL)
def gather(index, tri, margin, stamp, mark, cands):
    """Edges closer than ``margin`` to triangle ``tri``, into ``cands``; their count.

    Returns ``-1`` when more than ``cands`` can hold are near (the vertex then stays put).
    """
    edges, starts, members, origin, bucket, rows, cols = index
    low_y = min(tri[0, 1], tri[1, 1], tri[2, 1]) - margin
    high_y = max(tri[0, 1], tri[1, 1], tri[2, 1]) + margin
    r0 = cell_index(low_y, origin[1], bucket, rows)
    r1 = cell_index(high_y, origin[1], bucket, rows)
    sides = _outward_sides(tri)
    count = 0
    for r in range(r0, r1 + 1):
        band_low = origin[1] + r * bucket - margin
        x0, x1 = _band_span(tri, band_low, band_low + bucket + 2 * margin)
        if x0 > x1:
            continue
        c0 = cell_index(x0 - margin, origin[0], bucket, cols)
        c1 = cell_index(x1 + margin, origin[0], bucket, cols)
        for c in range(c0, c1 + 1):
            b = r * cols + c
            for k in range(starts[b], starts[b + 1]):
                e = members[k]
                if not first_visit(stamp, e, mark) or _beyond_a_side(edges, e, sides, margin):
                    continue
                if near_triangle(edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3], tri, margin):
                    if count == cands.shape[0]:
                        return -1
                    cands[count] = e
                    count += 1
    return count
