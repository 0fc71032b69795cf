"""The levels worth planning near a path: where the obstacles near it begin or end in height.

Just over a roof (its top plus the vertical clearance), just under an underside (the highest
level that keeps the clearance below it), a soft zone's too (of some weight: just under or over
it a flight pays nothing), and the band's bottom; only levels within the band. Near is within
``near_m`` of the path (:func:`planner.geometry.near_edges.obstacles_near`), the zones that do
not hold for the flight left out.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from planner.core.types import Obstacle
from planner.core.vehicle import AltitudeConfig
from planner.geometry.near_edges import obstacles_near
from planner.geometry.world import World

__all__ = ["levels_near"]


def levels_near(
    world: World,
    path: np.ndarray,
    altitude: AltitudeConfig,
    near_m: float,
    holding: np.ndarray | None = None,
) -> set[float]:
    """The levels where the obstacles near a path (N x 2) change, within ``altitude``'s band.

    ``holding`` (a mask over the world's members, default all) keeps the zones that hold.

    >>> roof = Obstacle("roof", shapely.box(4, -1, 6, 1), top_m=30.0)
    >>> world = World.create([roof], (0, -5, 10, 5))
    >>> band = AltitudeConfig(min_m=20.0, max_m=60.0)
    >>> sorted(levels_near(world, np.array([[0.0, 0.0], [10.0, 0.0]]), band, 6.0))
    [20.0, 35.0]
    """
    near = obstacles_near(world, path, near_m)
    if holding is not None:  # the zones that do not hold change no level
        near = near[holding[near]]
    clearance = altitude.vertical_clearance_m
    soft = _soft_near(world, path, near_m, holding)
    tops = np.concatenate([world.tops_m[near], [zone.top_m for zone in soft]])
    bases = np.concatenate([world.bases_m[near], [zone.base_m for zone in soft]])
    over = tops + clearance
    under = _just_under(bases, clearance)
    found = np.concatenate([over, under, [altitude.min_m]])
    inside = np.isfinite(found) & (found >= altitude.min_m) & (found <= altitude.max_m)
    return {float(level) for level in found[inside]}


def _soft_near(
    world: World, points: np.ndarray, near_m: float, holding: np.ndarray | None
) -> list[Obstacle]:
    """The soft zones of some weight within ``near_m`` of a path that hold for the flight.

    Their floors and ceilings are levels too: just under or over one, a flight pays nothing.
    """
    if not world.soft_zones or len(points) == 0:
        return []
    line = shapely.LineString(points) if len(points) > 1 else shapely.Point(points[0])
    first = len(world.obstacles)  # a mask over the members: the obstacles, then the soft zones
    return [
        zone
        for k, zone in enumerate(world.soft_zones)
        if zone.weight > 0
        and (holding is None or holding[first + k])
        and shapely.distance(line, zone.geometry) <= near_m
    ]


def _just_under(bases_m: np.ndarray, clearance_m: float) -> np.ndarray:
    """The highest levels that fly under undersides: ``level + clearance <= base``, each.

    >>> (0.7 - 5.0) + 5.0 <= 0.7  # the plain difference flies a hair too close
    False
    >>> level = float(_just_under(np.array([0.7]), 5.0)[0])
    >>> level + 5.0 <= 0.7, bool(float(np.nextafter(level, 1.0)) + 5.0 <= 0.7)
    (True, False)
    """
    levels = np.asarray(bases_m, dtype=float) - clearance_m
    over = levels + clearance_m > bases_m
    while over.any():  # rounding put a level a hair too high: step down to the float below
        levels[over] = np.nextafter(levels[over], -math.inf)
        over = levels + clearance_m > bases_m
    return levels
