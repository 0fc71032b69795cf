"""Grid moves that keep a clearance: which of the 8 steps between cell centres stay clear.

A cell is a node when its centre keeps the required clearance; a step between two nodes is
a move when the straight segment between their centres keeps it. That is decided from the
clearance field (a lower bound ``d`` at each centre) without sampling: for any obstacle point
``o`` the squared distance along the segment ``A + s (B - A)`` of length ``L`` is
``(1 - s) |A - o|^2 + s |B - o|^2 - s (1 - s) L^2``, so every point of it keeps at least

    ``min over s in [0, 1] of (1 - s) d_A^2 + s d_B^2 - s (1 - s) L^2``

(squared) from every obstacle. No step is admitted that comes closer than the required
clearance, and every step between centres that keep ``sqrt(required^2 + L^2 / 4)`` is. Corner
cutting is no question here: a diagonal step is judged by its own segment, not by the cells
beside it. Free space that joins two points at the required clearance plus 0.82 of a cell
(1 m cells, 1.1 m required) joins them on this grid too: the cells a path through it crosses
have centres within half a cell diagonal of it, and each step between them keeps the required
clearance by the bound above.
"""

from __future__ import annotations

import numba
import numpy as np

from planner.core.jit import INLINE, KERNEL
from planner.search.astar import MOVE_STEPS

__all__ = ["centre_nodes", "centre_moves"]

_FINITE_M = 1e6  # stands for "no obstacle in reach" so that the bound stays finite


def centre_nodes(clearance_m: np.ndarray, required_m: float, inside: np.ndarray) -> np.ndarray:
    """Cells whose centre keeps ``required_m`` (and lies inside the bounds, ``inside``).

    >>> centre_nodes(np.array([[1.0, 1.2]]), 1.1, np.ones((1, 2), dtype=bool)).tolist()
    [[False, True]]
    """
    return (clearance_m >= required_m) & inside


@numba.njit(**INLINE)
def _segment_bound_squared(a2, b2, length2):
    """Smallest squared clearance the segment can have, given squared clearances at its ends."""
    s = min(max((length2 + a2 - b2) / (2.0 * length2), 0.0), 1.0)
    return (1.0 - s) * a2 + s * b2 - s * (1.0 - s) * length2


@numba.njit(**KERNEL)
def _move_bits(squared, nodes, offsets, length2, need, bits):
    """Set bit ``k`` of each node whose step ``k`` joins a node and keeps ``need`` (squared).

    All arrays are padded and flat (a blank border, so no bounds checks). Steps between
    centres that both keep ``need + L^2 / 4`` pass without the bound (most of the map).
    """
    for i in range(squared.size):
        if not nodes[i]:
            continue
        here = squared[i]
        mask = 0
        for k in range(8):
            j = i + offsets[k]
            if not nodes[j]:
                continue
            there = squared[j]
            easy = need + 0.25 * length2[k]
            if (here >= easy and there >= easy) or _segment_bound_squared(
                here, there, length2[k]
            ) >= need:
                mask |= 1 << k
        bits[i] = mask


def centre_moves(
    clearance_m: np.ndarray, resolution_m: float, required_m: float, nodes: np.ndarray
) -> np.ndarray:
    """The allowed moves of each node: bit ``k`` for step ``k`` of ``astar.MOVE_STEPS``.

    Returns the bits padded with one blank cell all round and flattened, the layout of
    :class:`planner.search.astar.SearchGrid`. ``nodes`` are the cells a path may visit (see
    :func:`centre_nodes`); a move joins two nodes whose segment keeps ``required_m`` by the
    bound above.

    >>> field = np.array([[1.2, 1.2], [9.0, 9.0]])  # a wall 1.2 m below the lower row
    >>> nodes = centre_nodes(field, 1.1, np.ones((2, 2), dtype=bool))
    >>> bits = centre_moves(field, 1.0, 1.1, nodes).reshape(4, 4)[1:3, 1:3]
    >>> [[[k for k in range(8) if b >> k & 1] for b in row] for row in bits.tolist()]
    [[[1, 7], [1, 6]], [[0, 3, 5], [0, 2, 4]]]

    Along the lower row the bound is ``1.2^2 - 0.25 < 1.1^2``: that step is refused (a wall
    parallel to it keeps 1.2 m, an obstacle corner between the centres might not); every
    step up, down, diagonal or along the upper row is allowed.
    """
    rows, cols = nodes.shape
    squared = np.zeros((rows + 2, cols + 2))
    squared[1:-1, 1:-1] = np.minimum(clearance_m, _FINITE_M)
    squared *= squared
    padded = np.zeros((rows + 2, cols + 2), dtype=np.bool_)
    padded[1:-1, 1:-1] = nodes
    offsets = MOVE_STEPS[:, 0] * (cols + 2) + MOVE_STEPS[:, 1]
    length2 = (MOVE_STEPS**2).sum(axis=1) * float(resolution_m) ** 2
    bits = np.zeros(padded.size, dtype=np.uint8)
    _move_bits(squared.ravel(), padded.ravel(), offsets, length2, float(required_m) ** 2, bits)
    return bits
