"""Grid A* over (cell, layer): moves within a layer on its grid, changes of layer in place.

A layer is a :class:`~planner.search.astar.SearchGrid` (every layer on the same padded grid):
within a layer the search takes that grid's steps at its cost (as
:func:`~planner.search.astar.astar_search`); between neighbouring layers ``i`` and ``i + 1``
it may change in place at a cell that ``switch[i]`` marks, at the cost ``change_up[i]``
(``i`` to ``i + 1``) or ``change_down[i]`` (back), in cell units. It starts at any layer
whose start cell is given, with that layer's ``start_cost``, and ends at any layer's goal cell
with that layer's ``goal_cost`` (``inf``: not there). The heuristic is the octile distance to
the nearest goal cell (the cost factors are at least 1, the changes not negative), so the
path found is the cheapest. The kernel runs in bounded chunks so that a deadline stops it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numba
import numpy as np

from planner.core.deadline import Deadline
from planner.core.errors import GoalUnreachableError
from planner.core.jit import KERNEL
from planner.search.astar import MOVE_STEPS, SearchGrid
from planner.search.astar_kernel import BUDGET, EXHAUSTED, FOUND
from planner.search.heap import pop, sift_up

__all__ = ["LayerEnds", "LayeredPath", "layered_search"]

_CHUNK_EXPANSIONS = 200_000
_UNSEEN, _CLOSED = 0, -1
_TIE = 1e-9


@dataclass(frozen=True)
class LayerEnds:
    """Where a layered search starts and ends, per layer (cells unpadded, costs in cells).

    ``starts[i]`` / ``goals[i]`` is layer ``i``'s start / goal cell, or None where the search
    may not start / end there; ``start_costs[i]`` and ``goal_costs[i]`` are what starting and
    ending there cost.
    """

    starts: Sequence[tuple[int, int] | None]
    goals: Sequence[tuple[int, int] | None]
    start_costs: Sequence[float]
    goal_costs: Sequence[float]


@dataclass(frozen=True)
class LayeredPath:
    """A layered result: cells (N x 2 ``(row, col)``), their layers (N), its cost, work done.

    A change of layer is two entries of one cell.
    """

    cells: np.ndarray
    layers: np.ndarray
    cost: float
    expanded_nodes: int


def layered_search(
    grids: Sequence[SearchGrid],
    switch: np.ndarray,
    changes: tuple[np.ndarray, np.ndarray],
    ends: LayerEnds,
    deadline: Deadline | None = None,
) -> LayeredPath:
    """The cheapest path over the layers (module docstring); raises where none joins the ends.

    ``switch`` is ``(len(grids) - 1) x rows x cols`` booleans (unpadded); ``changes`` the
    costs ``(change_up, change_down)`` per pair of neighbouring layers.

    >>> free = np.ones((3, 5), dtype=bool)
    >>> low = free.copy(); low[:, 2] = False  # a wall that only the upper layer clears
    >>> grids = [SearchGrid.of(low), SearchGrid.of(free)]
    >>> switch = np.ones((1, 3, 5), dtype=bool)
    >>> ends = LayerEnds([(1, 0), None], [(1, 4), None], [0.0, 0.0], [0.0, math.inf])
    >>> path = layered_search(grids, switch, (np.array([0.5]), np.array([0.5])), ends)
    >>> path.cells[:, 1].tolist(), path.layers.tolist(), round(path.cost, 6)
    ([0, 1, 1, 2, 3, 4, 4], [0, 0, 1, 1, 1, 1, 0], 5.0)
    """
    deadline = deadline or Deadline.never()
    first = grids[0]
    rows, cols = first.rows, first.cols
    size = first.free.size
    layers = len(grids)
    moves = np.stack([grid.moves for grid in grids])
    use_cost = any(grid.use_cost for grid in grids)
    ones = np.ones(size if use_cost else 1, dtype=np.float32)
    cost = np.stack([grid.cost if grid.use_cost else ones for grid in grids])
    padded_switch = np.zeros((max(layers - 1, 1), rows + 2, cols + 2), dtype=np.bool_)
    padded_switch[: layers - 1, 1:-1, 1:-1] = switch
    flat_switch = padded_switch.reshape(len(padded_switch), -1)
    goals = np.array([_flat(cell, cols) for cell in ends.goals], dtype=np.int64)
    goal_costs = np.asarray(ends.goal_costs, dtype=np.float64)
    goal_rc = np.array([[g // (cols + 2), g % (cols + 2)] for g in goals if g >= 0], np.int64)
    nodes = layers * size + 1
    g = np.zeros(nodes)
    parent = np.full(nodes, -1, dtype=np.int32)  # with the rest, 28 bytes a node
    slot = np.zeros(nodes, dtype=np.int32)
    heap = np.zeros(nodes, dtype=np.int32)
    key = np.zeros(nodes)
    state = np.array([0, 0, BUDGET], dtype=np.int64)
    for layer, cell in enumerate(ends.starts):
        if cell is not None and math.isfinite(ends.start_costs[layer]):
            state[0] = _seed(layer * size + _flat(cell, cols), ends.start_costs[layer],
                             goal_rc, cols + 2, (g, parent, slot, heap, key), state[0])  # fmt: skip
    arrays = (g, parent, slot, heap, key)
    steps = (moves, cost, use_cost, flat_switch, changes[0], changes[1])
    while state[2] == BUDGET:
        deadline.check("layered A* search")
        _expand(steps, goals, goal_costs, goal_rc, cols + 2, arrays, state, _CHUNK_EXPANSIONS)
    if state[2] == EXHAUSTED:
        raise GoalUnreachableError("no path over the levels joins the start and the goal")
    trail = _trace(parent, nodes - 1)
    layer_of, cell_of = trail // size, trail % size
    cells = np.column_stack([cell_of // (cols + 2) - 1, cell_of % (cols + 2) - 1])
    return LayeredPath(cells, layer_of, float(g[nodes - 1]), int(state[1]))


def _flat(cell: tuple[int, int] | None, cols: int) -> int:
    """The padded flat index of an unpadded cell (-1 for None)."""
    return -1 if cell is None else (int(cell[0]) + 1) * (cols + 2) + int(cell[1]) + 1


@numba.njit(**KERNEL)
def _seed(node, cost, goal_rc, cols, arrays, size):
    """Put a start node in the heap at ``cost``; the heap's new size."""
    g, parent, slot, heap, key = arrays
    if slot[node] != _UNSEEN and g[node] <= cost:
        return size
    g[node], parent[node] = cost, node
    position = size if slot[node] == _UNSEEN else slot[node] - 1
    sift_up(heap, key, slot, position, node, cost + _nearest(node, goal_rc, cols))
    return size + 1 if position == size else size


@numba.njit(**KERNEL)
def _nearest(cell, goal_rc, cols):
    """The octile distance from a padded cell to the nearest goal cell."""
    row, col = cell // cols, cell % cols
    best = math.inf
    for i in range(goal_rc.shape[0]):
        dr, dc = abs(row - goal_rc[i, 0]), abs(col - goal_rc[i, 1])
        best = min(best, max(dr, dc) + (math.sqrt(2.0) - 1.0) * min(dr, dc))
    return best if goal_rc.shape[0] else 0.0


@numba.njit(**KERNEL)
def _relax(node, nb, new_g, heuristic, arrays, size):
    """Reach ``nb`` from ``node`` at ``new_g``; the heap's new size."""
    g, parent, slot, heap, key = arrays
    seen = slot[nb]
    if seen == _CLOSED or (seen != _UNSEEN and new_g >= g[nb]):
        return size
    g[nb], parent[nb] = new_g, node
    position = size if seen == _UNSEEN else seen - 1
    sift_up(heap, key, slot, position, nb, new_g + heuristic - _TIE * new_g)
    return size + 1 if seen == _UNSEEN else size


@numba.njit(**KERNEL)
def _expand(steps, goals, goal_costs, goal_rc, cols, arrays, state, budget):
    """Run up to ``budget`` expansions; ``state`` holds (heap size, expanded, status)."""
    moves, cost, use_cost, switch, change_up, change_down = steps
    g, parent, slot, heap, key = arrays
    layers, size = moves.shape
    final = layers * size
    offsets = MOVE_STEPS[:, 0] * cols + MOVE_STEPS[:, 1]
    heap_size, expanded = state[0], state[1]
    for _ in range(budget):
        if heap_size == 0:
            state[0], state[1], state[2] = heap_size, expanded, EXHAUSTED
            return
        node = pop(heap, key, slot, heap_size)
        heap_size -= 1
        slot[node] = _CLOSED
        expanded += 1
        if node == final:
            state[0], state[1], state[2] = heap_size, expanded, FOUND
            return
        layer, cell = node // size, node % size
        g_node, allowed = g[node], moves[layer, cell]
        for k in range(8):
            if not allowed & (1 << k):
                continue
            nb = cell + offsets[k]
            step = 1.0 if k < 4 else math.sqrt(2.0)
            if use_cost:
                step *= 0.5 * (cost[layer, cell] + cost[layer, nb])
            h = _nearest(nb, goal_rc, cols)
            heap_size = _relax(node, layer * size + nb, g_node + step, h, arrays, heap_size)
        h = _nearest(cell, goal_rc, cols)
        if layer + 1 < layers and switch[layer, cell]:
            up = g_node + change_up[layer]
            heap_size = _relax(node, node + size, up, h, arrays, heap_size)
        if layer > 0 and switch[layer - 1, cell]:
            down = g_node + change_down[layer - 1]
            heap_size = _relax(node, node - size, down, h, arrays, heap_size)
        if cell == goals[layer] and math.isfinite(goal_costs[layer]):
            heap_size = _relax(node, final, g_node + goal_costs[layer], 0.0, arrays, heap_size)
    state[0], state[1], state[2] = heap_size, expanded, BUDGET


@numba.njit(**KERNEL)
def _trace(parent, end):
    """The nodes from a start to the node before ``end`` along the parent links."""
    count = 0
    node = parent[end]
    while True:
        count += 1
        if parent[node] == node:
            break
        node = parent[node]
    trail = np.empty(count, dtype=np.int64)
    node = parent[end]
    for i in range(count - 1, -1, -1):
        trail[i] = node
        node = parent[node]
    return trail
