"""Reusable working arrays of the time-aware search: one set per concurrent search on a map.

A SIPP search (:mod:`planner.timed.sipp`) needs, per state (a cell, or one of a cell's safe
intervals), its cost so far, arrival time, parent and place in the open heap, and per cell its
interval status. Made fresh for each search on a city grid, that is some 40 MB whose pages the
kernel zeroes again as the search first touches them (huge pages of 2 MB each): more than the
search itself on a short plan. A :class:`TimedScratchPool` keeps one set per map and lends it
to one search at a time; a set is clean between searches (``slot`` and ``status`` zero).
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

__all__ = ["SearchArrays", "TimedScratch", "TimedScratchPool", "doubled", "interval_room"]

_MIN_ROOM, _MAX_ROOM = 1 << 10, 1 << 16

_BYTES_PER_STATE = 8 + 8 + 4 + 4 + 8 + 4  # g, arrive, parent, heap, key, slot
_BYTES_PER_CELL = 4  # status


def doubled(array: np.ndarray, kept: int, make=np.empty) -> np.ndarray:
    """An array of twice the rows (made by ``make``), its first ``kept`` rows ``array``'s."""
    bigger = make((2 * len(array), *array.shape[1:]), dtype=array.dtype)
    bigger[:kept] = array[:kept]
    return bigger


def interval_room(cells: int) -> int:
    """Records of safe intervals (two intervals each) a search on ``cells`` cells starts with.

    One per 16 cells, within 1024 and 65536: a search that needs more grows its arrays.

    >>> interval_room(100), interval_room(1_000_000), interval_room(10**8)
    (1024, 62500, 65536)
    """
    return min(max(int(cells) // 16, _MIN_ROOM), _MAX_ROOM)


@dataclass(frozen=True, eq=False)
class SearchArrays:
    """The search's per-state arrays: cost so far, arrival, parent, heap, heap keys, heap slots.

    ``heap`` holds states and ``key`` their keys; ``slot`` is 0 for an unseen state, -1 for a
    closed one, else its heap position + 1.
    """

    g: np.ndarray
    arrive: np.ndarray
    parent: np.ndarray
    heap: np.ndarray
    key: np.ndarray
    slot: np.ndarray

    @classmethod
    def of_size(cls, states: int) -> SearchArrays:
        """Arrays for ``states`` states, all unseen (untouched pages cost nothing)."""
        return cls(
            np.empty(states),
            np.empty(states),
            np.empty(states, dtype=np.int32),
            np.empty(states, dtype=np.int32),
            np.empty(states),
            np.zeros(states, dtype=np.int32),
        )

    @property
    def states(self) -> int:
        """How many states the arrays hold."""
        return int(self.slot.size)

    def started(self, start: int, t0_s: float) -> SearchArrays:
        """These arrays (all unseen) with state ``start`` at ``t0_s`` alone in the heap."""
        self.g[start], self.arrive[start], self.parent[start] = 0.0, t0_s, start
        self.heap[0], self.key[0], self.slot[start] = start, 0.0, 1
        return self

    def grown(self, states: int) -> SearchArrays:
        """A copy with room for ``states`` states (unseen beyond the old ones), or itself."""
        if states <= self.states:
            return self
        arrays = []
        for old in self.arrays():
            new = np.zeros(states, dtype=old.dtype)
            new[: len(old)] = old
            arrays.append(new)
        return SearchArrays(*arrays)

    def arrays(self) -> tuple[np.ndarray, ...]:
        """In the order the kernel takes them."""
        return (self.g, self.arrive, self.parent, self.heap, self.key, self.slot)


@dataclass(frozen=True, eq=False)
class TimedScratch:
    """One search's :class:`SearchArrays` and the per-cell interval status.

    ``status`` is that of :class:`planner.timed.intervals.SafeIntervals`.
    """

    search: SearchArrays
    status: np.ndarray

    @classmethod
    def of_size(cls, cells: int, states: int) -> TimedScratch:
        """Arrays for ``states`` states on ``cells`` cells."""
        return cls(SearchArrays.of_size(states), np.zeros(cells, dtype=np.int32))

    @property
    def states(self) -> int:
        """How many states the arrays hold."""
        return self.search.states

    def started(self, start: int, t0_s: float, states: int) -> SearchArrays:
        """Search arrays with ``start`` at ``t0_s`` alone in the heap and room for ``states``.

        The set's own where they hold that many, else fresh ones of that size (untouched pages
        cost nothing: a copy of the set's arrays grown would write every page).
        """
        if states <= self.search.states:
            return self.search.started(start, t0_s)
        return SearchArrays.of_size(states).started(start, t0_s)

    def clean(self) -> None:
        """Zero what a search leaves behind (slots and statuses)."""
        self.search.slot.fill(0)
        self.status.fill(0)


class TimedScratchPool:
    """At most one idle :class:`TimedScratch` of one map, lent to one search at a time.

    Thread-safe: a second concurrent search gets fresh arrays, and only one set is kept.

    >>> pool = TimedScratchPool(cells=100)
    >>> with pool.lend() as scratch:
    ...     scratch.states, scratch.status.size
    (2148, 100)
    >>> with pool.lend() as again:
    ...     again is scratch, int(again.search.slot.max())
    (True, 0)
    """

    def __init__(self, cells: int) -> None:
        """Sets for ``cells`` padded cells and the interval states of :func:`interval_room`."""
        self.cells, self.states = int(cells), int(cells) + 2 * interval_room(cells)
        self._idle: TimedScratch | None = None
        self._lock = threading.Lock()

    @property
    def nbytes(self) -> int:
        """Most memory (bytes) the idle set can hold."""
        return self.states * _BYTES_PER_STATE + self.cells * _BYTES_PER_CELL

    @property
    def held_nbytes(self) -> int:
        """Memory (bytes) the idle set holds now."""
        with self._lock:
            return 0 if self._idle is None else self.nbytes

    @contextmanager
    def lend(self) -> Iterator[TimedScratch]:
        """A clean set for one search, cleaned and kept when the block ends (also on an error)."""
        with self._lock:
            scratch, self._idle = self._idle, None
        if scratch is None:
            scratch = TimedScratch.of_size(self.cells, self.states)
        try:
            yield scratch
        finally:
            scratch.clean()
            with self._lock:
                self._idle = scratch
