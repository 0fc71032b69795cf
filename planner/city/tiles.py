"""The fine sub-maps of a city, built on first use and kept by bytes, least recently used out."""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable

from planner.core.deadline import Deadline
from planner.core.errors import MapTooLargeError
from planner.core.types import Bounds
from planner.problem.maps import PlanningMap

__all__ = ["SubmapCache"]

# What a sub-map can hold per cell at most (its fields, derived grids and search arrays, as
# PlanningMap.max_nbytes counts them: about 100 B at 1 m), with some room.
_MOST_BYTES_PER_CELL = 110
_WAIT_SLICE_S = 0.05  # how often a thread waiting for another's build checks its deadline


class SubmapCache:
    """Sub-maps by key (a city's and the bounds), within ``budget_bytes``.

    One cache may serve many cities: every plan on them shares its budget.

    A map's bytes (:attr:`PlanningMap.held_nbytes`) are read again at each use (its derived
    grids grow as plans use them), and the least recently used maps leave until the rest, and
    the maps being built (each counted at the bytes its caller expects), fit. A key is built
    by one thread at a time: another that misses it meanwhile waits for that build.
    """

    def __init__(self, budget_bytes: int) -> None:
        self.budget_bytes = int(budget_bytes)
        self._maps: OrderedDict[Hashable, PlanningMap] = OrderedDict()
        self._building: dict[Hashable, tuple[threading.Event, int]] = {}
        self._lock = threading.Lock()
        self.builds = 0

    @property
    def nbytes(self) -> int:
        """Memory the kept sub-maps hold now."""
        with self._lock:
            return sum(city.held_nbytes for city in self._maps.values())

    def __len__(self) -> int:
        with self._lock:
            return len(self._maps)

    @staticmethod
    def most_bytes(bounds: Bounds, resolution_m: float) -> int:
        """The most a sub-map of ``bounds`` can hold (before it is built)."""
        cells = (bounds.width_m / resolution_m + 1) * (bounds.height_m / resolution_m + 1)
        return int(cells * _MOST_BYTES_PER_CELL)

    def holds(self, bounds: Bounds, resolution_m: float) -> bool:
        """Whether a sub-map of ``bounds`` could fit the budget at all (before it is built)."""
        return self.most_bytes(bounds, resolution_m) <= self.budget_bytes

    def get(
        self,
        key: Hashable,
        build: Callable[[], PlanningMap],
        expected_bytes: int = 0,
        deadline: Deadline | None = None,
    ) -> PlanningMap:
        """The sub-map of ``key``, built by ``build`` when it is not kept.

        While it is built, ``expected_bytes`` count against the budget (kept maps leave for
        them); a thread that misses a key another is building waits for that build, until
        its own ``deadline`` (checked every ``_WAIT_SLICE_S``).
        """
        while True:
            with self._lock:
                kept = self._maps.get(key)
                if kept is not None:
                    self._maps.move_to_end(key)
                    return kept
                other = self._building.get(key)
                if other is None:
                    self._building[key] = (threading.Event(), int(expected_bytes))
                    break
            while not other[0].wait(_WAIT_SLICE_S):  # built, or failed: then look again
                if deadline is not None:
                    deadline.check("window build")
        self._evict(keep=None)
        try:
            return self._build(key, build)
        finally:
            with self._lock:
                done, _ = self._building.pop(key)
            done.set()

    def _build(self, key: Hashable, build: Callable[[], PlanningMap]) -> PlanningMap:
        built = build()
        if built.max_nbytes > self.budget_bytes:
            raise MapTooLargeError(built.grid.rows * built.grid.cols, self._cells_held(built))
        with self._lock:
            self._maps[key] = built
            self.builds += 1
        self._evict(keep=key)
        return built

    def _cells_held(self, city: PlanningMap) -> int:
        """How many cells of ``city``'s kind the budget holds."""
        per_cell = city.max_nbytes / max(city.grid.rows * city.grid.cols, 1)
        return int(self.budget_bytes / per_cell)

    def trim(self) -> None:
        """Evict, least recently used first, until what the maps hold now fits the budget.

        A map grows as plans derive grids on it after it was handed out: a plan calls this
        when it is done with its maps.
        """
        self._evict(keep=None)

    def _evict(self, keep: Hashable | None) -> None:
        with self._lock:
            held = sum(city.held_nbytes for city in self._maps.values())
            held += sum(expected for _, expected in self._building.values())
            for key in list(self._maps):
                if held <= self.budget_bytes:
                    break
                if key != keep:
                    held -= self._maps.pop(key).held_nbytes
