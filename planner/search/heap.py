"""The open list of every search: an indexed 4-ary min-heap kept in three flat arrays.

A* (:mod:`planner.search.astar_kernel`) keeps its cells in it and SIPP
(:mod:`planner.timed.sipp`) its states; both call it a node here. ``heap[i]`` is the node at
heap position ``i`` and ``key[i]`` its key; ``slot[node]`` is the node's position + 1 while it
is in the heap (0 for an unseen node, -1 for a closed one, which the search writes). Each node
is in the heap at most once: a better key moves it up in place (decrease-key). Of equal keys
the one already higher stays higher, and of a node's equal children the first is taken, so the
order of the pops, ties included, depends only on the sequence of pushes and pops. The routines
are inlined into the search kernels (:data:`planner.core.jit.INLINE`), which run without
reference counting (:data:`planner.core.jit.HOT_KERNEL`).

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
def _put(heap, key, slot, i, node, node_key):
    """Write ``node`` (key ``node_key``) at heap position ``i``."""
    heap[i], key[i] = node, node_key
    slot[node] = i + 1


@numba.njit(**INLINE)
def sift_up(heap, key, slot, i, node, node_key):
    """Place ``node`` (key ``node_key``) at heap position ``i`` or above it."""
    while i > 0:
        parent = (i - 1) >> 2
        parent_key = key[parent]
        if parent_key <= node_key:
            break
        _put(heap, key, slot, i, heap[parent], parent_key)
        i = parent
    _put(heap, key, slot, i, node, node_key)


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
        _put(heap, key, slot, i, heap[child], child_key)
        i = child
    _put(heap, key, slot, i, node, node_key)


@numba.njit(**INLINE)
def pop(heap, key, slot, size):
    """Remove the root of a heap of ``size`` nodes and return it (its ``slot`` is left stale)."""
    node = heap[0]
    size -= 1
    if size > 0:
        sift_down(heap, key, slot, size, heap[size], key[size])
    return node
