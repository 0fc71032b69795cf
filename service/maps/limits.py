"""A map's limits: its counts checked on the request, its grid's size before any polygon.

:class:`BuildLimits` (the settings' limits, made by :mod:`service.app.registry`) bound the
obstacles and vertices, counted on the request before anything is built, and the grid's size,
checked with the planner's own :class:`~planner.geometry.grid.Grid` before any polygon is
touched; a map past ``max_cells`` is a city within the city's limits.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

from planner import Deadline, Grid, as_bounds
from service.maps.city import CityLimits
from service.maps.zone_files import zone_file_counts
from service.maps.zone_parts import ZoneWeights
from service.problems.errors import TooManyObstaclesError, TooManyVerticesError
from service.schemas import Feature, GeoJSONMap, LocalMap, MultiPolygonGeometry, PolygonGeometry

__all__ = [
    "BuildLimits",
    "MapModel",
    "check_cells",
    "check_counts",
    "check_limits",
    "obstacle_features",
]

MapModel = LocalMap | GeoJSONMap


def _is_building(feature: Feature) -> bool:
    properties = feature.properties or {}
    building = properties.get("building")
    return building not in (None, False, "", "no") or properties.get("kind") in ("no_fly", "soft")


def obstacle_features(map_in: GeoJSONMap) -> list[tuple[int, Feature]]:
    """The features that become obstacles, with their index in the collection."""
    return [
        (index, feature)
        for index, feature in enumerate(map_in.features)
        if isinstance(feature.geometry, PolygonGeometry | MultiPolygonGeometry)
        and (not map_in.only_buildings or _is_building(feature))
    ]


@dataclass(frozen=True)
class BuildLimits:
    """What one map may hold and its build cost (None: no limit): obstacles, vertices, cells, time.

    ``max_cells`` bounds the grid, ``max_edge_cells`` the cells the obstacle edges cross. With
    ``city``, a map past ``max_cells`` is a city map within the city's limits instead.
    ``zone_weights`` are the soft zones' weights of a zone file's ``CONDITIONAL`` and
    ``NO_RESTRICTION`` zones.
    """

    max_obstacles: int | None = None
    max_vertices: int | None = None
    max_cells: int | None = None
    max_edge_cells: int | None = None
    deadline: Deadline | None = None
    city: CityLimits | None = None
    zone_weights: ZoneWeights = ZoneWeights()


def map_counts(map_in: MapModel) -> tuple[int, int]:
    """``(obstacles, vertices)`` of a map, counted on the request before anything is built.

    Its zone files' zones and positions count among them (:func:`zone_file_counts`).
    """
    zones, positions = zone_file_counts(map_in.zone_files)
    obstacles, vertices = _own_counts(map_in)
    return obstacles + zones, vertices + positions


def _own_counts(map_in: MapModel) -> tuple[int, int]:
    if isinstance(map_in, LocalMap):
        vertices = sum(len(o.polygon) + sum(len(h) for h in o.holes) for o in map_in.obstacles)
        return len(map_in.obstacles), vertices
    kept = obstacle_features(map_in)
    vertices = 0
    for _, feature in kept:
        geometry = feature.geometry
        if isinstance(geometry, PolygonGeometry):
            vertices += sum(len(ring) for ring in geometry.coordinates)
        elif isinstance(geometry, MultiPolygonGeometry):
            vertices += sum(len(ring) for polygon in geometry.coordinates for ring in polygon)
    return len(kept), vertices


def check_limits(map_in: MapModel, limits: BuildLimits) -> tuple[int, int]:
    """Raise if the map has more obstacles or vertices than allowed; returns both counts.

    A map that may be a city (a local map past ``max_cells``; any GeoJSON map, whose extent is
    known once projected) is held to the city's counts here, and a grid map to its own once
    built.
    """
    city = limits.city
    if city is not None and (not isinstance(map_in, LocalMap) or _is_city(map_in, limits)):
        limits = replace(limits, max_obstacles=city.max_obstacles, max_vertices=city.max_vertices)
    return check_counts(map_counts(map_in), limits)


def _is_city(map_in: LocalMap, limits: BuildLimits) -> bool:
    grid = Grid.over(as_bounds(map_in.bounds), map_in.resolution_m)
    return limits.max_cells is not None and grid.rows * grid.cols > limits.max_cells


def check_counts(counts: tuple[int, int], limits: BuildLimits) -> tuple[int, int]:
    """Raise if ``counts`` (obstacles, vertices) are past the limits; returns them."""
    obstacles, vertices = counts
    if limits.max_obstacles is not None and obstacles > limits.max_obstacles:
        raise TooManyObstaclesError(
            "obstacles in the map", obstacles, limits.max_obstacles, field="map"
        )
    if limits.max_vertices is not None and vertices > limits.max_vertices:
        raise TooManyVerticesError(
            "polygon vertices in the map", vertices, limits.max_vertices, field="map"
        )
    return obstacles, vertices


def check_cells(bounds: Sequence[float], resolution_m: float, limits: BuildLimits) -> bool:
    """Whether the map is a city, checked before any polygon work with the planner's grid rule.

    Raises ``MapTooLargeError`` when it is too large for either kind.
    """
    checked = as_bounds(bounds)
    if limits.city is None or limits.max_cells is None:
        Grid.over(checked, resolution_m, limits.max_cells)
        return False
    grid = Grid.over(checked, resolution_m)
    if grid.rows * grid.cols <= limits.max_cells:
        return False
    limits.city.check(checked, resolution_m, limits.max_cells)
    return True
