"""Reusable working arrays of the A* kernel: one set per concurrent search on a grid size.

A search needs, per cell, its cost so far, its parent and its place in the open heap. Made
fresh for every call on a city grid that is a few tens of megabytes of pages touched (and
faulted in) again and again; a :class:`ScratchPool` keeps a few sets per grid size and hands
one to each search. A set is clean between searches: ``slot`` is zero everywhere, because
the search resets exactly the cells it touched (the cells it closed, listed in ``closed``,
and those still in the heap), whether it ended with a path, without one, or with an error.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numba
import numpy as np

from planner.core.jit import KERNEL

__all__ = ["ScratchPool", "SearchScratch"]

_IDLE_SETS = 1  # sets kept between searches; more concurrent searches get fresh ones
_BYTES_PER_CELL = 4 + 8 + 4 + 4 + 4 + 8  # slot, g, parent, closed, heap, key


@dataclass(frozen=True, eq=False)
class SearchScratch:
    """The kernel's arrays for grids of ``cells`` cells (padded); see the module docstring.

    ``heap`` holds cells and ``key`` their keys (:mod:`planner.search.heap`), ``slot`` is 0 for
    an unseen cell, -1 for a closed one, else the cell's heap position + 1. ``state`` is the
    kernel's (heap size, cells closed, status): what :meth:`reset` needs to undo.
    """

    slot: np.ndarray
    g: np.ndarray
    parent: np.ndarray
    closed: np.ndarray
    heap: np.ndarray
    key: np.ndarray
    state: np.ndarray

    @classmethod
    def of_size(cls, cells: int) -> SearchScratch:
        """Arrays for ``cells`` cells; untouched pages cost no memory until a search writes them."""
        return cls(
            np.zeros(cells, dtype=np.int32),
            np.empty(cells),
            np.empty(cells, dtype=np.int32),
            np.empty(cells, dtype=np.int32),
            np.empty(cells, dtype=np.int32),
            np.empty(cells),
            np.zeros(3, dtype=np.int64),
        )

    @property
    def arrays(self) -> tuple[np.ndarray, ...]:
        """``(g, parent, slot, closed, heap, key)``, as the kernel takes them."""
        return (self.g, self.parent, self.slot, self.closed, self.heap, self.key)

    @property
    def cells(self) -> int:
        """The grid size the arrays serve."""
        return int(self.slot.size)

    def reset(self) -> None:
        """Make the set clean again: unmark the cells the last search closed or left open."""
        _reset(self.slot, self.closed, self.heap, self.state)


@numba.njit(**KERNEL)
def _reset(slot, closed, heap, state):
    for i in range(state[1]):
        slot[closed[i]] = 0
    for i in range(state[0]):
        slot[heap[i]] = 0
    state[0] = state[1] = 0


class ScratchPool:
    """A few :class:`SearchScratch` sets of one grid size, lent to one search at a time.

    Thread-safe; holds at most ``idle`` sets between searches.

    >>> pool = ScratchPool(100)
    >>> with pool.lend() as scratch:
    ...     scratch.cells
    100
    >>> pool.nbytes > 0
    True
    """

    def __init__(self, cells: int, idle: int = _IDLE_SETS) -> None:
        self.cells = int(cells)
        self._idle_limit = int(idle)
        self._idle: list[SearchScratch] = []
        self._lock = threading.Lock()

    @property
    def nbytes(self) -> int:
        """Most memory (bytes) the idle sets can hold."""
        return self._idle_limit * self.cells * _BYTES_PER_CELL

    @property
    def held_nbytes(self) -> int:
        """Memory (bytes) the idle sets hold now."""
        with self._lock:
            return len(self._idle) * self.cells * _BYTES_PER_CELL

    @contextmanager
    def lend(self) -> Iterator[SearchScratch]:
        """A clean set for one search, reset when the block ends (also on an error)."""
        with self._lock:
            scratch = self._idle.pop() if self._idle else None
        if scratch is None:
            scratch = SearchScratch.of_size(self.cells)
        try:
            yield scratch
        finally:
            scratch.reset()
            with self._lock:
                if len(self._idle) < self._idle_limit:
                    self._idle.append(scratch)
