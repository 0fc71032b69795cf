"""Safe-interval path planning (SIPP, Phillips and Likhachev 2011) on the A* grid, as numba.

A state is a cell and one of its safe intervals (:mod:`planner.intervals`); a cell no mover
comes near has one state, so with no movers this is the A* of :mod:`planner.astar` (same
cost, heuristic, tie-break and heap: the same path). Moving from ``a`` to ``b`` takes
``step * resolution / speed`` seconds; where the UAV can hover it may wait at ``a`` inside
``a``'s interval and arrives as early as ``b``'s interval allows. Edges between two cells a
mover ever comes near are checked exactly (:func:`planner.movers.segment_margin`); if one
fails, later departures are tried in ``retry_step_s`` steps. The exact start and goal points
are joined to their cells (or, with a mover near, to the cells around them) by legs checked
the same way. The cost is the A* cost (potential-weighted length, in cells) times ``1 + U``
with ``U`` the velocity-aware repulsion of the movers (Ge and Cui 2002: the distance a
closing obstacle needs to be braked for, ``v_ro^2 / 2 a_max``, is taken off the gap), plus
``wait_weight`` per cell of flight time spent waiting. The labels keep the cheapest arrival
per state, the earliest among equals.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from planner.astar import _octile
from planner.config import TimeAwareConfig
from planner.intervals import mover_bit
from planner.movers import mover_at, segment_margin

__all__ = [
    "BUDGET",
    "EXHAUSTED",
    "FOUND",
    "FREE",
    "NEAR",
    "PARAMS",
    "expand",
    "pack_params",
    "trace",
]

_SQRT2 = math.sqrt(2.0)
_ROW_STEP = np.array([-1, 1, 0, 0, -1, -1, 1, 1], dtype=np.int64)
_COL_STEP = np.array([0, 0, -1, 1, -1, 1, -1, 1], dtype=np.int64)
_UNSEEN, _CLOSED = 0, -1
FREE, NEAR = 1, 2  # free cells; free cells a mover comes near (0: blocked)
_NEAR = NEAR
FOUND, EXHAUSTED, BUDGET = 0, 1, 2
_TIE = 1e-9
# params: speed, wait weight, can hover, repulsion gain, danger, deceleration, floor,
# retry step, retries, start x, start y, goal x, goal y, t0, latest arrival
_P_SPEED, _P_WAIT, _P_HOVER, _P_GAIN, _P_DANGER, _P_DECEL, _P_FLOOR = 0, 1, 2, 3, 4, 5, 6
_P_RETRY, _P_RETRIES, _P_SX, _P_SY, _P_GX, _P_GY, _P_T0, _P_LATEST = 7, 8, 9, 10, 11, 12, 13, 14
PARAMS = 15


@numba.njit(inline="always")
def _bounds(state, n_cells, t0, lower, upper):
    """The safe interval of a state: ``[t0, inf)`` for a cell no mover comes near."""
    if state < n_cells:
        return t0, np.inf
    return lower[state - n_cells], upper[state - n_cells]


@numba.njit(inline="always")
def _centre(cell, pc, min_x, min_y, res):
    return min_x + (cell % pc - 0.5) * res, min_y + (cell // pc - 0.5) * res


@numba.njit(nogil=True, cache=True)
def _clear(movers, which, ax, ay, bx, by, t_from, t_depart, tau):
    """Whether holding at ``a`` over [t_from, t_depart] then flying to ``b`` keeps separation.

    Only movers whose bit is in ``which`` are checked; the hold only if ``t_from >= 0``.
    """
    times, positions, offsets, velocities, required = movers
    for k in range(offsets.shape[0] - 1):
        if (which & mover_bit(k)) == 0:
            continue
        if t_from >= 0 and t_depart > t_from:
            hold, _ = segment_margin(
                times, positions, offsets, velocities, required, k,
                ax, ay, t_from, ax, ay, t_depart,
            )  # fmt: skip
            if hold < 0:
                return False
        fly, _ = segment_margin(
            times, positions, offsets, velocities, required, k,
            ax, ay, t_depart, bx, by, t_depart + tau,
        )  # fmt: skip
        if fly < 0:
            return False
    return True


@numba.njit(nogil=True, cache=True)
def _repulsion(movers, which, params, bx, by, ux, uy, t):
    """Velocity-aware repulsion at ``b`` at time ``t`` for velocity ``u`` (movers in ``which``)."""
    times, positions, offsets, velocities, required = movers
    gain, danger = params[_P_GAIN], params[_P_DANGER]
    total = 0.0
    for k in range(offsets.shape[0] - 1):
        if (which & mover_bit(k)) == 0:
            continue
        mx, my, wx, wy = mover_at(times, positions, offsets, velocities, k, t)
        dx, dy = mx - bx, my - by
        dist = math.hypot(dx, dy)
        gap = dist - required[k]
        if gap >= danger or dist == 0:
            continue
        closing = ((ux - wx) * dx + (uy - wy) * dy) / dist
        if closing <= 0:
            continue
        effective = max(gap - closing * closing / (2 * params[_P_DECEL]), params[_P_FLOOR])
        if effective < danger:
            total += gain * (1.0 / effective - 1.0 / danger)
    return total


@numba.njit(nogil=True, cache=True)
def _depart(movers, which, params, ax, ay, bx, by, t_hold, t_earliest, tau, latest):
    """The first safe departure at or after ``t_earliest`` (by retry steps), or -1.

    The hold from ``t_hold`` is checked too unless ``t_hold`` is negative.
    """
    t_depart = t_earliest
    latest = min(latest, params[_P_LATEST] - tau)
    for _ in range(int(params[_P_RETRIES]) + 1):
        if t_depart > latest:
            return -1.0
        if which == 0 or _clear(movers, which, ax, ay, bx, by, t_hold, t_depart, tau):
            return t_depart
        if params[_P_HOVER] == 0:
            return -1.0
        t_depart += params[_P_RETRY]
    return -1.0


@numba.njit(nogil=True, cache=True)
def _sift_up(heap, key, slot, i):
    """Move the state at heap position ``i`` up to its place (``heap`` states, ``key`` keys)."""
    node, node_key = heap[i], key[i]
    while i > 0:
        parent = (i - 1) >> 1
        if key[parent] <= node_key:
            break
        heap[i], key[i] = heap[parent], key[parent]
        slot[heap[i]] = i + 1
        i = parent
    heap[i], key[i] = node, node_key
    slot[node] = i + 1


@numba.njit(nogil=True, cache=True)
def _sift_down(heap, key, slot, i, size):
    """Move the state at heap position ``i`` down to its place in a heap of ``size``."""
    node, node_key = heap[i], key[i]
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and key[child + 1] < key[child]:
            child += 1
        if key[child] >= node_key:
            break
        heap[i], key[i] = heap[child], key[child]
        slot[heap[i]] = i + 1
        i = child
    heap[i], key[i] = node, node_key
    slot[node] = i + 1


@numba.njit(nogil=True, cache=True)
def _relax(node, succ, new_g, t_arr, h, g, arrive, parent, heap, key, slot, size):
    seen = slot[succ]
    if seen == _CLOSED or not (seen == _UNSEEN or new_g < g[succ]):
        return size
    g[succ], arrive[succ], parent[succ] = new_g, t_arr, node
    position = seen - 1
    if seen == _UNSEEN:
        position = size
        size += 1
    heap[position], key[position] = succ, new_g + h - _TIE * new_g
    _sift_up(heap, key, slot, position)
    return size


@numba.njit(nogil=True, cache=True)
def expand(
    free, cost, use_cost, pc, geometry, intervals, movers, ends, params, search, state, budget
):  # noqa: E501
    """Run up to ``budget`` expansions; ``state`` holds (heap size, expanded, status).

    ``free`` (uint8, padded, flat) is 0 where blocked, :data:`NEAR` where a mover has a bit in
    a mask or the cell stores intervals (only those cells' masks and intervals are read), else
    :data:`FREE`. ``geometry`` is (min_x, min_y, resolution); ``intervals`` (slot, offsets,
    lower, upper, cells, edge movers, near movers); ``ends`` (start cells, goal cells, goal
    cell); ``search`` the arrays (g, arrive, parent, heap, key, slot). A state is left one
    step's flight before its successor's arrival. States: padded cells, then ``N + q`` for
    stored interval ``q``, then start ``N + Q`` and goal ``N + Q + 1``.
    """
    min_x, min_y, res = geometry
    iv_slot, iv_off, iv_lo, iv_hi, iv_cell, edge_movers, near_movers = intervals
    every = ~np.uint64(0)
    none = np.uint64(0)
    start_cells, goal_cells, goal = ends
    g, arrive, parent, heap, key, slot = search
    n_cells = free.shape[0]
    start_state = n_cells + iv_lo.shape[0]
    goal_state = start_state + 1
    speed, t0 = params[_P_SPEED], params[_P_T0]
    wait_per_s = params[_P_WAIT] * speed / res
    all_movers = every if movers[2].shape[0] > 1 else none
    goal_row, goal_col = goal // pc, goal % pc
    gx, gy = params[_P_GX], params[_P_GY]
    latest_arrival = params[_P_LATEST]
    size, expanded = state[0], state[1]
    for _ in range(budget):
        if size == 0:
            state[0], state[1], state[2] = size, expanded, EXHAUSTED
            return
        node = heap[0]
        size -= 1
        if size > 0:
            heap[0], key[0] = heap[size], key[size]
            _sift_down(heap, key, slot, 0, size)
        slot[node] = _CLOSED
        expanded += 1
        if node == goal_state:
            state[0], state[1], state[2] = size, expanded, FOUND
            return
        t_a, g_node = arrive[node], g[node]
        if node == start_state:
            ax, ay, lo_i, hi_i, a = params[_P_SX], params[_P_SY], t0, np.inf, -1
        else:
            a = node if node < n_cells else iv_cell[node - n_cells]
            ax, ay = _centre(a, pc, min_x, min_y, res)
            lo_i, hi_i = _bounds(node, n_cells, t0, iv_lo, iv_hi)
        row, col = a // pc, a % pc
        count = start_cells.shape[0] if a < 0 else 8
        for k in range(count):
            if a < 0:
                b = start_cells[k]
                free_b = free[b]
                bx, by = _centre(b, pc, min_x, min_y, res)
                length = math.hypot(bx - ax, by - ay) / res
                step = 0.0 if count == 1 else length
                which, t_hold = all_movers, t0
            else:
                d_row, d_col = _ROW_STEP[k], _COL_STEP[k]
                b = a + d_row * pc + d_col
                free_b = free[b]
                if free_b == 0:
                    continue
                if k >= 4:
                    if free[a + d_col] == 0 or free[a + d_row * pc] == 0:
                        continue
                    length = _SQRT2
                else:
                    length = 1.0
                step = length
                if use_cost:
                    step *= 0.5 * (cost[a] + cost[b])
                bx, by = ax + d_col * res, ay + d_row * res
                which, t_hold = none, -1.0
                if free_b == _NEAR and free[a] == _NEAR:
                    which = edge_movers[a] & edge_movers[b]
            tau = length * res / speed
            if free_b != _NEAR and (a >= 0 or all_movers == none):  # no mover near b: A*'s step
                if slot[b] != _CLOSED and t_a + tau <= latest_arrival:
                    h = _octile(b // pc, b % pc, goal_row, goal_col)
                    size = _relax(node, b, g_node + step, t_a + tau, h, g, arrive, parent,
                                  heap, key, slot, size)  # fmt: skip
                continue
            h = _octile(b // pc, b % pc, goal_row, goal_col)
            first, last = b, b + 1
            if iv_slot[b] != 0:
                first = n_cells + iv_off[iv_slot[b] - 1]
                last = n_cells + iv_off[iv_slot[b]]
            for succ in range(first, last):
                lo_j, hi_j = _bounds(succ, n_cells, t0, iv_lo, iv_hi)
                if lo_j > hi_i + tau:
                    break
                if slot[succ] == _CLOSED:
                    continue
                t_dep = max(t_a, lo_j - tau)
                latest = min(hi_i, hi_j - tau)
                if params[_P_HOVER] == 0 and t_dep > t_a:
                    continue
                t_dep = _depart(movers, which, params, ax, ay, bx, by, t_hold, t_dep, tau, latest)
                if t_dep < 0:
                    continue
                cost_b = step
                if near_movers[b] != 0:
                    ux, uy = 0.0, 0.0
                    if tau > 0:  # a leg from a start point at its cell's centre is empty
                        ux, uy = (bx - ax) / tau, (by - ay) / tau
                    t_b = t_dep + tau
                    cost_b *= 1.0 + _repulsion(movers, near_movers[b], params, bx, by, ux, uy, t_b)
                new_g = g_node + cost_b + wait_per_s * (t_dep - t_a)
                size = _relax(node, succ, new_g, t_dep + tau, h, g, arrive, parent,
                              heap, key, slot, size)  # fmt: skip
        if a >= 0 and abs(row - goal_row) <= 1 and abs(col - goal_col) <= 1:
            for k in range(goal_cells.shape[0]):
                if goal_cells[k] != a:
                    continue
                length = math.hypot(gx - ax, gy - ay) / res
                tau = length * res / speed
                t_dep = _depart(movers, all_movers, params, ax, ay, gx, gy, -1.0, t_a, tau, hi_i)
                if t_dep >= 0:
                    step = 0.0 if goal_cells.shape[0] == 1 else length
                    new_g = g_node + step + wait_per_s * (t_dep - t_a)
                    size = _relax(node, goal_state, new_g, t_dep + tau, 0.0, g, arrive, parent,
                                  heap, key, slot, size)  # fmt: skip
    state[0], state[1], state[2] = size, expanded, BUDGET


@numba.njit(nogil=True, cache=True)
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


def pack_params(
    *,
    speed_mps: float,
    can_hover: bool,
    config: TimeAwareConfig,
    start: tuple[float, float],
    goal: tuple[float, float],
    t0_s: float,
) -> np.ndarray:
    """The kernel's scalar parameters in their fixed order."""
    params = np.empty(PARAMS)
    params[_P_SPEED], params[_P_WAIT], params[_P_HOVER] = speed_mps, config.wait_weight, can_hover
    params[_P_GAIN], params[_P_DANGER] = config.repulsion_gain, config.danger_distance_m
    params[_P_DECEL], params[_P_FLOOR] = config.max_deceleration_mps2, config.repulsion_floor_m
    params[_P_RETRY], params[_P_RETRIES] = config.retry_step_s, config.max_retries
    params[_P_SX], params[_P_SY], params[_P_GX], params[_P_GY] = (*start, *goal)
    params[_P_T0], params[_P_LATEST] = t0_s, t0_s + config.horizon_s
    return params
