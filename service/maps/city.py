"""City maps in the service: the limits a city keeps, and building one from checked obstacles.

A map whose grid would have more than ``max_cells`` cells is a city when its sides are within
``max_city_side_m``: it is registered as a :class:`planner.CityMap` (its obstacles indexed and
a coarse level; no fine grid of the whole), its fine windows kept in the worker's shared
window cache.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from planner import (
    Bounds,
    CityMap,
    Deadline,
    MapSideTooLongError,
    Obstacle,
    SubmapCache,
    build_city,
)

__all__ = ["CityLimits"]


@dataclass(frozen=True)
class CityLimits:
    """What a city map may hold, and where its windows are kept."""

    max_side_m: float
    max_obstacles: int
    max_vertices: int
    windows: SubmapCache

    def allows(self, bounds: Bounds) -> bool:
        """Whether a map of these bounds may be a city."""
        return max(bounds.width_m, bounds.height_m) <= self.max_side_m

    def check(self, bounds: Bounds, resolution_m: float, max_cells: int) -> None:
        """Raise :class:`MapSideTooLongError` when the bounds are past a city's side."""
        if not self.allows(bounds):
            side = max(bounds.width_m, bounds.height_m)
            cells = int((bounds.width_m / resolution_m) * (bounds.height_m / resolution_m))
            raise MapSideTooLongError(side, self.max_side_m, cells, max_cells)

    def build(
        self,
        obstacles: Sequence[Obstacle],
        bounds: Bounds,
        resolution_m: float,
        deadline: Deadline | None,
    ) -> CityMap:
        """The city map of ``obstacles`` (its windows in the shared cache)."""
        return build_city(
            obstacles,
            bounds=bounds,
            resolution=resolution_m,
            deadline=deadline,
            windows=self.windows,
        )
