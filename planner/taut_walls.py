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

``walls`` is ``(path, floors, low, high, piece_m, margin)``: the path before the pass, its
segments' floors, each edge's smallest and largest piece floor (NaN until first needed), the
pieces' length and the largest floor (no edge further from a move can matter to it).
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
def piece_floor(path, floors, cx, cy, dx, dy):
    """What ``path`` (segment ``k`` keeping ``floors[k]``) had to keep from the piece c-d (m)."""
    nearest, floor = np.inf, 0.0
    for k in range(path.shape[0] - 1):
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
def _fill(edges, e, walls):
    """Find edge ``e``'s smallest and largest piece floor."""
    path, floors, low, high, piece_m = walls[0], walls[1], walls[2], walls[3], walls[4]
    count = _pieces(edges, e, piece_m)
    lo, hi = np.inf, -np.inf
    for p in range(count):
        cx, cy, dx, dy = _piece(edges, e, p, count)
        floor = piece_floor(path, floors, cx, cy, dx, dy)
        lo, hi = min(lo, floor), max(hi, floor)
    low[e], high[e] = lo, hi


@numba.njit(nogil=True, cache=True)
def _keeps_pieces(ax, ay, bx, by, edges, e, walls):
    """Whether segment a-b keeps each piece of edge ``e``'s own floor."""
    path, floors, piece_m = walls[0], walls[1], walls[4]
    count = _pieces(edges, e, piece_m)
    for p in range(count):
        cx, cy, dx, dy = _piece(edges, e, p, count)
        if closer_than(ax, ay, bx, by, cx, cy, dx, dy, piece_floor(path, floors, cx, cy, dx, dy)):
            return False
    return True


@numba.njit(nogil=True, cache=True)
def keeps(ax, ay, bx, by, walls, edges, cands, count):
    """Whether segment a-b keeps every candidate edge's pieces' floors."""
    low, high = walls[2], walls[3]
    for k in range(count):
        e = cands[k]
        if np.isnan(low[e]):
            _fill(edges, e, walls)
        cx, cy, dx, dy = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
        if not closer_than(ax, ay, bx, by, cx, cy, dx, dy, high[e]):
            continue
        if low[e] == high[e] or closer_than(ax, ay, bx, by, cx, cy, dx, dy, low[e]):
            return False
        if not _keeps_pieces(ax, ay, bx, by, edges, e, walls):
            return False
    return True
