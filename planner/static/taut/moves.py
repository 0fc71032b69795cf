"""The local moves of the taut pass: a vertex leaves the path or slides; a bend is split.

Every segment tried must keep each nearby wall's own floor (``walls``, see
:mod:`planner.static.taut.walls`: what the path before the pass had to keep from that wall), so no
move lets a low floor reach a wall the path passed higher. Before a vertex's moves are tried,
the floors they can need are found (:func:`planner.static.taut.walls.prepare`); the bisections then
only read them (:func:`planner.static.taut.keeps.keeps`). A vertex ``v`` between ``a`` and
``b`` (:func:`relax`) leaves the path where the chord ``a-b`` keeps them, else slides towards
the chord, towards ``a`` or towards ``b`` as far as a bisection finds both its segments keep
them, taking the move that saves most. A bend (:func:`split_bends`) gets two more vertices at
the tangent points of the arc the shortest path would follow round the corner (its radius
guessed from the larger floor of the bend's segments). ``floors[i]`` is the floor of the
stretch from vertex ``i`` to ``nxt[i]`` (the smaller of two that merge); the vertices are a
linked list (``prev``, ``nxt``).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from planner.core.jit import KERNEL
from planner.geometry.primitives import segment_parameter
from planner.static.taut.geometry import gather
from planner.static.taut.keeps import keeps
from planner.static.taut.walls import prepare

__all__ = ["relax", "split_bends"]


@numba.njit(**KERNEL)
def _furthest(v, target, ends, edges, cands, count, steps, edge_floors, pool):
    """Largest ``t`` in [0, 1) (bisected) at which ``w = v + t (target - v)`` keeps the floors.

    ``ends`` is (ax, ay, bx, by); both a-w and w-b keep the walls' floors (``edge_floors``,
    ``pool``). A move towards ``a`` keeps a-w on a-v (no check needed), and a move towards ``b``
    keeps w-b on v-b.
    """
    ax, ay, bx, by = ends[0], ends[1], ends[2], ends[3]
    vx, vy, tx, ty = v[0], v[1], target[0], target[1]
    check_a = not (tx == ax and ty == ay)
    check_b = not (tx == bx and ty == by)
    lo, hi = 0.0, 1.0
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        wx, wy = vx + mid * (tx - vx), vy + mid * (ty - vy)
        ok = not check_a or keeps(ax, ay, wx, wy, edges, cands, count, edge_floors, pool)
        if ok and check_b:
            ok = keeps(wx, wy, bx, by, edges, cands, count, edge_floors, pool)
        if ok:
            lo = mid
        else:
            hi = mid
    return lo


@numba.njit(**KERNEL)
def relax(index, walls, points, floors, prev, nxt, i, steps, stamp, mark, cands, tri):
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
    count = gather(index, tri, walls.margin, stamp, mark, cands)
    if count < 0:
        return 0.0
    prepare(walls, edges, cands, count, tri)
    edge_floors, pool = walls.edge_floors, walls.pool
    if keeps(ax, ay, bx, by, edges, cands, count, edge_floors, pool):
        nxt[a], prev[b] = b, a
        floors[a] = min(fa, fb)
        return -1.0
    before = math.hypot(vx - ax, vy - ay) + math.hypot(bx - vx, by - vy)
    dx, dy = bx - ax, by - ay
    t = segment_parameter(vx, vy, ax, ay, bx, by)
    v = np.array([vx, vy])
    ends = np.array([ax, ay, bx, by])
    targets = np.array([[ax + t * dx, ay + t * dy], [ax, ay], [bx, by]])
    best, best_x, best_y = 0.0, vx, vy
    for k in range(3):
        s = _furthest(v, targets[k], ends, edges, cands, count, steps, edge_floors, pool)
        wx, wy = vx + s * (targets[k, 0] - vx), vy + s * (targets[k, 1] - vy)
        saved = before - math.hypot(wx - ax, wy - ay) - math.hypot(bx - wx, by - wy)
        if saved > best:
            best, best_x, best_y = saved, wx, wy
    points[i, 0], points[i, 1] = best_x, best_y
    return best


@numba.njit(**KERNEL)
def _arc_saving(ax, ay, vx, vy, bx, by, floor):
    """What the bend a-v-b would save as three vertices round a corner ``floor`` away (m).

    Also returns how far from ``v`` the new vertices go: the arc's tangent points.
    """
    ux, uy, wx, wy = vx - ax, vy - ay, bx - vx, by - vy
    turn = abs(math.atan2(ux * wy - uy * wx, ux * wx + uy * wy))
    if turn >= 0.5 * math.pi:  # sharper bends are rare and not arcs round one corner
        turn = 0.5 * math.pi
    saving = floor * (2.0 * math.tan(0.5 * turn) - 4.0 * math.tan(0.25 * turn))
    return saving, floor * math.tan(0.5 * turn)


@numba.njit(**KERNEL)
def _place_split(index, walls, points, i, a, b, reach, first, second, steps, stamp, mark, cands,
                 tri):  # fmt: skip
    """Put ``first`` on ``i-a`` and ``second`` on ``i-b``: both parts next to ``i`` keep the floors.

    They go ``reach`` from ``i``, halved until the parts keep it. Returns (placed, next mark).
    """
    vx, vy = points[i, 0], points[i, 1]
    to_a = math.hypot(points[a, 0] - vx, points[a, 1] - vy)
    to_b = math.hypot(points[b, 0] - vx, points[b, 1] - vy)
    for _ in range(steps):
        along_a, along_b = reach / to_a, reach / to_b
        points[first, 0] = vx + (points[a, 0] - vx) * along_a
        points[first, 1] = vy + (points[a, 1] - vy) * along_a
        points[second, 0] = vx + (points[b, 0] - vx) * along_b
        points[second, 1] = vy + (points[b, 1] - vy) * along_b
        tri[0], tri[1], tri[2] = points[first], points[i], points[second]
        mark += 1
        count = gather(index, tri, walls.margin, stamp, mark, cands)
        if count >= 0:
            prepare(walls, index[0], cands, count, tri)
            edges, edge_floors, pool = index[0], walls.edge_floors, walls.pool
            fx, fy = points[first, 0], points[first, 1]
            sx, sy = points[second, 0], points[second, 1]
            if keeps(fx, fy, vx, vy, edges, cands, count, edge_floors, pool) and keeps(
                vx, vy, sx, sy, edges, cands, count, edge_floors, pool
            ):
                return True, mark
        reach *= 0.5
    return False, mark


@numba.njit(**KERNEL)
def split_bends(index, walls, points, floors, prev, nxt, goal, size, i, budget, steps, tolerance,
                stamp, mark, cands, active):  # fmt: skip
    """Give each bend two more vertices, one on each of its segments, where that shortens.

    The new vertices split the bend's segments at the arc's tangent points; the parts next to
    the bend count as the stretch of the larger of its two floors, the outer parts as their
    segment's. Then the bend's vertex moves between them; a split that saves no more than
    ``tolerance`` is undone. Goes from vertex ``i`` on, at most ``budget`` bends. Returns (the
    vertices now in use, next mark, the vertex to go on from: ``goal`` when all are done).
    """
    tri = np.empty((3, 2))
    for _ in range(budget):
        if i == goal or size + 2 > points.shape[0]:
            return size, mark, goal
        a, b = prev[i], nxt[i]
        ax, ay, vx, vy = points[a, 0], points[a, 1], points[i, 0], points[i, 1]
        bx, by = points[b, 0], points[b, 1]
        fa, fb = floors[a], floors[i]
        expected, reach = _arc_saving(ax, ay, vx, vy, bx, by, max(fa, fb))
        reach = min(reach, 0.5 * math.hypot(ax - vx, ay - vy), 0.5 * math.hypot(bx - vx, by - vy))
        if expected <= 10.0 * tolerance or reach <= 0.0:
            i = b
            continue
        first, second = size, size + 1
        placed, mark = _place_split(
            index, walls, points, i, a, b, reach, first, second, steps, stamp, mark, cands, tri
        )
        if not placed:
            i = b
            continue
        floors[first], floors[i], floors[second] = max(fa, fb), max(fa, fb), fb
        nxt[a], prev[first], nxt[first], prev[i] = first, a, i, first
        nxt[i], prev[second], nxt[second], prev[b] = second, i, b, second
        mark += 1
        gain = relax(index, walls, points, floors, prev, nxt, i, steps, stamp, mark, cands, tri)
        if 0.0 <= gain <= tolerance:  # undo: the bend stays one vertex where it was
            points[i, 0], points[i, 1] = vx, vy
            floors[i] = fb
            nxt[a], prev[i], nxt[i], prev[b] = i, a, b, i
        else:
            size += 2
            active[a] = active[first] = active[second] = active[b] = True
            active[i] = gain > 0.0
        i = b
    return size, mark, i
