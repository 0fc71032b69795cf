"""The A* kernel: bounded chunks of expansions over a padded grid's flat cells, and the trace.

8-connected steps (cardinal 1, diagonal sqrt 2) whose cost may be weighted by the mean factor
of their two cells, the octile heuristic, the open list of :mod:`planner.search.heap`. The
kernel releases the GIL and takes every working array from its caller
(:mod:`planner.search.scratch`); :func:`planner.search.astar.astar_search` is the facade.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from planner.core.jit import HOT_KERNEL, INLINE, KERNEL
from planner.search.heap import pop, sift_up

__all__ = ["BUDGET", "EXHAUSTED", "FOUND", "expand", "octile", "trace"]

_SQRT2 = math.sqrt(2.0)
_UNSEEN, _CLOSED = 0, -1  # else a heap slot is stored as position + 1
FOUND, EXHAUSTED, BUDGET = 0, 1, 2  # how a chunk of expansions ended
_TIE = 1e-9


@numba.njit(**INLINE)
def octile(row: int, col: int, goal_row: int, goal_col: int) -> float:
    """The octile distance between two cells: the heuristic, exact on an open grid."""
    dr = abs(row - goal_row)
    dc = abs(col - goal_col)
    return max(dr, dc) + (_SQRT2 - 1.0) * min(dr, dc)


@numba.njit(**INLINE)
def _relax(node, nb, length, inside, row, col, g_node, c_node, arrays, goal, size):
    """Reach ``nb`` (at ``row``, ``col``) from ``node`` by a step of ``length``; the new size.

    ``inside`` is whether ``nb`` is in the band; ``arrays`` are the search's
    ``(cost, use_cost, g, parent, slot, heap, key)``, ``goal`` its (row, col).
    """
    cost, use_cost, g, parent, slot, heap, key = arrays
    seen = slot[nb]
    if seen == _CLOSED or not inside:
        return size
    step = length
    if use_cost:
        step *= 0.5 * (c_node + cost[nb])
    new_g = g_node + step
    if seen == _UNSEEN or new_g < g[nb]:
        g[nb] = new_g
        parent[nb] = node
        new_key = new_g + octile(row, col, goal[0], goal[1])
        new_key -= _TIE * new_g
        position = seen - 1
        if seen == _UNSEEN:
            position = size
            size += 1
        sift_up(heap, key, slot, position, nb, new_key)
    return size


@numba.njit(**HOT_KERNEL)
def expand(moves, cost, use_cost, band, cols, goal, search, state, budget):
    """Run up to ``budget`` expansions; ``state`` holds (heap size, expanded, status).

    ``moves`` and ``cost`` are the :class:`planner.search.astar.SearchGrid`'s: ``moves`` holds, per
    cell of the padded grid, one bit per allowed step, so the kernel reads no neighbour to know
    where it may go; the steps are taken in the order of :data:`planner.search.astar.MOVE_STEPS`.
    ``band`` is a :class:`planner.search.astar.Band`'s arrays and whether to keep to it; ``search``
    the working arrays ``(g, parent, slot, closed, heap, key)``
    (:mod:`planner.search.scratch`; the open list is :mod:`planner.search.heap`).
    The heap key is ``f - _TIE * g``: ties in ``f`` go to the deeper node;
    ``_TIE * g`` stays far below the smallest difference between two distinct octile lengths
    of such grids. Expanded cells are listed in ``closed``.
    """
    marked, row_block, col_block, use_band = band
    g, parent, slot, closed, heap, key = search
    arrays = (cost, use_cost, g, parent, slot, heap, key)
    at_goal = (goal // cols, goal % cols)
    size, expanded = state[0], state[1]
    for _ in range(budget):
        if size == 0:
            state[0], state[1], state[2] = size, expanded, EXHAUSTED
            return
        node = pop(heap, key, slot, size)
        size -= 1
        slot[node] = _CLOSED
        closed[expanded] = node
        expanded += 1
        if node == goal:
            state[0], state[1], state[2] = size, expanded, FOUND
            return
        r = node // cols
        c = node - r * cols
        g_node, allowed = g[node], moves[node]
        c_node = cost[node] if use_cost else cost[0]
        up = mid = down = left = centre = right = 0
        if use_band:  # the blocks of the rows and columns around the node
            up, mid, down = row_block[r - 1], row_block[r], row_block[r + 1]
            left, centre, right = col_block[c - 1], col_block[c], col_block[c + 1]
        if allowed & 1:  # the steps of MOVE_STEPS, in its order
            inside = not use_band or marked[up + centre] != 0
            size = _relax(node, node - cols, 1.0, inside, r - 1, c, g_node, c_node, arrays,
                          at_goal, size)  # fmt: skip
        if allowed & 2:
            inside = not use_band or marked[down + centre] != 0
            size = _relax(node, node + cols, 1.0, inside, r + 1, c, g_node, c_node, arrays,
                          at_goal, size)  # fmt: skip
        if allowed & 4:
            inside = not use_band or marked[mid + left] != 0
            size = _relax(node, node - 1, 1.0, inside, r, c - 1, g_node, c_node, arrays,
                          at_goal, size)  # fmt: skip
        if allowed & 8:
            inside = not use_band or marked[mid + right] != 0
            size = _relax(node, node + 1, 1.0, inside, r, c + 1, g_node, c_node, arrays,
                          at_goal, size)  # fmt: skip
        if allowed & 16:
            inside = not use_band or marked[up + left] != 0
            size = _relax(node, node - cols - 1, _SQRT2, inside, r - 1, c - 1, g_node, c_node,
                          arrays, at_goal, size)  # fmt: skip
        if allowed & 32:
            inside = not use_band or marked[up + right] != 0
            size = _relax(node, node - cols + 1, _SQRT2, inside, r - 1, c + 1, g_node, c_node,
                          arrays, at_goal, size)  # fmt: skip
        if allowed & 64:
            inside = not use_band or marked[down + left] != 0
            size = _relax(node, node + cols - 1, _SQRT2, inside, r + 1, c - 1, g_node, c_node,
                          arrays, at_goal, size)  # fmt: skip
        if allowed & 128:
            inside = not use_band or marked[down + right] != 0
            size = _relax(node, node + cols + 1, _SQRT2, inside, r + 1, c + 1, g_node, c_node,
                          arrays, at_goal, size)  # fmt: skip
    state[0], state[1], state[2] = size, expanded, BUDGET


@numba.njit(**KERNEL)
def trace(parent, start, goal, cols):
    """Cells (N x 2) from start to goal along the parent links, and the octile length."""
    count = 1
    node = goal
    while node != start:
        node = parent[node]
        count += 1
    cells = np.empty((count, 2), dtype=np.int64)  # in padded coordinates
    node = goal
    length = 0.0
    for i in range(count - 1, -1, -1):
        cells[i, 0], cells[i, 1] = node // cols, node % cols
        if i < count - 1:
            diagonal = cells[i, 0] != cells[i + 1, 0] and cells[i, 1] != cells[i + 1, 1]
            length += _SQRT2 if diagonal else 1.0
        node = parent[node]
    return cells, length
