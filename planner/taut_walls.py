"""Each wall's floor in the taut pass: what the path before it had to keep from that wall.

Every obstacle edge is cut into pieces no longer than :data:`PIECE_M`. A piece belongs to the
segment of the path before the pass (the shortcuts' output) nearest to it, or, where two
segments meet at the vertex nearest to it, to the one with the larger floor; its floor is that
segment's, or the path's distance to the piece if that is less (the path always keeps it). A
segment the pass tries must keep every nearby piece's floor (:func:`keeps`): a low floor stays
with the walls of the narrow passage that set it and never reaches a wall the path passed
higher, whichever way the vertices move or leave.

The work is bounded by what is near the path. An edge's range of floors (:attr:`Walls.low`,
:attr:`Walls.high`) is found once, the first time a move comes within the largest floor of it;
where it is one floor, the edge is tested whole. Otherwise only the pieces within that range
of the tried segment are tested, and their floors are found a chunk of :data:`CHUNK` pieces
at a time, among the few segments near that chunk, and kept in :attr:`Walls.pool` (a chunk
that finds the pool full is found again when next needed).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from planner.edges import _crosses
from planner.taut_geometry import closer_than, point_segment_sq

__all__ = ["CHUNK", "PIECE_M", "Walls", "keeps", "piece_floor", "walls_of"]

PIECE_M = 1.0  # walls keep their floors in pieces this long
CHUNK = 16  # piece floors are found and kept this many at a time
_EXACT_CHUNKS = 4  # an edge this many chunks long or less has its exact floor range found
_POOL = 1 << 20  # piece floors kept per pass (8 MB)
_TIE_M = 1e-9  # two segments this close to a piece meet at the vertex nearest to it


class Walls(NamedTuple):
    """What the taut pass keeps from the walls (numba reads it as a named tuple)."""

    path: np.ndarray  # the path before the pass, (n, 2)
    floors: np.ndarray  # its segments' floors, (n - 1,)
    low: np.ndarray  # each edge's smallest piece floor (NaN until first needed)
    high: np.ndarray  # and its largest
    start: np.ndarray  # where its piece floors start in ``pool`` (-1: not yet; -2: pool full)
    pool: np.ndarray  # kept piece floors
    filled: np.ndarray  # whether the chunk starting at that place of ``pool`` is found
    used: np.ndarray  # ``used[0]``: how much of ``pool`` is taken
    margin: float  # the largest floor: no edge further from a move can matter to it
    owners: np.ndarray  # room to list the segments near one chunk


def walls_of(path: np.ndarray, floors: np.ndarray, edge_count: int) -> Walls:
    """The walls' floors of ``path`` (segment ``k`` keeping ``floors[k]``), none found yet."""
    return Walls(
        path=np.ascontiguousarray(path, dtype=float),
        floors=np.ascontiguousarray(floors, dtype=float),
        low=np.full(edge_count, np.nan),
        high=np.full(edge_count, np.nan),
        start=np.full(edge_count, -1, dtype=np.int64),
        pool=np.empty(_POOL),
        filled=np.zeros(_POOL, dtype=np.bool_),
        used=np.zeros(1, dtype=np.int64),
        margin=float(floors.max()),
        owners=np.empty(len(floors), dtype=np.int64),
    )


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


@numba.njit(nogil=True, cache=True, inline="always")
def _box_gap(path, k, cx, cy, dx, dy):
    """A lower bound on the distance from segment ``k`` of ``path`` to segment c-d (box gap)."""
    ax, ay, bx, by = path[k, 0], path[k, 1], path[k + 1, 0], path[k + 1, 1]
    return max(min(cx, dx) - max(ax, bx), min(ax, bx) - max(cx, dx),
               min(cy, dy) - max(ay, by), min(ay, by) - max(cy, dy))  # fmt: skip


@numba.njit(nogil=True, cache=True, inline="always")
def _distance_to(path, k, cx, cy, dx, dy):
    """Distance from segment ``k`` of ``path`` to segment c-d."""
    return _segments_distance(
        path[k, 0], path[k, 1], path[k + 1, 0], path[k + 1, 1], cx, cy, dx, dy
    )  # fmt: skip


@numba.njit(nogil=True, cache=True)
def _near(path, cx, cy, dx, dy, owners):
    """List in ``owners`` the segments that can be nearest to some point of c-d.

    Every point of c-d is within its length of the point nearest to the path, so a segment
    further than that beyond the nearest one's distance owns none of it. Returns (how many
    are listed, the path's distance to c-d).
    """
    reach = math.hypot(dx - cx, dy - cy) + _TIE_M
    nearest = np.inf
    for k in range(path.shape[0] - 1):
        if _box_gap(path, k, cx, cy, dx, dy) <= nearest + reach:
            nearest = min(nearest, _distance_to(path, k, cx, cy, dx, dy))
    count = 0
    for k in range(path.shape[0] - 1):
        if _box_gap(path, k, cx, cy, dx, dy) <= nearest + reach:
            if _distance_to(path, k, cx, cy, dx, dy) <= nearest + reach:
                owners[count] = k
                count += 1
    return count, nearest


@numba.njit(nogil=True, cache=True)
def piece_floor(path, floors, owners, count, cx, cy, dx, dy):
    """What ``path`` (segment ``k`` keeping ``floors[k]``) had to keep from the piece c-d (m).

    Only the ``count`` segments listed in ``owners`` can be nearest to it.
    """
    nearest, floor = np.inf, 0.0
    for j in range(count):
        k = owners[j]
        d = _distance_to(path, k, cx, cy, dx, dy)
        if d < nearest - _TIE_M:
            nearest, floor = d, floors[k]
        elif d <= nearest + _TIE_M:
            nearest, floor = min(nearest, d), max(floor, floors[k])
    return min(floor, nearest)


@numba.njit(nogil=True, cache=True, inline="always")
def _pieces(edges, e):
    """How many pieces edge ``e`` is cut into."""
    length = math.hypot(edges[e, 2] - edges[e, 0], edges[e, 3] - edges[e, 1])
    return max(1, int(math.ceil(length / PIECE_M)))


@numba.njit(nogil=True, cache=True, inline="always")
def _point(edges, e, t):
    """The point a fraction ``t`` along edge ``e``."""
    return (edges[e, 0] + t * (edges[e, 2] - edges[e, 0]),
            edges[e, 1] + t * (edges[e, 3] - edges[e, 1]))  # fmt: skip


@numba.njit(nogil=True, cache=True)
def _range(edges, e, walls):
    """Find edge ``e``'s smallest and largest piece floor.

    Bounds over its possible owners; exact, from its pieces, for an edge of at most
    :data:`_EXACT_CHUNKS` chunks whose owners differ (most such edges turn out to have one).
    """
    cx, cy, dx, dy = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
    count, nearest = _near(walls.path, cx, cy, dx, dy, walls.owners)
    lo, hi = np.inf, -np.inf
    for j in range(count):
        floor = walls.floors[walls.owners[j]]
        lo, hi = min(lo, floor), max(hi, floor)
    walls.low[e], walls.high[e] = min(lo, nearest), hi  # the path keeps its floors: lo <= nearest
    if walls.low[e] == walls.high[e]:
        return
    pieces = _pieces(edges, e)
    if walls.used[0] + pieces <= walls.pool.shape[0]:  # its pieces differ: room for their floors
        walls.start[e] = walls.used[0]
        walls.used[0] += pieces
    else:
        walls.start[e] = -2
    chunks = (pieces + CHUNK - 1) // CHUNK
    if chunks > _EXACT_CHUNKS:
        return
    lo, hi = np.inf, -np.inf
    scratch = np.empty(CHUNK)
    for chunk in range(chunks):
        out, at = _chunk(edges, e, chunk, walls, scratch)
        for p in range(chunk * CHUNK, min(pieces, (chunk + 1) * CHUNK)):
            lo, hi = min(lo, out[at + p - chunk * CHUNK]), max(hi, out[at + p - chunk * CHUNK])
    walls.low[e], walls.high[e] = lo, hi


@numba.njit(nogil=True, cache=True)
def _chunk_floors(edges, e, chunk, out, at, walls):
    """Write the floors of the pieces of chunk ``chunk`` of edge ``e`` into ``out`` from ``at``."""
    pieces = _pieces(edges, e)
    first, last = chunk * CHUNK, min(pieces, (chunk + 1) * CHUNK)
    cx, cy = _point(edges, e, first / pieces)
    dx, dy = _point(edges, e, last / pieces)
    count, _ = _near(walls.path, cx, cy, dx, dy, walls.owners)
    for p in range(first, last):
        px, py = _point(edges, e, p / pieces)
        qx, qy = _point(edges, e, (p + 1) / pieces)
        out[at + p - first] = piece_floor(
            walls.path, walls.floors, walls.owners, count, px, py, qx, qy
        )


@numba.njit(nogil=True, cache=True, inline="always")
def _clip(lo, hi, line, low, high):
    """Narrow ``[lo, hi]`` to the ``t`` with ``base + rate t`` in ``[low, high]`` (``line``)."""
    base, rate = line
    if rate == 0.0:
        return (lo, hi) if low <= base <= high else (1.0, 0.0)
    t0, t1 = (low - base) / rate, (high - base) / rate
    return max(lo, min(t0, t1)), min(hi, max(t0, t1))


@numba.njit(nogil=True, cache=True)
def _chunk(edges, e, chunk, walls, scratch):
    """The floors of chunk ``chunk`` of edge ``e``: (array, where they start in it).

    Kept in the pool where the edge has room there, else found into ``scratch``.
    """
    start = walls.start[e]
    if start < 0:  # the pool was full: found again each time
        _chunk_floors(edges, e, chunk, scratch, 0, walls)
        return scratch, 0
    at = start + chunk * CHUNK
    if not walls.filled[at]:
        _chunk_floors(edges, e, chunk, walls.pool, at, walls)
        walls.filled[at] = True
    return walls.pool, at


@numba.njit(nogil=True, cache=True)
def _span(ax, ay, bx, by, edges, e, limit):
    """The pieces (first, last + 1) of edge ``e`` that may come within ``limit`` of a-b.

    The box round a-b widened by ``limit`` along and across it holds every such point.
    """
    cx, cy, ux, uy = edges[e, 0], edges[e, 1], edges[e, 2] - edges[e, 0], edges[e, 3] - edges[e, 1]
    length = math.hypot(bx - ax, by - ay)
    wx, wy = ((bx - ax) / length, (by - ay) / length) if length > 0.0 else (1.0, 0.0)
    along = (cx - ax) * wx + (cy - ay) * wy, ux * wx + uy * wy
    across = (cx - ax) * -wy + (cy - ay) * wx, ux * -wy + uy * wx
    lo, hi = _clip(0.0, 1.0, along, -limit, length + limit)
    lo, hi = _clip(lo, hi, across, -limit, limit)
    if lo > hi:
        return 0, 0
    pieces = _pieces(edges, e)
    return min(pieces - 1, int(lo * pieces)), min(pieces, int(hi * pieces) + 1)


@numba.njit(nogil=True, cache=True)
def _keeps_pieces(ax, ay, bx, by, edges, e, walls):
    """Whether segment a-b keeps the floor of each piece of edge ``e`` near it."""
    first, last = _span(ax, ay, bx, by, edges, e, walls.high[e])
    pieces = _pieces(edges, e)
    scratch = np.empty(CHUNK)
    for chunk in range(first // CHUNK, (last + CHUNK - 1) // CHUNK):
        base = chunk * CHUNK
        out, at = _chunk(edges, e, chunk, walls, scratch)
        for p in range(max(first, base), min(last, base + CHUNK)):
            cx, cy = _point(edges, e, p / pieces)
            dx, dy = _point(edges, e, (p + 1) / pieces)
            if closer_than(ax, ay, bx, by, cx, cy, dx, dy, out[at + p - base]):
                return False
    return True


@numba.njit(nogil=True, cache=True)
def keeps(ax, ay, bx, by, walls, edges, cands, count):
    """Whether segment a-b keeps every candidate edge's pieces' floors."""
    low, high, margin = walls.low, walls.high, walls.margin
    for k in range(count):
        e = cands[k]
        cx, cy, dx, dy = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
        if np.isnan(low[e]):
            if not closer_than(ax, ay, bx, by, cx, cy, dx, dy, margin):
                continue  # no floor is larger: no need to find this one's yet
            _range(edges, e, walls)
        if not closer_than(ax, ay, bx, by, cx, cy, dx, dy, high[e]):
            continue
        if low[e] == high[e] or closer_than(ax, ay, bx, by, cx, cy, dx, dy, low[e]):
            return False
        if not _keeps_pieces(ax, ay, bx, by, edges, e, walls):
            return False
    return True
