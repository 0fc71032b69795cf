"""Each wall's floor in the taut pass: what the path before it had to keep from that wall.

Every obstacle edge is cut into pieces no longer than ``piece_m``. A piece belongs to the
segment of the path before the pass (the shortcuts' output) nearest to it, or, where two
segments meet at the vertex nearest to it, to the one with the larger floor; its floor is that
segment's, or the path's distance to the piece if that is less (the path always keeps it). A
segment the pass tries must keep every nearby piece's floor (:func:`keeps`): a low floor stays
with the walls of the narrow passage that set it and never reaches a wall the path passed
higher, whichever way the vertices move or leave. The floors are found the first time an edge
is near a move and kept, per edge, as the range of its pieces' floors; an edge whose pieces
differ (a wall the path passed at two floors) is tested piece by piece.

``walls`` is ``(path, floors, low, high, piece_m, margin, start, pool, used, owners)``: the path
before the pass, its segments' floors, each edge's smallest and largest piece floor (NaN until
first needed), the pieces' length, the largest floor (no edge further from a move can matter to
it), and where the piece floors of an edge whose pieces differ start in ``pool`` (-1: not kept,
found again when needed), ``used[0]`` of which is taken, and room to mark a piece's possible
owners among the segments.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from planner.edges import _crosses
from planner.taut_geometry import closer_than, point_segment_sq

__all__ = ["keeps", "piece_floor"]

_TIE_M = 1e-9  # two segments this close to a piece meet at the vertex nearest to it


@numba.njit(nogil=True, cache=True)
def _segments_distance(ax, ay, bx, by, cx, cy, dx, dy):
    """Distance between segments a-b and c-d (0 where they cross)."""
    if _crosses(ax, ay, bx, by, cx, cy, dx, dy):
        return 0.0
    return math.sqrt(
        min(
            point_segment_sq(ax, ay, cx, cy, dx, dy),
            point_segment_sq(bx, by, cx, cy, dx, dy),
            point_segment_sq(cx, cy, ax, ay, bx, by),
            point_segment_sq(dx, dy, ax, ay, bx, by),
        )
    )


@numba.njit(nogil=True, cache=True)
def piece_floor(path, floors, owners, cx, cy, dx, dy):
    """What ``path`` (segment ``k`` keeping ``floors[k]``) had to keep from the piece c-d (m).

    Only the segments ``k`` with ``owners[k]`` can be nearest to it.
    """
    nearest, floor = np.inf, 0.0
    for k in range(path.shape[0] - 1):
        if not owners[k]:
            continue
        d = _segments_distance(
            path[k, 0], path[k, 1], path[k + 1, 0], path[k + 1, 1], cx, cy, dx, dy
        )  # fmt: skip
        if d < nearest - _TIE_M:
            nearest, floor = d, floors[k]
        elif d <= nearest + _TIE_M:
            nearest, floor = min(nearest, d), max(floor, floors[k])
    return min(floor, nearest)


@numba.njit(nogil=True, cache=True, inline="always")
def _pieces(edges, e, piece_m):
    """How many pieces edge ``e`` is cut into."""
    length = math.hypot(edges[e, 2] - edges[e, 0], edges[e, 3] - edges[e, 1])
    return max(1, int(math.ceil(length / piece_m)))


@numba.njit(nogil=True, cache=True, inline="always")
def _piece(edges, e, p, count):
    """Piece ``p`` of the ``count`` pieces of edge ``e``: (cx, cy, dx, dy)."""
    ax, ay, ux, uy = edges[e, 0], edges[e, 1], edges[e, 2] - edges[e, 0], edges[e, 3] - edges[e, 1]
    t0, t1 = p / count, (p + 1) / count
    return ax + t0 * ux, ay + t0 * uy, ax + t1 * ux, ay + t1 * uy


@numba.njit(nogil=True, cache=True)
def _owners(path, floors, edges, e, owners):
    """Mark in ``owners`` the segments that can be nearest to some point of edge ``e``.

    Every point of the edge is within the edge's length of the point nearest to the path, so
    a segment further than that beyond the nearest one's distance owns none of it. Returns the
    range of the owners' floors and the path's distance to the edge.
    """
    cx, cy, dx, dy = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
    length = math.hypot(dx - cx, dy - cy) + _TIE_M
    nearest = np.inf
    for k in range(path.shape[0] - 1):
        ax, ay, bx, by = path[k, 0], path[k, 1], path[k + 1, 0], path[k + 1, 1]
        gap = max(min(cx, dx) - max(ax, bx), min(ax, bx) - max(cx, dx),
                  min(cy, dy) - max(ay, by), min(ay, by) - max(cy, dy))  # fmt: skip
        if gap > nearest + length:  # a lower bound on the distance: too far to own any
            owners[k] = False
            continue
        owners[k] = True
        nearest = min(nearest, _segments_distance(ax, ay, bx, by, cx, cy, dx, dy))
    lo, hi = np.inf, -np.inf
    for k in range(path.shape[0] - 1):
        if owners[k]:
            d = _segments_distance(
                path[k, 0], path[k, 1], path[k + 1, 0], path[k + 1, 1], cx, cy, dx, dy
            )  # fmt: skip
            owners[k] = d <= nearest + length
        if owners[k]:
            lo, hi = min(lo, floors[k]), max(hi, floors[k])
    return lo, hi, nearest


@numba.njit(nogil=True, cache=True)
def _fill(edges, e, walls):
    """Find edge ``e``'s smallest and largest piece floor; keep its pieces' where they differ."""
    path, floors, low, high, piece_m, _, start, pool, used, owners = walls
    lo, hi, nearest = _owners(path, floors, edges, e, owners)
    if lo == hi:  # one floor for every piece (the path keeps it, so the distance is no less)
        low[e] = high[e] = min(lo, nearest)
        return
    count = _pieces(edges, e, piece_m)
    keep = used[0] + count <= pool.shape[0]
    lo, hi = np.inf, -np.inf
    for p in range(count):
        cx, cy, dx, dy = _piece(edges, e, p, count)
        floor = piece_floor(path, floors, owners, cx, cy, dx, dy)
        lo, hi = min(lo, floor), max(hi, floor)
        if keep:
            pool[used[0] + p] = floor
    low[e], high[e] = lo, hi
    if keep:
        start[e] = used[0]
        used[0] += count


@numba.njit(nogil=True, cache=True)
def _keeps_pieces(ax, ay, bx, by, edges, e, walls):
    """Whether segment a-b keeps each piece of edge ``e``'s own floor."""
    path, floors, piece_m, start, pool, owners = (
        walls[0], walls[1], walls[4], walls[6], walls[7], walls[9]
    )  # fmt: skip
    count = _pieces(edges, e, piece_m)
    if start[e] < 0:  # the pool was full: find them again
        _owners(path, floors, edges, e, owners)
    for p in range(count):
        cx, cy, dx, dy = _piece(edges, e, p, count)
        if start[e] >= 0:
            floor = pool[start[e] + p]
        else:
            floor = piece_floor(path, floors, owners, cx, cy, dx, dy)
        if closer_than(ax, ay, bx, by, cx, cy, dx, dy, floor):
            return False
    return True


@numba.njit(nogil=True, cache=True, inline="always")
def keeps(ax, ay, bx, by, walls, edges, cands, count):
    """Whether segment a-b keeps every candidate edge's pieces' floors."""
    low, high, margin = walls[2], walls[3], walls[5]
    for k in range(count):
        e = cands[k]
        cx, cy, dx, dy = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
        if np.isnan(low[e]):
            if not closer_than(ax, ay, bx, by, cx, cy, dx, dy, margin):
                continue  # no floor is larger: no need to find this one's yet
            _fill(edges, e, walls)
        if not closer_than(ax, ay, bx, by, cx, cy, dx, dy, high[e]):
            continue
        if low[e] == high[e] or closer_than(ax, ay, bx, by, cx, cy, dx, dy, low[e]):
            return False
        if not _keeps_pieces(ax, ay, bx, by, edges, e, walls):
            return False
    return True
