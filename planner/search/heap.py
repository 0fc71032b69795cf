"""The A* open list: an indexed 4-ary min-heap of cells, kept in three flat arrays.

``heap[i]`` is the cell at heap position ``i`` and ``key[i]`` its key; ``slot[cell]`` is the
cell's position + 1 while it is in the heap (0 for an unseen cell, -1 for a closed one, which
the search writes). Each cell is in the heap at most once: a better key moves it up in place
(decrease-key). Of equal keys the one already higher stays higher, and of a node's equal
children the first is taken, so the order of the pops, ties included, depends only on the
sequence of pushes and pops. The routines are inlined into the search kernels
(:data:`planner.core.jit.INLINE`), which run without reference counting
(:data:`planner.core.jit.HOT_KERNEL`).

>>> import numpy as np
>>> heap, key, slot = np.zeros(4, np.int32), np.zeros(4), np.zeros(10, np.int32)
>>> for size, (cell, value) in enumerate([(7, 3.0), (2, 1.0), (5, 2.0)]):
...     sift_up(heap, key, slot, size, cell, value)
>>> pop(heap, key, slot, 3), pop(heap, key, slot, 2), pop(heap, key, slot, 1)
(2, 5, 7)
"""

from __future__ import annotations

import numba

from planner.core.jit import INLINE

__all__ = ["pop", "sift_down", "sift_up"]


@numba.njit(**INLINE)
def sift_up(heap, key, slot, i, node, node_key):
    """Place ``node`` (key ``node_key``) at heap position ``i`` or above it."""
    while i > 0:
        parent = (i - 1) >> 2
        parent_key = key[parent]
        if parent_key <= node_key:
            break
        moved = heap[parent]
        heap[i], key[i] = moved, parent_key
        slot[moved] = i + 1
        i = parent
    heap[i], key[i] = node, node_key
    slot[node] = i + 1


@numba.njit(**INLINE)
def sift_down(heap, key, slot, size, node, node_key):
    """Place ``node`` (key ``node_key``) at the root or below it, in a heap of ``size``."""
    i = 0
    while True:
        first = 4 * i + 1
        if first + 3 < size:  # four children: compared unrolled, the first of equals kept
            child, child_key = first, key[first]
            for other in (first + 1, first + 2, first + 3):
                if key[other] < child_key:
                    child, child_key = other, key[other]
        elif first < size:
            child, child_key = first, key[first]
            for other in range(first + 1, size):
                if key[other] < child_key:
                    child, child_key = other, key[other]
        else:
            break
        if child_key >= node_key:
            break
        moved = heap[child]
        heap[i], key[i] = moved, child_key
        slot[moved] = i + 1
        i = child
    heap[i], key[i] = node, node_key
    slot[node] = i + 1


@numba.njit(**INLINE)
def pop(heap, key, slot, size):
    """Remove the root of a heap of ``size`` cells and return it (its ``slot`` is left stale)."""
    node = heap[0]
    size -= 1
    if size > 0:
        sift_down(heap, key, slot, size, heap[size], key[size])
    return node
