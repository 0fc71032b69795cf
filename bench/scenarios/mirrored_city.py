"""A test city from a real footprint set: copies of it side by side, every other one mirrored.

There is no city of real footprints in the shared data, so a city of N x N km is made of one
Hamburg district repeated: copy (i, j) is mirrored in x when i is odd and in y when j is odd,
so that the streets of two neighbours meet at their shared edge. The copies keep the
district's own margin round its buildings, which becomes a street between copies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely import affinity

from bench.common.datasets import Footprints
from planner import Obstacle

__all__ = ["MirroredCity", "city_pairs", "mirrored_city", "placed_point"]


@dataclass(frozen=True)
class MirroredCity:
    """The obstacles and bounds of a city of ``copies`` x ``copies`` districts."""

    name: str
    obstacles: list[Obstacle]
    bounds: tuple[float, float, float, float]
    district_bounds: tuple[float, float, float, float]
    copies: int

    @property
    def area_km2(self) -> float:
        """The city's area (km2)."""
        min_x, min_y, max_x, max_y = self.bounds
        return (max_x - min_x) * (max_y - min_y) / 1e6


def mirrored_city(district: Footprints, side_km: float) -> MirroredCity:
    """A city at least ``side_km`` wide (copies of ``district``; copy (0, 0) is the district)."""
    min_x, min_y, max_x, max_y = district.bounds
    width, height = max_x - min_x, max_y - min_y
    copies = max(1, math.ceil(side_km * 1000 / max(width, height)))
    obstacles = []
    for i in range(copies):
        for j in range(copies):
            for obstacle in district.obstacles:
                geometry = _placed(obstacle.geometry, district.bounds, i, j)
                obstacles.append(Obstacle(f"{obstacle.id}@{i},{j}", geometry, obstacle.kind))
    bounds = (min_x, min_y, min_x + copies * width, min_y + copies * height)
    return MirroredCity(district.name, obstacles, bounds, district.bounds, copies)


def _placed(geometry: shapely.Geometry, bounds, i: int, j: int) -> shapely.Geometry:  # type: ignore[no-untyped-def]
    """The district's ``geometry`` in copy (i, j): mirrored where i or j is odd, then moved."""
    min_x, min_y, max_x, max_y = bounds
    width, height = max_x - min_x, max_y - min_y
    centre = ((min_x + max_x) / 2, (min_y + max_y) / 2)
    placed = affinity.scale(geometry, -1 if i % 2 else 1, -1 if j % 2 else 1, origin=centre)
    return affinity.translate(placed, i * width, j * height)


def placed_point(
    city: MirroredCity, point: tuple[float, float], i: int, j: int
) -> tuple[float, float]:
    """Where a point of the district lies in copy (i, j) of the city."""
    placed = _placed(shapely.Point(point), city.district_bounds, i, j)
    return (float(placed.x), float(placed.y))


def city_pairs(
    city: MirroredCity,
    district_points: list[tuple[float, float]],
    count: int,
    seed: int,
    length_m: tuple[float, float],
) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """``count`` start/goal pairs as far apart as ``length_m``: district points in random copies.

    ``district_points`` should lie in the district's largest free region (whose streets reach
    its margin, so that every copy's region joins its neighbours').
    """
    rng = np.random.default_rng(seed)
    pairs: list[tuple[tuple[float, float], tuple[float, float]]] = []
    for _ in range(100_000):
        if len(pairs) == count:
            break
        a, b = (district_points[k] for k in rng.integers(len(district_points), size=2))
        i0, j0, i1, j1 = (int(v) for v in rng.integers(city.copies, size=4))
        start, goal = placed_point(city, a, i0, j0), placed_point(city, b, i1, j1)
        if length_m[0] <= math.dist(start, goal) <= length_m[1]:
            pairs.append((start, goal))
    return pairs
