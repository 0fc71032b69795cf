"""The fine sub-maps of a city, built on first use and kept by bytes, least recently used out."""

from __future__ import annotations

import threading
from collections import Counter, OrderedDict
from collections.abc import Callable, Hashable, Iterator
from contextlib import contextmanager

from planner.core.deadline import Deadline
from planner.core.errors import MapTooLargeError
from planner.core.types import Bounds
from planner.problem.maps import PlanningMap

__all__ = ["SubmapCache"]

# What a sub-map can hold per cell at most (its fields, derived grids and search arrays, as
# PlanningMap.max_nbytes counts them: about 100 B at 1 m), with some room.
_MOST_BYTES_PER_CELL = 110
_WAIT_SLICE_S = 0.05  # how often a thread waiting for a build or for room checks its deadline


class SubmapCache:
    """Sub-maps by key (a city's and the bounds), within ``budget_bytes``.

    One cache may serve many cities: every plan on them shares its budget.

    A map counts in the budget while it is kept, and also while a plan holds it
    (:meth:`lease`), kept or not: a leased map counts at its most
    (:attr:`PlanningMap.max_nbytes`, as it may still derive grids), an idle one at what it holds
    now (:attr:`PlanningMap.held_nbytes`), a map being built at the bytes its caller expects.
    Idle maps leave, least recently used first, to make room; a build that finds no room
    beside the leased maps and the other builds waits for a lease to end (within its deadline),
    so a build never takes the cache past its budget. A key is built by one thread at a time:
    another that misses it meanwhile waits for that build.
    """

    def __init__(self, budget_bytes: int) -> None:
        self.budget_bytes = int(budget_bytes)
        self._maps: OrderedDict[Hashable, PlanningMap] = OrderedDict()
        self._leased: dict[Hashable, PlanningMap] = {}
        self._leases: Counter[Hashable] = Counter()
        self._building: dict[Hashable, int] = {}
        self._changed = threading.Condition(threading.Lock())
        self.builds = 0

    @property
    def nbytes(self) -> int:
        """Memory the kept and leased sub-maps hold now."""
        with self._changed:
            held = {id(m): m for m in (*self._maps.values(), *self._leased.values())}
            return sum(city.held_nbytes for city in held.values())

    @property
    def counted_bytes(self) -> int:
        """What the budget counts now: idle maps as held, leased at their most, builds expected."""
        with self._changed:
            return self._counted()

    def __len__(self) -> int:
        with self._changed:
            return len(self._maps)

    @staticmethod
    def most_bytes(bounds: Bounds, resolution_m: float) -> int:
        """The most a sub-map of ``bounds`` can hold (before it is built)."""
        cells = (bounds.width_m / resolution_m + 1) * (bounds.height_m / resolution_m + 1)
        return int(cells * _MOST_BYTES_PER_CELL)

    def holds(self, bounds: Bounds, resolution_m: float) -> bool:
        """Whether a sub-map of ``bounds`` could fit the budget at all (before it is built)."""
        return self.most_bytes(bounds, resolution_m) <= self.budget_bytes

    @contextmanager
    def lease(
        self,
        key: Hashable,
        build: Callable[[], PlanningMap],
        expected_bytes: int = 0,
        deadline: Deadline | None = None,
    ) -> Iterator[PlanningMap]:
        """The sub-map of ``key`` (as :meth:`get`), counted in the budget until the block ends.

        A thread must not ask for another map while it holds a lease (it could wait for room
        its own lease keeps).
        """
        city = self.get(key, build, expected_bytes, deadline, leased=True)
        try:
            yield city
        finally:
            self._give_back(key)

    def get(
        self,
        key: Hashable,
        build: Callable[[], PlanningMap],
        expected_bytes: int = 0,
        deadline: Deadline | None = None,
        *,
        leased: bool = False,
    ) -> PlanningMap:
        """The sub-map of ``key``, built by ``build`` when it is not kept.

        While it is built, ``expected_bytes`` count against the budget (idle maps leave for
        them, and the build waits for room); a thread that misses a key another is building
        waits for that build. Both waits end at ``deadline`` (checked every ``_WAIT_SLICE_S``).
        Unless ``leased`` (:meth:`lease`), the map is counted only while it is kept.
        """
        deadline = deadline or Deadline.never()
        with self._changed:
            while True:
                kept = self._maps.get(key)
                if kept is not None:
                    self._maps.move_to_end(key)
                    self._take(key, kept, leased)
                    return kept
                if key not in self._building and self._room_for(expected_bytes):
                    self._building[key] = int(expected_bytes)
                    break
                self._changed.wait(_WAIT_SLICE_S)  # a build or a lease ends: look again
                deadline.check("window build" if key in self._building else "window room")
        return self._build(key, build, leased)

    def _room_for(self, expected_bytes: int) -> bool:
        """Whether a build of ``expected_bytes`` fits once idle maps leave (they leave then).

        With nothing leased or building beside it, a build always begins: it is the only
        work that could need the room (:meth:`_build` refuses a map past the budget).
        """
        self._evict(extra=expected_bytes)
        alone = not self._building and not self._leases
        return alone or self._counted() + expected_bytes <= self.budget_bytes

    def _build(self, key: Hashable, build: Callable[[], PlanningMap], leased: bool) -> PlanningMap:
        try:
            built = build()
            if built.max_nbytes > self.budget_bytes:
                raise MapTooLargeError(built.grid.rows * built.grid.cols, self._cells_held(built))
        except BaseException:
            with self._changed:
                self._building.pop(key)
                self._changed.notify_all()
            raise
        with self._changed:
            self._building.pop(key)
            self._maps[key] = built
            self.builds += 1
            self._take(key, built, leased)
            self._evict(extra=0, keep=key)
            self._changed.notify_all()
        return built

    def _take(self, key: Hashable, city: PlanningMap, leased: bool) -> None:
        if leased:
            self._leased[key] = city
            self._leases[key] += 1

    def _give_back(self, key: Hashable) -> None:
        with self._changed:
            self._leases[key] -= 1
            if self._leases[key] <= 0:
                del self._leases[key]
                del self._leased[key]
            self._evict(extra=0)  # the map may have grown while it was leased
            self._changed.notify_all()

    def _cells_held(self, city: PlanningMap) -> int:
        """How many cells of ``city``'s kind the budget holds."""
        per_cell = city.max_nbytes / max(city.grid.rows * city.grid.cols, 1)
        return int(self.budget_bytes / per_cell)

    def _counted(self) -> int:
        leased = sum(self._leased[key].max_nbytes for key in self._leases)
        idle = sum(city.held_nbytes for key, city in self._maps.items() if key not in self._leases)
        return leased + idle + sum(self._building.values())

    def _evict(self, extra: int, keep: Hashable | None = None) -> None:
        """Idle maps leave (never ``keep``) until the counted bytes and ``extra`` fit."""
        held = self._counted() + extra
        for key in list(self._maps):
            if held <= self.budget_bytes:
                break
            if key != keep and key not in self._leases:
                held -= self._maps.pop(key).held_nbytes
