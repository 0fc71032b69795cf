"""The taut pass's check: whether a tried segment keeps each nearby wall's floor.

It only reads what :func:`planner.static.taut.walls.prepare` found for the triangle the segment lies
in (``edge_floors`` and ``pool`` of :class:`planner.static.taut.walls.Walls`, passed as plain arrays
so that a call counts no references). An edge whose largest floor the segment keeps passes; one
it comes closer to than the smallest fails; otherwise its chunks near the segment are tested,
each first as a whole run of pieces against the chunk's own smallest and largest floor, then
piece by piece. A chunk that was not found (never near the triangle) is held to the edge's
largest floor: more than it must keep, never less.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from planner.core.jit import IEEE_KERNEL, INLINE
from planner.geometry.primitives import closer_than
from planner.static.taut.walls import (
    CHUNK,
    HIGH,
    LOW,
    PIECES,
    RECORD,
    START,
    clip,
    piece_span,
    point,
)

__all__ = ["keeps"]


@numba.njit(**INLINE)
def _span(ax, ay, bx, by, edges, e, limit, count):
    """The pieces (first, last + 1) of edge ``e`` that may come within ``limit`` of a-b.

    The box round a-b widened by ``limit`` along and across it holds every such point;
    ``count`` is how many pieces the edge has.
    """
    cx, cy, ux, uy = edges[e, 0], edges[e, 1], edges[e, 2] - edges[e, 0], edges[e, 3] - edges[e, 1]
    length = math.sqrt((bx - ax) ** 2 + (by - ay) ** 2)
    wx, wy = ((bx - ax) / length, (by - ay) / length) if length > 0.0 else (1.0, 0.0)
    along = (cx - ax) * wx + (cy - ay) * wy, ux * wx + uy * wy
    across = (cx - ax) * -wy + (cy - ay) * wx, ux * -wy + uy * wx
    lo, hi = clip(0.0, 1.0, along, -limit, length + limit)
    lo, hi = clip(lo, hi, across, -limit, limit)
    if lo > hi:
        return 0, 0
    return piece_span(lo, hi, count)


@numba.njit(**INLINE)
def _keeps_pieces(ax, ay, bx, by, edges, e, edge_floors, pool):
    """Whether segment a-b keeps the floor of each piece of edge ``e`` near it."""
    high, count = edge_floors[e, HIGH], int(edge_floors[e, PIECES])
    first, last = _span(ax, ay, bx, by, edges, e, high, count)
    for chunk in range(first // CHUNK, (last + CHUNK - 1) // CHUNK):
        base = chunk * CHUNK
        at = int(edge_floors[e, START]) + chunk * RECORD
        lo, hi = (high, high) if np.isnan(pool[at]) else (pool[at], pool[at + 1])
        run_first, run_last = max(first, base), min(last, base + CHUNK)
        cx, cy = point(edges, e, run_first / count)
        dx, dy = point(edges, e, run_last / count)
        if not closer_than(ax, ay, bx, by, cx, cy, dx, dy, hi):
            continue  # the run keeps even its largest floor
        if lo == hi or closer_than(ax, ay, bx, by, cx, cy, dx, dy, lo):
            return False  # some piece of it is closer than its smallest floor
        for p in range(run_first, run_last):
            cx, cy = point(edges, e, p / count)
            dx, dy = point(edges, e, (p + 1) / count)
            if closer_than(ax, ay, bx, by, cx, cy, dx, dy, pool[at + 2 + p - base]):
                return False
    return True


@numba.njit(**IEEE_KERNEL)
def keeps(ax, ay, bx, by, edges, cands, count, edge_floors, pool):
    """Whether segment a-b keeps every candidate edge's pieces' floors (prepared for them)."""
    for k in range(count):
        e = cands[k]
        cx, cy, dx, dy = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
        low, high = edge_floors[e, LOW], edge_floors[e, HIGH]
        if not closer_than(ax, ay, bx, by, cx, cy, dx, dy, high):
            continue
        if low == high or closer_than(ax, ay, bx, by, cx, cy, dx, dy, low):
            return False
        if not _keeps_pieces(ax, ay, bx, by, edges, e, edge_floors, pool):
            return False
    return True
