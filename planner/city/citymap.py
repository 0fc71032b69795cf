"""A city map: its checked obstacles indexed by extent, the coarse level, and the fine windows.

Registering a city costs time and memory that grow with its obstacles (an STR tree and a
coarse level of bounded size), not with its area: no city-wide fine grid is built. A fine
sub-map is built for a window only when a plan needs it (:meth:`CityMap.submap`).
"""

from __future__ import annotations

import functools
import itertools
import math
import time
from collections.abc import Hashable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
import shapely

from planner.city.coarse import CoarseLevel, coarse_level
from planner.city.config import CityConfig
from planner.city.reach import LevelCut
from planner.city.tiles import SubmapCache
from planner.core.config import CorridorConfig
from planner.core.deadline import Deadline
from planner.core.errors import InvalidMapError
from planner.core.types import Bounds, Obstacle
from planner.geometry.obstacles import ObstacleLike, as_obstacles
from planner.geometry.world import as_bounds
from planner.problem.map_build import DEFAULT_MARGIN_M, CheckedObstacles, build_map
from planner.problem.maps import PlanningMap

__all__ = ["CityMap", "build_city"]

_CITY_KEYS = itertools.count()


@dataclass(frozen=True, eq=False)
class CityMap:
    """A city at ``resolution_m``: obstacles, their STR tree, the coarse level, the windows."""

    bounds: Bounds
    resolution_m: float
    obstacles: tuple[Obstacle, ...]
    tree: shapely.STRtree
    coarse: CoarseLevel
    config: CityConfig
    build_ms: float
    windows: SubmapCache = field(repr=False)
    key: int = field(default_factory=lambda: next(_CITY_KEYS))  # its windows' share of the cache
    # the coarse levels without some zones (planner.city.zone_sets), by the zones left out
    # (and, at a level, the key of the obstacles that reach it)
    coarse_sets: dict[Hashable, CoarseLevel] = field(default_factory=dict, repr=False)
    ruled: tuple[int, ...] = ()  # the obstacles with periods or an authorisation (zones)
    bases_m: np.ndarray = field(init=False, repr=False)  # each obstacle's underside (floor)
    tops_m: np.ndarray = field(init=False, repr=False)  # each obstacle's top (ceiling)

    def __post_init__(self) -> None:
        count = len(self.obstacles)
        bases = np.fromiter((o.base_m for o in self.obstacles), float, count)
        tops = np.fromiter((o.top_m for o in self.obstacles), float, count)
        object.__setattr__(self, "bases_m", bases)
        object.__setattr__(self, "tops_m", tops)

    @property
    def has_heights(self) -> bool:
        """Whether any obstacle ends below or above: a finite top or a raised underside."""
        return bool(np.isfinite(self.tops_m).any() or (self.bases_m > 0).any())

    @property
    def tile_m(self) -> float:
        """The windows' lattice: ``config.tile_m`` rounded up to whole corridor blocks.

        A window's corridor search groups its cells in blocks of the default
        :attr:`~planner.core.config.CorridorConfig.block_cells` from its corner (a request
        with other blocks plans on windows of this lattice all the same); with corners a
        whole number of blocks from the city's, a window's blocks fall where a map of the whole
        city (or of a district at its corner) has them, so the window plans as that map does.
        """
        block_m = CorridorConfig().block_cells * self.resolution_m
        return block_m * max(1, math.ceil(self.config.tile_m / block_m - 1e-9))

    @property
    def nbytes(self) -> int:
        """Memory of the coarse levels and the kept windows (the polygons aside)."""
        sets = sum(level.nbytes for level in list(self.coarse_sets.values()))
        return self.coarse.nbytes + sets + self.windows.nbytes

    def submap(
        self,
        bounds: Bounds,
        deadline: Deadline | None = None,
        left_out: frozenset[int] = frozenset(),
        level: LevelCut | None = None,
    ) -> PlanningMap:
        """The fine map of a window: the obstacles near it, cut and rasterised (kept by bytes).

        ``left_out`` names obstacles (zones that do not hold for a flight) the window leaves out;
        ``level`` keeps only the obstacles that reach a flight level (kept under its key too).
        """
        expected = self.windows.most_bytes(bounds, self.resolution_m)
        build = functools.partial(self._build, bounds, deadline, left_out, level)
        key = self._window_key(bounds, left_out, level)
        return self.windows.get(key, build, expected, deadline)

    @contextmanager
    def leased_submap(
        self,
        bounds: Bounds,
        deadline: Deadline | None = None,
        left_out: frozenset[int] = frozenset(),
        level: LevelCut | None = None,
    ) -> Iterator[PlanningMap]:
        """The fine map of a window (as :meth:`submap`), counted in the cache until the block ends.

        A plan holds one at a time: it gives back one window before it asks for the next.
        """
        expected = self.windows.most_bytes(bounds, self.resolution_m)
        build = functools.partial(self._build, bounds, deadline, left_out, level)
        key = self._window_key(bounds, left_out, level)
        with self.windows.lease(key, build, expected, deadline) as submap:
            yield submap

    def _window_key(
        self, bounds: Bounds, left_out: frozenset[int], level: LevelCut | None
    ) -> tuple[object, ...]:
        """A window's key in the cache: a level's windows carry its set's key (none: as ever)."""
        if level is None:
            return (self.key, bounds, left_out)
        return (self.key, bounds, left_out, level.key)

    def _build(
        self,
        box: Bounds,
        deadline: Deadline | None,
        left_out: frozenset[int],
        level: LevelCut | None,
    ) -> PlanningMap:
        margin = DEFAULT_MARGIN_M + self.resolution_m
        near = shapely.box(
            box.min_x - margin, box.min_y - margin, box.max_x + margin, box.max_y + margin
        )
        hits = np.sort(self.tree.query(near, predicate="intersects"))
        if level is not None:
            hits = hits[level.mask[hits]]
        obstacles = [self.obstacles[i] for i in hits if int(i) not in left_out]
        return build_map(
            CheckedObstacles(tuple(obstacles)),  # as build_city checked them
            bounds=box,
            resolution=self.resolution_m,
            deadline=deadline,
            keep_search_arrays=False,
        )


def _refuse_soft_zones(obstacles: Sequence[Obstacle]) -> None:
    """Raise on the first soft zone: a city map plans round obstacles only, so far."""
    soft = next((o for o in obstacles if o.is_soft), None)
    if soft is not None:
        raise InvalidMapError(
            f"obstacle {soft.id!r} is a soft zone, and a city map (a map past max_cells) does "
            "not plan soft zones yet: give it as a no_fly zone, or plan on a smaller map",
            obstacle_id=soft.id,
        )


def build_city(
    obstacles: Iterable[ObstacleLike],
    *,
    bounds: Bounds | Sequence[float],
    resolution: float = 1.0,
    config: CityConfig | None = None,
    deadline: Deadline | None = None,
    windows: SubmapCache | None = None,
) -> CityMap:
    """Check and index a city's obstacles and build its coarse level (no fine grid).

    Its windows are kept in ``windows`` (a cache several cities may share), else in a cache of
    its own of ``config.cache_bytes``. A soft zone is refused (:class:`InvalidMapError`
    naming it): the coarse level would take it for an obstacle, so a city does not plan them.
    """
    started = time.perf_counter()
    config = config or CityConfig()
    deadline = deadline or Deadline.never()
    checked_bounds = as_bounds(bounds)
    checked = as_obstacles(obstacles)
    _refuse_soft_zones(checked)
    deadline.check("city build")
    geometries = [o.geometry for o in checked]
    tree = shapely.STRtree(geometries)
    coarse = coarse_level(
        checked_bounds, geometries, max_cells=config.coarse_cells, min_cell_m=config.min_coarse_m
    )
    ruled = tuple(i for i, o in enumerate(checked) if o.active or o.authorization is not None)
    deadline.check("city build")
    build_ms = (time.perf_counter() - started) * 1e3
    windows = windows if windows is not None else SubmapCache(config.cache_bytes)
    return CityMap(
        checked_bounds,
        float(resolution),
        checked,
        tree,
        coarse,
        config,
        build_ms,
        windows,
        ruled=ruled,
    )
