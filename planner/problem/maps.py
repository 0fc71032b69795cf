"""The reusable planning map: world, grid and clearance field, and the fields derived from them.

:func:`planner.problem.map_build.build_map` builds one.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import ndimage

from planner.geometry.fields import PotentialCost, step_cost_multiplier
from planner.geometry.grid import Grid
from planner.geometry.sampling import BLOCK_CELLS, block_minimum
from planner.geometry.world import World
from planner.problem.submaps import MAX_SUB_MAPS, SubMapCache
from planner.search.astar import SearchGrid
from planner.search.corridor import BlockGrid
from planner.search.moves import centre_moves, centre_nodes
from planner.search.scratch import ScratchPool
from planner.search.timed_scratch import TimedScratchPool

__all__ = ["PlanningMap"]

_MAX_CACHED_FIELDS = 8
_DERIVED_BYTES_PER_CELL = 24  # about two sets of (free mask, cost factors, padded A* grid)
_DERIVED_SLACK_BYTES = 64 * 1024  # so that one padded grid of a tiny map always fits
_NO_WEIGHTS = np.zeros((1, 1), dtype=np.float32)


@dataclass(frozen=True, eq=False)
class PlanningMap:
    """A map ready for planning; share it between plans (and threads) freely.

    ``clearance_m`` is a lower bound on the distance from each cell centre to an obstacle;
    ``clearance_blocks`` its smallest value over blocks of cells (for line-of-sight checks,
    :func:`planner.geometry.sampling.segment_keeps`).
    ``keeps_search_arrays`` keeps a set of A* working arrays between searches (a map that is
    one of many, such as a city's window, frees them instead). Derived fields (the free mask
    for a clearance, the A* cost for a potential) are computed on first use and kept, a few
    at a time and within :attr:`derived_budget_bytes` (the oldest go first), so that
    :attr:`max_nbytes` bounds what the map can ever hold. A map with heights, or with zones
    that hold only at times, also keeps the maps of some of its obstacles (a level's, the zones
    of a time: :meth:`sub_map`, a few of them); ``scratch_of`` is the map whose search working
    arrays such a map shares (same grid). ``soft_weights`` holds each cell's soft-zone weight
    (:mod:`planner.geometry.soft_zones`; None on a map without soft zones): every A* step cost
    factor is raised by it, so the searches minimise the weighted length.
    """

    world: World
    grid: Grid
    clearance_m: np.ndarray
    build_ms: float
    keeps_search_arrays: bool = True
    scratch_of: PlanningMap | None = field(default=None, repr=False)
    soft_weights: np.ndarray | None = field(default=None, repr=False)
    _derived: dict[tuple[object, ...], Any] = field(default_factory=dict, repr=False)
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)
    _sub_maps: SubMapCache = field(default_factory=SubMapCache, repr=False)
    _scratch: ScratchPool = field(init=False, repr=False)
    _timed_scratch: TimedScratchPool = field(init=False, repr=False)
    clearance_blocks: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        owner = self.scratch_of
        if owner is not None and owner.grid.shape == self.grid.shape:
            scratch, timed = owner._scratch, owner._timed_scratch
        else:
            object.__setattr__(self, "scratch_of", None)
            cells = SearchGrid.padded_cells(self.clearance_m.shape)
            scratch = ScratchPool(cells, idle=int(self.keeps_search_arrays))
            timed = TimedScratchPool(cells)
        object.__setattr__(self, "_scratch", scratch)
        object.__setattr__(self, "_timed_scratch", timed)
        blocks = block_minimum(self.clearance_m, BLOCK_CELLS)
        object.__setattr__(self, "clearance_blocks", blocks)

    def sub_map(self, key: bytes, make: Callable[[], PlanningMap]) -> PlanningMap:
        """The map of some of its obstacles (:mod:`planner.problem.subsets`) under ``key``."""
        return self._sub_maps.get_or_make(key, make)

    @property
    def clearance_arrays(self) -> tuple[np.ndarray, np.ndarray, float, float, float]:
        """The clearance field and its block minima, then the grid's frame, as kernels take them."""
        return (self.clearance_m, self.clearance_blocks, *self.grid.frame)

    @property
    def has_soft_zones(self) -> bool:
        """Whether any cell costs more than its length: a soft zone of weight above 0."""
        return self.soft_weights is not None and bool(self.soft_weights.any())

    @property
    def soft_arrays(self) -> tuple[np.ndarray, float, float, float]:
        """The weight grid (a single 0 without soft zones) and the grid's frame, for kernels."""
        weights = self.soft_weights if self.soft_weights is not None else _NO_WEIGHTS
        return (weights, *self.grid.frame)

    @property
    def timed_scratch(self) -> TimedScratchPool:
        """The working arrays the time-aware searches on this map borrow."""
        return self._timed_scratch

    @property
    def nbytes(self) -> int:
        """Memory held now: fields, edge index, derived fields, A* working arrays, level maps."""
        with self._lock:
            derived = sum(item.nbytes for item in self._derived.values())
        return int(self._fixed_nbytes + derived + self._sub_maps.nbytes)

    @property
    def held_nbytes(self) -> int:
        """Memory held now, counting the search working arrays only as far as they are kept.

        :attr:`nbytes` counts them at their most, as a budget must.
        """
        if self.scratch_of is not None:
            return self.nbytes
        scratch = self._scratch.held_nbytes + self._timed_scratch.held_nbytes
        return self.nbytes - self.scratch_nbytes + scratch

    @property
    def scratch_nbytes(self) -> int:
        """Most memory its own search working arrays hold between searches (A*, time-aware).

        0 for a level's map, which shares those of the map it was made from.
        """
        if self.scratch_of is not None:
            return 0
        return self._scratch.nbytes + self._timed_scratch.nbytes

    @property
    def derived_budget_bytes(self) -> int:
        """Most memory the derived fields may hold together."""
        return self.clearance_m.size * _DERIVED_BYTES_PER_CELL + _DERIVED_SLACK_BYTES

    @property
    def max_nbytes(self) -> int:
        """Most memory the map's arrays can hold, derived fields at their budget.

        >>> from planner.problem.map_build import build_map
        >>> city = build_map([[(4, 4), (6, 4), (6, 6), (4, 6)]], bounds=(0, 0, 10, 10))
        >>> from planner.geometry.fields import PotentialCost
        >>> for weight in range(20):
        ...     _ = city.search_grid(1.1, PotentialCost(6.0, 0.5, float(weight)))
        >>> city.nbytes <= city.max_nbytes
        True
        """
        own = self._fixed_nbytes + self.derived_budget_bytes
        subsets = self.world.has_heights or len(self.world.ruled) > 0
        levels = MAX_SUB_MAPS * (own - self.scratch_nbytes) if subsets else 0
        return int(own + levels)  # a level's map has some of the obstacles, on the same grid

    @property
    def _fixed_nbytes(self) -> int:
        """The arrays every map holds: the fields, the edge index, the A* working arrays."""
        fields = self.clearance_m.nbytes + self.clearance_blocks.nbytes
        if self.soft_weights is not None:
            fields += self.soft_weights.nbytes
        return int(fields + self.world.edges.nbytes + self.scratch_nbytes)

    @property
    def cell_half_diagonal_m(self) -> float:
        """Largest distance from a point of a cell to its centre."""
        return self.grid.resolution_m * math.sqrt(0.5)

    def free_mask(self, required_m: float) -> np.ndarray:
        """Cells whose whole square keeps ``required_m`` from every obstacle, centre in bounds.

        The last row and column may overhang the bounds; a path never runs through a centre
        outside them.
        """
        return self._derive(("free", required_m), lambda: self._free(required_m))

    def _free(self, required_m: float) -> np.ndarray:
        return (self.clearance_m - self.cell_half_diagonal_m >= required_m) & self._inside()

    def _inside(self) -> np.ndarray:
        """Cells whose centre lies inside the bounds (the last row and column may overhang)."""
        grid, bounds = self.grid, self.world.bounds
        res = grid.resolution_m
        inside = np.ones(grid.shape, dtype=bool)
        inside[:, grid.min_x + (np.arange(grid.cols) + 0.5) * res > bounds.max_x] = False
        inside[grid.min_y + (np.arange(grid.rows) + 0.5) * res > bounds.max_y, :] = False
        return inside

    def node_regions(self, required_m: float) -> np.ndarray:
        """The nodes of :meth:`move_grid` joined 8-connected: a region label per cell (0: none).

        A little more than the search joins (a diagonal between two nodes may not keep the
        clearance): two nodes of different regions are never joined by a path.
        """
        return self._derive(("regions", required_m), lambda: _regions(self.node_mask(required_m)))

    def node_mask(self, required_m: float) -> np.ndarray:
        """The nodes of :meth:`move_grid`: cells whose centre keeps ``required_m``, in the bounds.

        >>> from planner.problem.map_build import build_map
        >>> city = build_map([[(0, 0), (10, 0), (10, 3), (0, 3)]], bounds=(0, 0, 10, 10))
        >>> bool(city.node_mask(1.1)[4, 5]), bool(city.free_mask(1.1)[4, 5])  # centre 1.5 m up
        (True, False)
        """
        return self._derive(
            ("nodes", required_m),
            lambda: centre_nodes(self.clearance_m, required_m, self._inside()),
        )

    def cost_multiplier(self, cost: PotentialCost) -> np.ndarray:
        """The A* step-cost factor of every cell (:class:`PotentialCost`, + soft weight)."""
        return self._derive(("cost", *cost), lambda: self._cost(cost))

    def _cost(self, cost: PotentialCost) -> np.ndarray:
        factors = step_cost_multiplier(self.clearance_m, cost)
        return factors if self.soft_weights is None else factors + self.soft_weights

    def _factors(self, cost: PotentialCost | None) -> np.ndarray | None:
        """The step-cost factors of a grid: None for plain length (no potential, no soft zone)."""
        if cost is not None:
            return self.cost_multiplier(cost)
        if self.soft_weights is None:
            return None
        return self._derive(("soft cost",), lambda: 1.0 + self.soft_weights)

    def search_grid(self, required_m: float, cost: PotentialCost | None) -> SearchGrid:
        """The padded A* grid at a clearance, weighted by ``cost`` (:class:`PotentialCost`)."""
        return self._derive(
            ("search", required_m, cost),
            lambda: SearchGrid.of(self.free_mask(required_m), self._factors(cost), self._scratch),
        )

    def move_grid(self, required_m: float, cost: PotentialCost | None) -> SearchGrid:
        """The A* grid over cell centres that keep ``required_m`` and the steps that keep it.

        Finer than :meth:`search_grid` (whose cells keep the clearance over their whole square):
        a passage is open when a chain of centres and the segments between them keep the
        clearance (:mod:`planner.search.moves`), so every passage of the required clearance plus
        0.82 of a cell (1 m cells, 1.1 m required) is open.
        """
        return self._derive(("moves", required_m, cost), lambda: self._move_grid(required_m, cost))

    def search_blocks(
        self, required_m: float, cost: PotentialCost | None, block_cells: int
    ) -> BlockGrid:
        """The blocks over :meth:`search_grid` for the corridor search (``search.corridor``)."""
        return self._derive(
            ("search blocks", required_m, cost, block_cells),
            lambda: BlockGrid.of(self.search_grid(required_m, cost), block_cells),
        )

    def move_blocks(
        self, required_m: float, cost: PotentialCost | None, block_cells: int
    ) -> BlockGrid:
        """The blocks over :meth:`move_grid` for the corridor search (``search.corridor``)."""
        return self._derive(
            ("move blocks", required_m, cost, block_cells),
            lambda: BlockGrid.of(self.move_grid(required_m, cost), block_cells),
        )

    def _move_grid(self, required_m: float, cost: PotentialCost | None) -> SearchGrid:
        factors = self._factors(cost)
        nodes, bits = self.node_mask(required_m), self._move_bits(required_m)
        return SearchGrid.of(nodes, factors, self._scratch, bits)

    def _move_bits(self, required_m: float) -> np.ndarray:
        """The padded move bits at a clearance, shared by the move grids of every potential."""
        nodes = self.node_mask(required_m)
        res = self.grid.resolution_m
        make = lambda: centre_moves(self.clearance_m, res, required_m, nodes)  # noqa: E731
        return self._derive(("move bits", required_m), make)

    def _derive(self, key: tuple[object, ...], make):
        with self._lock:
            cached = self._derived.get(key)
        if cached is None:
            cached = make()  # outside the lock: two threads may both make it, both get it right
            with self._lock:
                self._derived[key] = cached
                self._evict_beyond_budget(key)
        return cached

    def _evict_beyond_budget(self, newest: tuple[object, ...]) -> None:
        """Drop the oldest derived fields (never ``newest``) past the count or byte budget."""
        held = sum(item.nbytes for item in self._derived.values())
        for key in list(self._derived):
            if len(self._derived) <= _MAX_CACHED_FIELDS and held <= self.derived_budget_bytes:
                break
            if key != newest:
                held -= self._derived.pop(key).nbytes


def _regions(nodes: np.ndarray) -> np.ndarray:
    labels, _ = ndimage.label(nodes, structure=np.ones((3, 3), dtype=bool))
    return np.asarray(labels, dtype=np.int32)
