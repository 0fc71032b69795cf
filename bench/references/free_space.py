"""Exact free space at a clearance (shapely): its connected parts, and a pair's bottleneck.

The free space at a clearance ``c`` is the bounds minus the buildings grown by ``c``, cut into
its connected parts; a pair is joined when one part covers both points.

The grown buildings are round-cornered buffers drawn as polygons with 16 segments a quarter
circle, at a radius ``c / cos(pi / 64)`` so that each chord lies outside the true arc: the grown
polygons cover the true ``c``-buffer, the free space here lies inside the true one, and a pair
called joined is joined (a pair whose only passage is within about 3 mm of ``c`` wide may be
called not joined).
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from bench.common.datasets import Footprints

__all__ = ["QUAD_SEGS", "Bottlenecks", "FreeSpace", "free_space"]

QUAD_SEGS = 16
Point = tuple[float, float]


class FreeSpace:
    """The connected parts of (bounds minus the buildings grown by ``clearance_m``)."""

    def __init__(self, footprints: Footprints, clearance_m: float) -> None:
        self.clearance_m = clearance_m
        radius = clearance_m / math.cos(math.pi / (4 * QUAD_SEGS))
        geometries = [o.geometry for o in footprints.obstacles]
        grown = shapely.union_all(shapely.buffer(geometries, radius, quad_segs=QUAD_SEGS))
        free = shapely.difference(shapely.box(*footprints.bounds), grown)
        self.parts = shapely.get_parts(free)
        self.tree = shapely.STRtree(self.parts)

    def part_of(self, point: Point) -> int | None:
        """Index of the part that covers the point, or None when it is not free."""
        hits = self.tree.query(shapely.Point(point), predicate="covered_by")
        return int(hits[0]) if len(hits) else None

    def joined(self, start: Point, goal: Point) -> bool:
        """Whether one connected part covers both points."""
        part = self.part_of(start)
        return part is not None and part == self.part_of(goal)


def free_space(footprints: Footprints, clearance_m: float) -> FreeSpace:
    """The exact free space at a clearance, in connected parts."""
    return FreeSpace(footprints, clearance_m)


class Bottlenecks:
    """The exact bottleneck clearance of pairs: the largest ``c`` at which they stay joined."""

    def __init__(self, footprints: Footprints, low_m: float, high_m: float, step_m: float = 0.05):
        self.footprints = footprints
        self.levels = np.round(np.arange(low_m, high_m + step_m / 2, step_m), 6)
        self.spaces: dict[int, FreeSpace] = {}

    def _joined(self, level: int, start: Point, goal: Point) -> bool:
        if level not in self.spaces:
            self.spaces[level] = free_space(self.footprints, float(self.levels[level]))
        return self.spaces[level].joined(start, goal)

    def of(self, start: Point, goal: Point) -> float:
        """The largest level that joins the pair (NaN if even the lowest does not)."""
        low, high = 0, len(self.levels) - 1
        if not self._joined(low, start, goal):
            return math.nan
        while low < high:  # bounded: halves the range each turn
            middle = (low + high + 1) // 2
            low, high = (middle, high) if self._joined(middle, start, goal) else (low, middle - 1)
        return float(self.levels[low])
