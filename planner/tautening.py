"""Tautening: slide a polyline's vertices off the cell centres to shorten it, keeping each floor.

After the shortcuts every vertex still sits on a cell centre and every segment was checked
against the grid's clearance field, a lower bound that is up to about a cell too cautious. The
taut pass moves the vertices continuously: each interior vertex ``v`` between ``a`` and ``b``
tries to leave the path (the chord ``a-b``), else to slide towards the chord, towards ``a`` or
towards ``b`` (each move never lengthens ``a-v-b``), as far as a bisection finds that both its
segments keep their floors. Clearance is checked exactly against the obstacles' edges
(:class:`planner.edges.EdgeIndex`), so a segment comes to exactly its floor where it bends round
a corner and never below it.
A bend stays one vertex (where the shortest path would follow an arc round the corner): on
Hamburg, splitting the segments and relaxing again saved 0.04 % of the length for 10 % more
waypoints.

Each segment has its own floor (what the shortcut that made it had to keep: its stretch's
clearance, capped and less the slack, never less than the required clearance); a vertex that
leaves the path merges two floors into the smaller, as a shortcut over both stretches would.
The pass is deterministic, bounded by ``TautConfig.sweeps`` and the deadline, and
only ever shortens.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from planner.config import TautConfig
from planner.deadline import Deadline
from planner.edges import EdgeIndex, _crosses

__all__ = ["TautResult", "tauten"]

_CANDIDATE_CAPACITY = 4_096  # edges near one vertex's triangle; more and the vertex stays put


@dataclass(frozen=True)
class TautResult:
    """The tautened polyline, its segments' floors, and the length it saved (m)."""

    points: np.ndarray
    floors_m: np.ndarray
    saved_m: float


@numba.njit(nogil=True, cache=True, inline="always")
def _point_segment_sq(px, py, ax, ay, bx, by):
    """Squared distance from point p to segment a-b."""
    dx, dy = bx - ax, by - ay
    span = dx * dx + dy * dy
    t = 0.0 if span == 0.0 else min(1.0, max(0.0, ((px - ax) * dx + (py - ay) * dy) / span))
    ex, ey = px - ax - t * dx, py - ay - t * dy
    return ex * ex + ey * ey


@numba.njit(nogil=True, cache=True, inline="always")
def _closer_than(ax, ay, bx, by, edges, e, limit):
    """Whether segment a-b comes closer than ``limit`` to edge ``e`` (touching or crossing it)."""
    cx, cy, dx, dy = edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
    if (
        min(cx, dx) - max(ax, bx) >= limit
        or min(ax, bx) - max(cx, dx) >= limit
        or min(cy, dy) - max(ay, by) >= limit
        or min(ay, by) - max(cy, dy) >= limit
    ):
        return False  # fmt: skip
    if _crosses(ax, ay, bx, by, cx, cy, dx, dy):
        return True
    square = limit * limit
    return (
        _point_segment_sq(ax, ay, cx, cy, dx, dy) < square
        or _point_segment_sq(bx, by, cx, cy, dx, dy) < square
        or _point_segment_sq(cx, cy, ax, ay, bx, by) < square
        or _point_segment_sq(dx, dy, ax, ay, bx, by) < square
    )


@numba.njit(nogil=True, cache=True)
def _keeps(ax, ay, bx, by, floor, edges, cands, count):
    """Whether segment a-b keeps ``floor`` from every candidate edge."""
    for k in range(count):
        if _closer_than(ax, ay, bx, by, edges, cands[k], floor):
            return False
    return True


@numba.njit(nogil=True, cache=True)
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


@numba.njit(nogil=True, cache=True)
def _near_triangle(edges, e, tri, margin):
    """Whether edge ``e`` comes closer than ``margin`` to the (filled) triangle ``tri``."""
    for k in range(3):
        if _closer_than(
            tri[k, 0], tri[k, 1], tri[(k + 1) % 3, 0], tri[(k + 1) % 3, 1], edges, e, margin
        ):
            return True  # fmt: skip
    px, py = edges[e, 0], edges[e, 1]  # else it is near only if wholly inside
    inside = 0
    for k in range(3):
        ax, ay = tri[k, 0], tri[k, 1]
        bx, by = tri[(k + 1) % 3, 0], tri[(k + 1) % 3, 1]
        side = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
        inside += 1 if side > 0 else (-1 if side < 0 else 0)
    return abs(inside) == 3


@numba.njit(nogil=True, cache=True)
def _outward_sides(tri):
    """Each side of ``tri`` as (nx, ny, c): ``nx x + ny y - c`` is the distance outside it."""
    orientation = (tri[1, 0] - tri[0, 0]) * (tri[2, 1] - tri[0, 1]) - (tri[1, 1] - tri[0, 1]) * (
        tri[2, 0] - tri[0, 0]
    )
    sign = 1.0 if orientation >= 0 else -1.0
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


@numba.njit(nogil=True, cache=True, inline="always")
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


@numba.njit(nogil=True, cache=True)
def _gather(index, tri, margin, stamp, mark, cands):
    """Edges closer than ``margin`` to triangle ``tri``, into ``cands``; their count.

    Returns ``-1`` when more than ``cands`` can hold are near (the vertex then stays put).
    """
    edges, starts, members, origin, bucket, rows, cols = index
    low_y = min(tri[0, 1], tri[1, 1], tri[2, 1]) - margin
    high_y = max(tri[0, 1], tri[1, 1], tri[2, 1]) + margin
    r0 = min(max(int(math.floor((low_y - origin[1]) / bucket)), 0), rows - 1)
    r1 = min(max(int(math.floor((high_y - origin[1]) / bucket)), 0), rows - 1)
    sides = _outward_sides(tri)
    count = 0
    for r in range(r0, r1 + 1):
        band_low = origin[1] + r * bucket - margin
        x0, x1 = _band_span(tri, band_low, band_low + bucket + 2 * margin)
        if x0 > x1:
            continue
        c0 = min(max(int(math.floor((x0 - margin - origin[0]) / bucket)), 0), cols - 1)
        c1 = min(max(int(math.floor((x1 + margin - origin[0]) / bucket)), 0), cols - 1)
        for c in range(c0, c1 + 1):
            b = r * cols + c
            for k in range(starts[b], starts[b + 1]):
                e = members[k]
                if stamp[e] == mark:
                    continue
                stamp[e] = mark
                if _beyond_a_side(edges, e, sides, margin):
                    continue
                if _near_triangle(edges, e, tri, margin):
                    if count == cands.shape[0]:
                        return -1
                    cands[count] = e
                    count += 1
    return count


@numba.njit(nogil=True, cache=True)
def _furthest(v, target, ends, floors, edges, cands, count, steps):
    """Largest ``t`` in [0, 1) (bisected) at which ``w = v + t (target - v)`` keeps both floors.

    ``ends`` is (ax, ay, bx, by) and ``floors`` those of a-w and w-b. A move towards ``a``
    keeps a-w on a-v (no check needed), and a move towards ``b`` keeps w-b on v-b.
    """
    ax, ay, bx, by = ends[0], ends[1], ends[2], ends[3]
    vx, vy, tx, ty = v[0], v[1], target[0], target[1]
    check_a = not (tx == ax and ty == ay)
    check_b = not (tx == bx and ty == by)
    lo, hi = 0.0, 1.0
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        wx, wy = vx + mid * (tx - vx), vy + mid * (ty - vy)
        ok = not check_a or _keeps(ax, ay, wx, wy, floors[0], edges, cands, count)
        if ok and check_b:
            ok = _keeps(wx, wy, bx, by, floors[1], edges, cands, count)
        if ok:
            lo = mid
        else:
            hi = mid
    return lo


@numba.njit(nogil=True, cache=True)
def _relax(index, points, floors, prev, nxt, i, steps, stamp, mark, cands, tri):
    """One visit of vertex ``i``: leave the path, or make the move that shortens it most.

    Returns the length saved (m), or ``-1.0`` when the vertex left the path.
    """
    edges = index[0]
    a, b = prev[i], nxt[i]
    ax, ay, vx, vy = points[a, 0], points[a, 1], points[i, 0], points[i, 1]
    bx, by = points[b, 0], points[b, 1]
    fa, fb = floors[a], floors[i]
    tri[0, 0], tri[0, 1], tri[1, 0], tri[1, 1] = ax, ay, vx, vy
    tri[2, 0], tri[2, 1] = bx, by
    count = _gather(index, tri, max(fa, fb), stamp, mark, cands)
    if count < 0:
        return 0.0
    if _keeps(ax, ay, bx, by, min(fa, fb), edges, cands, count):
        nxt[a], prev[b] = b, a
        floors[a] = min(fa, fb)
        return -1.0
    before = math.hypot(vx - ax, vy - ay) + math.hypot(bx - vx, by - vy)
    dx, dy = bx - ax, by - ay
    span = dx * dx + dy * dy
    t = 0.0 if span == 0.0 else min(1.0, max(0.0, ((vx - ax) * dx + (vy - ay) * dy) / span))
    v = np.array([vx, vy])
    ends = np.array([ax, ay, bx, by])
    pair = np.array([fa, fb])
    targets = np.array([[ax + t * dx, ay + t * dy], [ax, ay], [bx, by]])
    best, best_x, best_y = 0.0, vx, vy
    for k in range(3):
        s = _furthest(v, targets[k], ends, pair, edges, cands, count, steps)
        wx, wy = vx + s * (targets[k, 0] - vx), vy + s * (targets[k, 1] - vy)
        saved = before - math.hypot(wx - ax, wy - ay) - math.hypot(bx - wx, by - wy)
        if saved > best:
            best, best_x, best_y = saved, wx, wy
    points[i, 0], points[i, 1] = best_x, best_y
    return best


@numba.njit(nogil=True, cache=True)
def _sweep(index, points, floors, prev, nxt, active, steps, tolerance, stamp, mark, cands):
    """Visit every active interior vertex once, in order; returns (saved m, visits, next mark)."""
    n = points.shape[0]
    tri = np.empty((3, 2))
    saved = 0.0
    visits = 0
    touched = np.zeros(n, dtype=np.bool_)
    i = nxt[0]
    while i != n - 1:
        following = nxt[i]
        if active[i]:
            mark += 1
            visits += 1
            gain = _relax(index, points, floors, prev, nxt, i, steps, stamp, mark, cands, tri)
            if gain < 0.0 or gain > tolerance:
                touched[prev[i]] = touched[following] = True
                touched[i] = gain >= 0.0
            if gain > 0.0:
                saved += gain
        i = following
    active[:] = touched
    active[0] = active[n - 1] = False
    return saved, visits, mark


def _alive(nxt: np.ndarray) -> np.ndarray:
    """The indices of the vertices still on the path, in order."""
    order = [0]
    while order[-1] != len(nxt) - 1:
        order.append(int(nxt[order[-1]]))
    return np.array(order, dtype=np.int64)


def _relax_all(
    index: EdgeIndex,
    points: np.ndarray,
    floors: np.ndarray,
    config: TautConfig,
    deadline: Deadline,
) -> tuple[np.ndarray, np.ndarray]:
    """Relax until nothing moves by ``tolerance_m`` or ``sweeps`` are done."""
    n = len(points)
    points = points.copy()
    floors = np.append(floors, 0.0)  # floors[i]: the segment from i to its next vertex
    prev = np.arange(-1, n - 1, dtype=np.int64)
    nxt = np.arange(1, n + 1, dtype=np.int64)
    active = np.ones(n, dtype=np.bool_)
    active[0] = active[-1] = False
    cands = np.empty(_CANDIDATE_CAPACITY, dtype=np.int64)
    stamp = np.zeros(len(index.edges), dtype=np.int64)  # the last visit that saw each edge
    kernel = (index.edges, index.starts, index.members, index.origin, index.bucket_m,
              index.rows, index.cols)  # fmt: skip
    mark = 0
    for _ in range(config.sweeps):
        deadline.check("tautening")
        _, visits, mark = _sweep(
            kernel, points, floors, prev, nxt, active, config.bisection_steps,
            config.tolerance_m, stamp, mark, cands,
        )  # fmt: skip
        if not active.any() or visits == 0:
            break
    kept = _alive(nxt)
    return points[kept], floors[kept[:-1]]


def tauten(
    index: EdgeIndex,
    points: np.ndarray,
    floors_m: np.ndarray,
    config: TautConfig | None = None,
    *,
    deadline: Deadline | None = None,
) -> TautResult:
    """Shorten ``points`` by moving its interior vertices; segment ``i`` keeps ``floors_m[i]``.

    Every segment of the input must keep its floor (the shortcuts' output does, checked more
    cautiously); so does every segment of the output, checked exactly against ``index``.

    >>> import shapely
    >>> from planner.types import Bounds
    >>> index = EdgeIndex.over([shapely.box(4, 0, 6, 4)], Bounds(0, 0, 10, 10))
    >>> bent = np.array([[0.5, 2.0], [5.0, 6.5], [9.5, 2.0]])
    >>> result = tauten(index, bent, np.array([1.0, 1.0]))
    >>> result.points.round(2).tolist(), round(result.saved_m, 2)
    ([[0.5, 2.0], [5.0, 6.38], [9.5, 2.0]], 0.17)
    >>> bool(index.polyline_distance(result.points) >= 1.0)
    True
    """
    config = config or TautConfig()
    deadline = deadline or Deadline.never()
    points = np.ascontiguousarray(points, dtype=float)
    floors = np.ascontiguousarray(floors_m, dtype=float)
    if len(points) < 3:
        return TautResult(points, floors, 0.0)
    if not len(index.edges):  # nothing to keep clear of: the chord
        chord = points[[0, -1]]
        return TautResult(chord, floors.min(keepdims=True), _saved(points, chord))
    taut, taut_floors = _relax_all(index, points, floors, config, deadline)
    return TautResult(taut, taut_floors, _saved(points, taut))


def _saved(before: np.ndarray, after: np.ndarray) -> float:
    """Length of ``before`` less that of ``after`` (m)."""
    return float(
        np.hypot(*np.diff(before, axis=0).T).sum() - np.hypot(*np.diff(after, axis=0).T).sum()
    )
