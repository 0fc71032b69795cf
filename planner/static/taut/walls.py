"""Each wall's floor in the taut pass: what the path before it had to keep from that wall.

Every obstacle edge is cut into pieces no longer than :data:`PIECE_M`. A piece belongs to the
segment of the path before the pass (the shortcuts' output) nearest to it, or, where two
segments meet at the vertex nearest to it, to the one with the larger floor; its floor is that
segment's, or the path's distance to the piece if that is less (the path always keeps it). A
segment the pass tries must keep every nearby piece's floor
(:func:`planner.static.taut.keeps.keeps`):
a low floor stays with the walls of the narrow passage that set it and never reaches a wall
the path passed higher, whichever way the vertices move or leave.

This module finds the floors; the checks only read them. Before a vertex's moves are tried,
:func:`prepare` finds what they can need, near the triangle the moves stay in: each nearby
edge's range of floors (:attr:`Walls.edge_floors`: smallest, largest, where its pieces are kept),
and where that is more than one floor, the floors of its chunks of :data:`CHUNK` pieces that
come within the largest of it, each found among the few path segments near that chunk and kept
in :attr:`Walls.pool` with the chunk's own smallest and largest. The work is bounded by what is
near the path. (The checks take plain arrays, not the named tuple: numba counts a reference to
each of its arrays on every call that takes it, which cost the pass a fifth to a quarter of its
time; ``python -m bench.ab.taut``.)
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from planner.core.jit import INLINE, KERNEL
from planner.geometry.primitives import box_gap, segments_distance
from planner.static.taut.geometry import near_triangle

__all__ = [
    "CHUNK",
    "HIGH",
    "LOW",
    "PIECE_M",
    "PIECES",
    "RECORD",
    "START",
    "Walls",
    "clip",
    "piece_floor",
    "piece_span",
    "point",
    "prepare",
    "walls_of",
]

PIECE_M = 1.0  # walls keep their floors in pieces this long
CHUNK = 16  # piece floors are found and kept this many at a time
RECORD = CHUNK + 2  # a chunk in the pool: its smallest floor (NaN until found), largest, floors
_EXACT_CHUNKS = 4  # an edge this many chunks long or less has its exact floor range found
_POOL = 1 << 20  # pool entries per pass (8 MB)
_TIE_M = 1e-9  # two segments this close to a piece meet at the vertex nearest to it
LOW, HIGH, START, PIECES = 0, 1, 2, 3  # the columns of ``Walls.edge_floors``
_UNKNOWN, _POOL_FULL = -1.0, -2.0  # a start before an edge's range is found; where none is kept


class Walls(NamedTuple):
    """What the taut pass keeps from the walls (numba reads it as a named tuple)."""

    path: np.ndarray  # the path before the pass, (n, 2)
    floors: np.ndarray  # its segments' floors, (n - 1,)
    edge_floors: np.ndarray  # per edge: smallest, largest floor (NaN until found), start, pieces
    pool: np.ndarray  # the chunks' records, each edge's one after another from its start
    used: np.ndarray  # ``used[0]``: how much of ``pool`` is taken
    margin: float  # the largest floor: no edge further from a move can matter to it
    owners: np.ndarray  # room to list the segments near one chunk


def walls_of(path: np.ndarray, floors: np.ndarray, edge_count: int) -> Walls:
    """The walls' floors of ``path`` (segment ``k`` keeping ``floors[k]``), none found yet."""
    edge_floors = np.full((edge_count, 4), np.nan)
    edge_floors[:, START] = _UNKNOWN
    return Walls(
        path=np.ascontiguousarray(path, dtype=float),
        floors=np.ascontiguousarray(floors, dtype=float),
        edge_floors=edge_floors,
        pool=np.empty(_POOL),
        used=np.zeros(1, dtype=np.int64),
        margin=float(floors.max()),
        owners=np.empty(len(floors), dtype=np.int64),
    )


@numba.njit(**INLINE)
def _box_gap(path, k, cx, cy, dx, dy):
    """A lower bound on the distance from segment ``k`` of ``path`` to segment c-d (box gap)."""
    return box_gap(path[k, 0], path[k, 1], path[k + 1, 0], path[k + 1, 1], cx, cy, dx, dy)


@numba.njit(**INLINE)
def _distance_to(path, k, cx, cy, dx, dy):
    """Distance from segment ``k`` of ``path`` to segment c-d."""
    return segments_distance(
        path[k, 0], path[k, 1], path[k + 1, 0], path[k + 1, 1], cx, cy, dx, dy
    )  # fmt: skip


@numba.njit(**KERNEL)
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


@numba.njit(**KERNEL)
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


@numba.njit(**INLINE)
def _pieces(edges, e):
    """How many pieces edge ``e`` is cut into."""
    length = math.hypot(edges[e, 2] - edges[e, 0], edges[e, 3] - edges[e, 1])
    return max(1, int(math.ceil(length / PIECE_M)))


@numba.njit(**INLINE)
def point(edges, e, t):
    """The point a fraction ``t`` along edge ``e``."""
    return (edges[e, 0] + t * (edges[e, 2] - edges[e, 0]),
            edges[e, 1] + t * (edges[e, 3] - edges[e, 1]))  # fmt: skip


@numba.njit(**KERNEL)
def _range(edges, e, walls):
    """Find edge ``e``'s smallest and largest piece floor, and room for its chunks.

    Bounds over its possible owners; exact, from its pieces, for an edge of at most
    :data:`_EXACT_CHUNKS` chunks whose owners differ (most such edges turn out to have one).
    Where the pool is full, the edge keeps its largest floor whole (more than it must).
    """
    cx, cy, dx, dy = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
    count, nearest = _near(walls.path, cx, cy, dx, dy, walls.owners)
    lo, hi = np.inf, -np.inf
    for j in range(count):
        floor = walls.floors[walls.owners[j]]
        lo, hi = min(lo, floor), max(hi, floor)
    row = walls.edge_floors[e]
    row[LOW], row[HIGH] = min(lo, nearest), hi  # the path keeps its floors: lo <= nearest
    if row[LOW] == row[HIGH]:
        return
    row[PIECES] = _pieces(edges, e)
    chunks = (int(row[PIECES]) + CHUNK - 1) // CHUNK
    if walls.used[0] + chunks * RECORD > walls.pool.shape[0]:
        row[LOW], row[START] = row[HIGH], _POOL_FULL
        return
    row[START] = walls.used[0]
    walls.used[0] += chunks * RECORD
    for chunk in range(chunks):
        walls.pool[int(row[START]) + chunk * RECORD] = np.nan
    if chunks > _EXACT_CHUNKS:
        return
    lo, hi = np.inf, -np.inf
    for chunk in range(chunks):
        at = _fill(edges, e, chunk, walls)
        lo, hi = min(lo, walls.pool[at]), max(hi, walls.pool[at + 1])
    row[LOW], row[HIGH] = lo, hi


@numba.njit(**KERNEL)
def _fill(edges, e, chunk, walls):
    """Find the floors of chunk ``chunk`` of edge ``e`` into its record; returns where it is."""
    at = int(walls.edge_floors[e, START]) + chunk * RECORD
    if not np.isnan(walls.pool[at]):
        return at
    count = int(walls.edge_floors[e, PIECES])
    first, last = chunk * CHUNK, min(count, (chunk + 1) * CHUNK)
    cx, cy = point(edges, e, first / count)
    dx, dy = point(edges, e, last / count)
    near, _ = _near(walls.path, cx, cy, dx, dy, walls.owners)
    lo, hi = np.inf, -np.inf
    for p in range(first, last):
        px, py = point(edges, e, p / count)
        qx, qy = point(edges, e, (p + 1) / count)
        floor = piece_floor(walls.path, walls.floors, walls.owners, near, px, py, qx, qy)
        walls.pool[at + 2 + p - first] = floor
        lo, hi = min(lo, floor), max(hi, floor)
    walls.pool[at + 1], walls.pool[at] = hi, lo  # the smallest last: it says the record is found
    return at


@numba.njit(**INLINE)
def piece_span(lo, hi, count):
    """The pieces (first, last + 1) of an edge of ``count`` pieces that hold ``t`` in [lo, hi]."""
    return min(count - 1, int(lo * count)), min(count, int(hi * count) + 1)


@numba.njit(**INLINE)
def clip(lo, hi, line, low, high):
    """Narrow ``[lo, hi]`` to the ``t`` with ``base + rate t`` in ``[low, high]`` (``line``)."""
    base, rate = line
    if rate == 0.0:
        return (lo, hi) if low <= base <= high else (1.0, 0.0)
    t0, t1 = (low - base) / rate, (high - base) / rate
    return max(lo, min(t0, t1)), min(hi, max(t0, t1))


@numba.njit(**KERNEL)
def _fill_near(edges, e, tri, box, limit, walls):
    """Find the chunks of edge ``e`` that come within ``limit`` of triangle ``tri`` (in ``box``)."""
    cx, cy, ux, uy = edges[e, 0], edges[e, 1], edges[e, 2] - edges[e, 0], edges[e, 3] - edges[e, 1]
    lo, hi = clip(0.0, 1.0, (cx, ux), box[0] - limit, box[1] + limit)
    lo, hi = clip(lo, hi, (cy, uy), box[2] - limit, box[3] + limit)
    if lo > hi:
        return
    count = int(walls.edge_floors[e, PIECES])
    first, last = piece_span(lo, hi, count)
    for chunk in range(first // CHUNK, (last + CHUNK - 1) // CHUNK):
        at = int(walls.edge_floors[e, START]) + chunk * RECORD
        if not np.isnan(walls.pool[at]):
            continue
        sx, sy = point(edges, e, chunk * CHUNK / count)
        tx, ty = point(edges, e, min(count, (chunk + 1) * CHUNK) / count)
        if near_triangle(sx, sy, tx, ty, tri, limit):
            _fill(edges, e, chunk, walls)


@numba.njit(**KERNEL)
def prepare(walls, edges, cands, count, tri):
    """Find the floors that segments inside triangle ``tri`` can need of the candidate edges.

    Every candidate is within :attr:`Walls.margin` of ``tri``: its range is found, and where it
    has more than one floor, its chunks within the largest of them.
    """
    box = (min(tri[0, 0], tri[1, 0], tri[2, 0]), max(tri[0, 0], tri[1, 0], tri[2, 0]),
           min(tri[0, 1], tri[1, 1], tri[2, 1]), max(tri[0, 1], tri[1, 1], tri[2, 1]))  # fmt: skip
    floors = walls.edge_floors
    for k in range(count):
        e = cands[k]
        if np.isnan(floors[e, LOW]):
            _range(edges, e, walls)
        if floors[e, LOW] != floors[e, HIGH] and floors[e, START] >= 0.0:
            _fill_near(edges, e, tri, box, floors[e, HIGH], walls)
