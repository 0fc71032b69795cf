"""Windows of fine grid along a coarse route: rectangles on the tile lattice, split to fit."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.core.types import Bounds

__all__ = ["Window", "window_around", "windows_along"]


@dataclass(frozen=True)
class Window:
    """A stretch of the coarse route (``route``, N x 2) and the rectangle of fine grid around it."""

    route: np.ndarray
    bounds: Bounds


def window_around(points: np.ndarray, city: Bounds, *, band_m: float, tile_m: float) -> Bounds:
    """The rectangle round ``points`` widened by ``band_m``, its edges on the city's tile lattice.

    >>> window_around(np.array([[310.0, 20.0], [420.0, 90.0]]), Bounds(0, 0, 1000, 800),
    ...               band_m=50.0, tile_m=100.0)
    Bounds(min_x=200.0, min_y=0.0, max_x=500.0, max_y=200.0)
    """
    low = points.min(axis=0) - band_m
    high = points.max(axis=0) + band_m

    def snap(value: float, origin: float, up: bool) -> float:
        steps = (value - origin) / tile_m
        return origin + tile_m * (math.ceil(steps - 1e-9) if up else math.floor(steps + 1e-9))

    return Bounds(
        float(max(city.min_x, snap(low[0], city.min_x, False))),
        float(max(city.min_y, snap(low[1], city.min_y, False))),
        float(min(city.max_x, snap(high[0], city.min_x, True))),
        float(min(city.max_y, snap(high[1], city.min_y, True))),
    )


def windows_along(
    route: np.ndarray,
    city: Bounds,
    *,
    band_m: float,
    tile_m: float,
    resolution_m: float,
    max_cells: int,
) -> list[Window]:
    """The route cut into consecutive stretches whose windows hold at most ``max_cells`` cells.

    A stretch too large is halved at its middle (by length) until each window fits, or until
    it is no longer than twice the band (its window would not shrink); two neighbours share the
    point where they were cut.
    """
    pending, done = [route], []
    while pending:
        stretch = pending.pop()
        bounds = window_around(stretch, city, band_m=band_m, tile_m=tile_m)
        cells = (bounds.width_m / resolution_m) * (bounds.height_m / resolution_m)
        if cells <= max_cells or len(stretch) <= 2 or _length(stretch) <= 2 * band_m:
            done.append(Window(stretch, bounds))
            continue
        middle = _middle_index(stretch)
        pending.append(stretch[middle:])
        pending.append(stretch[: middle + 1])
    return done


def _length(points: np.ndarray) -> float:
    return float(np.hypot(*np.diff(points, axis=0).T).sum())


def _middle_index(points: np.ndarray) -> int:
    """The interior index nearest half the polyline's length."""
    steps = np.hypot(*np.diff(points, axis=0).T)
    along = np.concatenate([[0.0], np.cumsum(steps)])
    return int(min(max(np.searchsorted(along, along[-1] / 2), 1), len(points) - 2))
