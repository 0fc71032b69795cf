"""A built-in synthetic city district (blocks of buildings, a park, a no-fly zone) for demos."""

from __future__ import annotations

import numpy as np
import shapely

from planner.core.types import Obstacle, ObstacleKind

__all__ = ["DEMO_BOUNDS", "DEMO_GOAL", "DEMO_START", "demo_city"]

DEMO_BOUNDS = (0.0, 0.0, 400.0, 400.0)
DEMO_START = (8.0, 8.0)
DEMO_GOAL = (392.0, 388.0)

_BLOCK_M = 60.0
_STREET_M = 16.0


def _block_buildings(rng: np.random.Generator, x0: float, y0: float) -> list[shapely.Geometry]:
    """A few rotated rectangular buildings inside one city block."""
    buildings = []
    for _ in range(int(rng.integers(2, 5))):
        width, depth = rng.uniform(10, 26), rng.uniform(8, 20)
        cx = x0 + rng.uniform(width / 2 + 2, _BLOCK_M - width / 2 - 2)
        cy = y0 + rng.uniform(depth / 2 + 2, _BLOCK_M - depth / 2 - 2)
        box = shapely.box(cx - width / 2, cy - depth / 2, cx + width / 2, cy + depth / 2)
        angle = float(rng.uniform(-20, 20))
        buildings.append(shapely.affinity.rotate(box, angle, origin="centroid"))
    return buildings


def demo_city(seed: int = 7) -> list[Obstacle]:
    """The demo district: a 400 m square of blocks, one of them a no-fly zone, one a park.

    Deterministic for a given seed.

    >>> city = demo_city()
    >>> len(city) > 40, sum(o.kind is ObstacleKind.NO_FLY for o in city)
    (True, 1)
    """
    rng = np.random.default_rng(seed)
    pitch = _BLOCK_M + _STREET_M
    obstacles: list[Obstacle] = []
    for row in range(5):
        for col in range(5):
            x0, y0 = _STREET_M + col * pitch, _STREET_M + row * pitch
            if (row, col) == (2, 2):
                continue  # the park
            if (row, col) == (3, 1):
                zone = shapely.Point(x0 + _BLOCK_M / 2, y0 + _BLOCK_M / 2).buffer(34.0)
                obstacles.append(Obstacle("no-fly-hospital", zone, ObstacleKind.NO_FLY))
                continue
            for index, building in enumerate(_block_buildings(rng, x0, y0)):
                obstacles.append(Obstacle(f"b{row}{col}-{index}", shapely.union_all(building)))
    return obstacles
