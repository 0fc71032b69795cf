"""The map of some of a map's obstacles, on the same grid: built once per set and kept on it.

A plan at a level keeps the obstacles that reach it (:mod:`planner.problem.levels`), a plan at a
time the zones that hold then (:mod:`planner.problem.zones`); both are a boolean mask over the map's
obstacles and soft zones (``World.members``), and a set of obstacles is one map whatever chose it.
It is kept on the map (:meth:`planner.problem.maps.PlanningMap.sub_map`) under the mask's bits,
sharing its search arrays; a mask of every obstacle is the map itself. :func:`map_on_grid_of`
builds any set of obstacles on a map's grid (a zone published during a flight added to them).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from planner.core.deadline import Deadline
from planner.core.types import Obstacle
from planner.problem.map_build import build_map
from planner.problem.maps import PlanningMap

__all__ = ["map_on_grid_of", "subset_key", "subset_map"]


def subset_key(mask: np.ndarray) -> bytes:
    """The key of a set of obstacles (a boolean mask over the map's).

    >>> subset_key(np.array([True, False, True])).hex()
    'a0'
    """
    return np.packbits(mask).tobytes()


def subset_map(city: PlanningMap, mask: np.ndarray, deadline: Deadline) -> PlanningMap:
    """The map of ``city``'s obstacles that ``mask`` keeps: ``city`` itself if it keeps all.

    >>> triangles = [[(2, 2), (4, 2), (4, 4)], [(6, 6), (8, 6), (8, 8)]]
    >>> city = build_map(triangles, bounds=(0, 0, 10, 10))
    >>> subset_map(city, np.array([True, True]), Deadline.never()) is city
    True
    >>> part = subset_map(city, np.array([True, False]), Deadline.never())
    >>> [o.id for o in part.world.obstacles], part is subset_map(city, np.array([True, False]),
    ...                                                            Deadline.never())
    (['0'], True)
    """
    if mask.all():
        return city

    def make() -> PlanningMap:  # the obstacles are listed only for a map not kept yet
        kept = [o for o, keep in zip(city.world.members, mask, strict=True) if keep]
        return map_on_grid_of(city, kept, deadline)

    return city.sub_map(subset_key(mask), make)


def map_on_grid_of(
    city: PlanningMap, obstacles: Sequence[Obstacle], deadline: Deadline
) -> PlanningMap:
    """The map of ``obstacles`` on ``city``'s grid (bounds, cells, pad), sharing its search arrays.

    Those are the arrays of the map ``city`` was itself made from, if it was: a map made from
    a made map does not keep the one in between alive.

    >>> city = build_map([[(2, 2), (4, 2), (4, 4)]], bounds=(0, 0, 10, 10))
    >>> other = map_on_grid_of(city, [], Deadline.never())
    >>> other.grid.shape == city.grid.shape, other.scratch_of is city, len(other.world.obstacles)
    (True, True, 0)
    >>> map_on_grid_of(other, [], Deadline.never()).scratch_of is city
    True
    """
    world, resolution = city.world, city.grid.resolution_m
    pad_cells = round((world.bounds.min_x - world.clip_box.min_x) / resolution)
    return build_map(
        obstacles,
        bounds=world.bounds,
        resolution=resolution,
        margin_m=max(pad_cells - 0.5, 0.0) * resolution,  # the same pad of cells as city's
        deadline=deadline,
        keep_search_arrays=city.keeps_search_arrays,
        scratch_of=city.scratch_of or city,  # the first map's: a chain would keep each alive
    )
