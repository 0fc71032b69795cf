"""Safe-interval path planning (SIPP, Phillips and Likhachev 2011) on the A* grid, as numba.

A state is a cell and one of its safe intervals (:mod:`planner.timed.intervals`); a cell no mover
comes near has one state, so with no movers this is the A* of :mod:`planner.search.astar` (same
cost, heuristic, tie-break and heap: the same path). Moving from ``a`` to ``b`` takes
``step * resolution / speed`` seconds; where the UAV can hover it may wait at ``a`` inside
``a``'s interval and arrives as early as ``b``'s interval allows. Edges between two cells a
mover ever comes near are checked exactly (closed form, piece by piece of its track); if one
fails, later departures are tried in ``retry_step_s`` steps. The exact start and goal points
are joined to their cells (or, with a mover near, to the cells around them) by legs checked
the same way. The cost is the A* cost (potential-weighted length, in cells, each cell's
soft-zone weight added to its factor: the static A* grid's ``cost``) times ``1 + U``
with ``U`` the velocity-aware repulsion of the movers (Ge and Cui 2002: the distance a
closing obstacle needs to be braked for, ``v_ro^2 / 2 a_max``, is taken off the gap), plus
``wait_weight`` per cell of flight time spent waiting. The labels keep the cheapest arrival
per state, the earliest among equals.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from planner.core.jit import HOT_KERNEL, IEEE_KERNEL, INLINE
from planner.moving.pieces import block_index
from planner.search.astar_kernel import octile as _octile
from planner.search.heap import pop, sift_up
from planner.timed.intervals import CLEAR, resolve
from planner.timed.sipp_steps import (
    P_GX,
    P_GY,
    P_HOVER,
    P_LATEST,
    P_SPEED,
    P_SX,
    P_SY,
    P_T0,
    P_WAIT,
    depart,
    repulsion,
)

__all__ = [
    "BUDGET",
    "EXHAUSTED",
    "FOUND",
    "GOAL",
    "GROW",
    "START",
    "expand",
    "trace",
]

_SQRT2 = math.sqrt(2.0)
_ROW_STEP = np.array([-1, 1, 0, 0, -1, -1, 1, 1], dtype=np.int64)
_COL_STEP = np.array([0, 0, -1, 1, -1, 1, -1, 1], dtype=np.int64)
_UNSEEN, _CLOSED = 0, -1
FOUND, EXHAUSTED, BUDGET, GROW = 0, 1, 2, 3
START, GOAL = 0, 1  # the exact start and goal points' states (border cells: never free)
_TIE = 1e-9
_WINDOW_S = 1e-6  # the cells' near windows are widened by this much (float safety)


@numba.njit(**INLINE)
def _centre(cell, pc, min_x, min_y, res):
    return min_x + (cell % pc - 0.5) * res, min_y + (cell // pc - 0.5) * res


@numba.njit(**HOT_KERNEL)
def _relax(node, succ, new_g, t_arr, h, g, arrive, parent, heap, key, slot, size):
    seen = slot[succ]
    if seen == _CLOSED or not (seen == _UNSEEN or new_g < g[succ]):
        return size
    g[succ], arrive[succ], parent[succ] = new_g, t_arr, node
    position = seen - 1
    if seen == _UNSEEN:
        position = size
        size += 1
    sift_up(heap, key, slot, position, succ, new_g + h - _TIE * new_g)
    return size


@numba.njit(**HOT_KERNEL)
def expand(moves, cost, use_cost, band, use_band, pc, geometry, lazy, ends, params, search, state,
           budget):  # fmt: skip
    """Run up to ``budget`` expansions; ``state`` holds (heap size, expanded, status).

    ``moves`` (uint8, padded, flat) has bit ``k`` set where step ``k`` is allowed (as
    :mod:`planner.search.astar` takes it); with ``use_band`` only the cells of ``band`` (marked
    blocks, the block of each padded row and column: :class:`planner.search.astar.Band`) are
    entered.
    ``geometry`` is (min_x, min_y, resolution); ``lazy`` the arrays of
    :class:`planner.timed.intervals.SafeIntervals` (cells are resolved as they are first touched);
    ``ends`` (start cells, goal cells, goal cell); ``search`` the arrays (g, arrive, parent,
    heap, key, slot). A state is left one step's
    flight before its successor's arrival. States: :data:`START`, :data:`GOAL` (two border
    cells, never free), padded cells no mover comes near, then ``N + q`` for interval ``q``.
    Where the intervals may run out of room the status is :data:`GROW` before an expansion.
    """
    min_x, min_y, res = geometry
    marked, row_block, col_block = band
    (_, pieces, piece_offsets, _, blocks, block_cols, status, records, masks,
     iv_lo, iv_hi, iv_cell, counts, scratch, windows, _, _, _) = lazy  # fmt: skip
    start_cells, goal_cells, goal = ends
    # records one expansion may add: its 8 steps, or the start's legs to every cell it joins
    most = max(9, start_cells.shape[0] + 1)
    room = most * scratch.shape[1]  # intervals a cell may have: its pieces and zone windows, + 1
    every = ~np.uint64(0)
    none = np.uint64(0)
    g, arrive, parent, heap, key, slot = search
    n_cells = moves.shape[0]
    speed, t0 = params[P_SPEED], params[P_T0]
    wait_per_s = params[P_WAIT] * speed / res
    all_movers = every if piece_offsets.shape[0] > 1 else none
    goal_row, goal_col = goal // pc, goal % pc
    gx, gy = params[P_GX], params[P_GY]
    latest_arrival = params[P_LATEST]
    size, expanded = state[0], state[1]
    for _ in range(budget):
        if size == 0:
            state[0], state[1], state[2] = size, expanded, EXHAUSTED
            return
        if counts[0] + most > records.shape[0] or counts[1] + room > iv_lo.shape[0]:
            state[0], state[1], state[2] = size, expanded, GROW
            return
        node = pop(heap, key, slot, size)
        size -= 1
        slot[node] = _CLOSED
        expanded += 1
        if node == GOAL:
            state[0], state[1], state[2] = size, expanded, FOUND
            return
        t_a, g_node = arrive[node], g[node]
        a, hi_i = node, np.inf  # the end of the node's safe interval
        if node == START:
            ax, ay, a = params[P_SX], params[P_SY], -1
        else:
            if node >= n_cells:
                a = iv_cell[node - n_cells]
                hi_i = iv_hi[node - n_cells]
            ax, ay = _centre(a, pc, min_x, min_y, res)
        row, col = a // pc, a % pc
        edge_a, allowed = none, 0
        if a >= 0:
            allowed = moves[a]
            if status[a] > 0:
                edge_a = masks[status[a] - 1, 0]
        count = start_cells.shape[0] if a < 0 else 8
        for k in range(count):
            if a < 0:
                b = start_cells[k]
                b_row, b_col = b // pc, b % pc
                bx, by = _centre(b, pc, min_x, min_y, res)
                length = math.hypot(bx - ax, by - ay) / res
                step = 0.0 if count == 1 else length
                which, t_hold = all_movers, t0
            else:
                if not (allowed >> k) & 1:
                    continue
                d_row, d_col = _ROW_STEP[k], _COL_STEP[k]
                b_row, b_col = row + d_row, col + d_col
                if use_band and marked[row_block[b_row] + col_block[b_col]] == 0:
                    continue
                b = a + d_row * pc + d_col
                length = _SQRT2 if k >= 4 else 1.0
                step = length
                if use_cost:
                    step *= 0.5 * (cost[a] + cost[b])
                bx, by = ax + d_col * res, ay + d_row * res
                which, t_hold = none, -1.0
            if blocks[block_index(b_row - 1, b_col - 1, block_cols)] == 0:
                st_b = CLEAR  # no mover reaches the block: no status to read
            else:
                st_b = status[b]
                if st_b == 0:
                    st_b = resolve(b, b_row - 1, b_col - 1, lazy)
            tau = length * res / speed
            h = _octile(b_row, b_col, goal_row, goal_col)
            if st_b < 0 and (a >= 0 or all_movers == none):  # no mover near b: A*'s step
                if slot[b] != _CLOSED and t_a + tau <= latest_arrival:
                    size = _relax(node, b, g_node + step, t_a + tau, h, g, arrive, parent,
                                  heap, key, slot, size)  # fmt: skip
                continue
            first, last, near_b = b, b + 1, none
            edge_from, edge_to, near_from, near_to = -np.inf, np.inf, -np.inf, np.inf
            if st_b > 0:
                first = n_cells + records[st_b - 1, 0]
                last = n_cells + records[st_b - 1, 1]
                near_b = masks[st_b - 1, 1]
                near_from, near_to = (
                    windows[st_b - 1, 2] - _WINDOW_S,
                    windows[st_b - 1, 3] + _WINDOW_S,
                )
                if a >= 0:
                    which = edge_a & masks[st_b - 1, 0]
                    edge_from, edge_to = (
                        windows[st_b - 1, 0] - _WINDOW_S,
                        windows[st_b - 1, 1] + _WINDOW_S,
                    )
            for succ in range(first, last):
                lo_j, hi_j = t0, np.inf
                if succ >= n_cells:
                    lo_j, hi_j = iv_lo[succ - n_cells], iv_hi[succ - n_cells]
                if lo_j > hi_i + tau:
                    break
                if slot[succ] == _CLOSED:
                    continue
                t_dep = max(t_a, lo_j - tau)
                latest = min(hi_i, hi_j - tau)
                if params[P_HOVER] == 0 and t_dep > t_a:
                    continue
                t_dep = depart(lazy, which, params, ax, ay, bx, by, t_hold, t_dep, tau, latest,
                                edge_from, edge_to)  # fmt: skip
                if t_dep < 0:
                    continue
                cost_b = step
                if near_b != 0 and near_from <= t_dep + tau <= near_to:
                    ux, uy = 0.0, 0.0
                    if tau > 0:  # a leg from a start point at its cell's centre is empty
                        ux, uy = (bx - ax) / tau, (by - ay) / tau
                    t_b = t_dep + tau
                    cost_b *= 1.0 + repulsion(lazy, near_b, params, bx, by, ux, uy, t_b)
                new_g = g_node + cost_b + wait_per_s * (t_dep - t_a)
                size = _relax(node, succ, new_g, t_dep + tau, h, g, arrive, parent,
                              heap, key, slot, size)  # fmt: skip
        if a >= 0 and abs(row - goal_row) <= 1 and abs(col - goal_col) <= 1:
            for k in range(goal_cells.shape[0]):
                if goal_cells[k] != a:
                    continue
                length = math.hypot(gx - ax, gy - ay) / res
                tau = length * res / speed
                t_dep = depart(lazy, all_movers, params, ax, ay, gx, gy, -1.0, t_a, tau, hi_i,
                                -np.inf, np.inf)  # fmt: skip
                if t_dep >= 0:
                    step = 0.0 if goal_cells.shape[0] == 1 else length
                    new_g = g_node + step + wait_per_s * (t_dep - t_a)
                    size = _relax(node, GOAL, new_g, t_dep + tau, 0.0, g, arrive, parent,
                                  heap, key, slot, size)  # fmt: skip
    state[0], state[1], state[2] = size, expanded, BUDGET


@numba.njit(**IEEE_KERNEL)
def trace(parent, start_state, goal_state):
    """State ids from start to goal along the parent links."""
    count = 1
    node = goal_state
    while node != start_state:
        node = parent[node]
        count += 1
    states = np.empty(count, dtype=np.int64)
    node = goal_state
    for i in range(count - 1, -1, -1):
        states[i] = node
        node = parent[node]
    return states
