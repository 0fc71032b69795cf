"""Flight levels: which obstacles reach a level, the map of those, and the vertical legs' checks.

A UAV at height ``z`` keeps ``vertical_clearance_m`` (``v``) above and below what it passes: an
obstacle from ``base_m`` to ``top_m`` is flown over at ``z`` when ``top_m + v <= z`` and under
when ``base_m >= z + v``; else it reaches ``z`` and the UAV goes round it, keeping its
horizontal clearance. A level's map is the map of the obstacles that reach it (built once per
set of them and kept on the map, :mod:`planner.problem.subsets`). A vertical
leg (take-off, climb, descent, landing) at an endpoint passes every height between the
endpoint's and the level's: every obstacle that reaches one of those heights must keep the
required clearance from the endpoint.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from planner.core.deadline import Deadline
from planner.core.errors import InvalidPointError, PointInMarginError, PointInObstacleError
from planner.core.heights import band_reaches
from planner.core.types import Obstacle
from planner.core.vehicle import AltitudeConfig
from planner.geometry.world import World
from planner.problem.maps import PlanningMap
from planner.problem.subsets import subset_map

__all__ = [
    "Endpoint3",
    "check_ground_ends",
    "leg_check",
    "leg_neighbours",
    "level_map",
    "reaching",
    "read_endpoint",
]


@dataclass(frozen=True)
class Endpoint3:
    """A start or goal: its position (m) and its height above ground (0: on the ground)."""

    x: float
    y: float
    z_m: float
    which: str

    @property
    def xy(self) -> tuple[float, float]:
        """Its horizontal position."""
        return (self.x, self.y)


def read_endpoint(point: Sequence[float], which: str, altitude: AltitudeConfig) -> Endpoint3:
    """``(x, y)`` on the ground or ``(x, y, z)`` in the air, with z within ``[0, max_m]``.

    >>> read_endpoint((1, 2), "start", AltitudeConfig()).z_m
    0.0
    >>> read_endpoint((1, 2, 200), "goal", AltitudeConfig())
    Traceback (most recent call last):
    ...
    planner.core.errors.InvalidPointError: goal's height z (200 m) must lie within 0..120 m ...
    """
    if len(point) not in (2, 3) or not all(math.isfinite(float(v)) for v in point):
        raise InvalidPointError(
            f"{which} must be two or three finite numbers", which=which, point=(0, 0)
        )
    x, y = float(point[0]), float(point[1])
    z = float(point[2]) if len(point) == 3 else 0.0
    if not 0 <= z <= altitude.max_m:
        raise InvalidPointError(
            f"{which}'s height z ({z:g} m) must lie within 0..{altitude.max_m:g} m above ground "
            "(the altitude band's top)",
            which=which,
            point=(x, y),
        )
    return Endpoint3(x, y, z, which)


def reaching(world: World, low_m: float, high_m: float, clearance_m: float) -> np.ndarray:
    """Which obstacles reach a height between ``low_m`` and ``high_m`` (a boolean mask).

    An obstacle reaches them unless its top plus ``clearance_m`` is at most ``low_m`` or its
    underside is at least ``high_m`` plus ``clearance_m``.
    """
    return band_reaches(world.bases_m, world.tops_m, low_m, high_m, clearance_m)


def level_map(
    city: PlanningMap,
    cruise_m: float,
    clearance_m: float,
    deadline: Deadline,
    holding: np.ndarray | None = None,
) -> tuple[PlanningMap, np.ndarray]:
    """The map of the obstacles that reach ``cruise_m``, and their mask over ``city``'s.

    ``holding`` (a mask over ``city``'s obstacles, default all) keeps only the zones that hold
    for the flight (:mod:`planner.problem.zones`). ``city`` itself where every obstacle reaches
    the level and holds (a map without heights); else a map of those obstacles on the same
    grid, kept on ``city`` (:func:`planner.problem.subsets.subset_map`).
    """
    mask = reaching(city.world, cruise_m, cruise_m, clearance_m)
    if holding is not None:
        mask &= holding
    return subset_map(city, mask, deadline), mask


def leg_check(
    world: World,
    end: Endpoint3,
    cruise_m: float,
    clearance_m: float,
    required_m: float,
    *,
    holding: np.ndarray | None = None,
    near: np.ndarray | None = None,
) -> None:
    """Raise unless every obstacle the endpoint's vertical leg passes keeps ``required_m``.

    The leg runs from the endpoint's height to ``cruise_m`` at its position; an endpoint over an
    obstacle is fine where the obstacle's top plus ``clearance_m`` is at most its height.
    ``holding`` (a mask over the world's obstacles, default all) keeps only the zones that hold
    for the flight. ``near`` is :func:`leg_neighbours` of the endpoint (queried if not given:
    pass it where one endpoint is checked at several levels).
    """
    low, high = min(end.z_m, cruise_m), max(end.z_m, cruise_m)
    point = shapely.Point(end.x, end.y)
    if near is None:
        near = leg_neighbours(world, end, required_m)
    reach = reaching(world, low, high, clearance_m)
    if holding is not None:
        reach &= holding
    passed = [int(i) for i in near if reach[int(i)]]
    if not passed:
        return
    which, position = end.which, end.xy
    shown = f"{which} ({end.x:g}, {end.y:g}) at {end.z_m:g} m"
    for index in passed:
        obstacle = world.obstacles[index]
        if obstacle.geometry.intersects(point):
            raise PointInObstacleError(
                f"{shown} is inside obstacle {obstacle.id!r} ({_extent(obstacle)}) on its way "
                f"to the {cruise_m:g} m level",
                which=which,
                point=position,
                obstacle_id=obstacle.id,
            )
    distance = min(float(world.obstacles[i].geometry.distance(point)) for i in passed)
    raise PointInMarginError(
        f"{shown} is {distance:.2f} m from an obstacle its vertical leg to the {cruise_m:g} m "
        f"level passes; the UAV needs {required_m:g} m",
        which=which,
        point=position,
        clearance_m=distance,
        required_m=required_m,
    )


def check_ground_ends(
    world: World, ends: Sequence[Sequence[float]], altitude: AltitudeConfig, required_m: float
) -> None:
    """Raise as a plan at every level would for endpoints on the ground that no leg can leave.

    Every plan in ``altitude``'s band climbs from each ground endpoint to at least ``min_m``,
    so a leg to ``min_m`` is the least any of them flies: where it passes an obstacle that
    holds at every time and for every flight (not a zone of periods or authorisations) within
    ``required_m``, every level's leg does, and the plan fails there whatever the airspace.
    """
    holding = np.ones(len(world.obstacles), dtype=bool)
    holding[world.ruled] = False
    for point, which in zip(ends, ("start", "goal"), strict=True):
        end = read_endpoint(point[:2], which, altitude)
        leg_check(
            world, end, altitude.min_m, altitude.vertical_clearance_m, required_m, holding=holding
        )


def leg_neighbours(world: World, end: Endpoint3, required_m: float) -> np.ndarray:
    """The obstacles within ``required_m`` of an endpoint (indices into the world's)."""
    point = shapely.Point(end.x, end.y)
    return np.asarray(world.tree.query(point, predicate="dwithin", distance=required_m))


def _extent(obstacle: Obstacle) -> str:
    top = "without end" if math.isinf(obstacle.top_m) else f"{obstacle.top_m:g} m"
    return f"from {obstacle.base_m:g} m up to {top}"
