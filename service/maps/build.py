"""Map building: a request's map (local or GeoJSON) into polygons, extent, grid and fields.

A map becomes a :class:`~service.maps.cache.MapEntry` (a grid map, or a city past
``max_cells``) within its :class:`~service.maps.limits.BuildLimits`, checked first.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely

from planner import (
    CityMap,
    HeightRule,
    InvalidMapError,
    LocalFrame,
    MapTooComplexError,
    MapTooLargeError,
    Obstacle,
    PlanningMap,
    as_bounds,
    build_map,
    obstacles_from_geojson,
)
from service.maps.cache import MapEntry
from service.maps.limits import (
    BuildLimits,
    MapModel,
    check_cells,
    check_counts,
    map_counts,
    obstacle_features,
)
from service.maps.obstacle_columns import ObstacleColumns, obstacle_columns, obstacles_of
from service.maps.zone_files import read_zone_files, zone_file_counts
from service.problems.callers_terms import extent_text, lonlat_text, restate_build
from service.schemas import (
    Feature,
    GeoJSONMap,
    LocalMap,
    MultiPolygonGeometry,
    PolygonGeometry,
)

__all__ = ["PreparedLocalMap", "PreparedMap", "build_entry", "prepare"]


def _build(
    obstacles: list[Obstacle],
    bounds: Sequence[float],
    resolution_m: float,
    limits: BuildLimits,
    counts: tuple[int, int],
) -> PlanningMap | CityMap:
    """A city map when the grid is past ``max_cells`` (and cities are on), else the grid map.

    A city keeps its obstacles' heights as a grid map does (a plan at a level there flies round
    what reaches it: :func:`planner.plan_city_at_level`).

    ``counts`` (obstacles, vertices) are checked against the grid map's limits here.
    """
    if check_cells(bounds, resolution_m, limits):
        assert limits.city is not None  # _check_cells says city only when cities are on
        return limits.city.build(obstacles, as_bounds(bounds), resolution_m, limits.deadline)
    check_counts(counts, limits)
    return build_map(
        obstacles,
        bounds=bounds,
        resolution=resolution_m,
        max_cells=limits.max_cells,
        max_edge_cells=limits.max_edge_cells,
        deadline=limits.deadline,
    )


@dataclass(frozen=True)
class PreparedLocalMap:
    """A local map ready to build: its model without obstacles, and its obstacles as columns.

    :func:`prepare` makes it; the caller may then drop the model (see
    :mod:`service.maps.obstacle_columns`).
    """

    shell: LocalMap
    columns: ObstacleColumns


PreparedMap = PreparedLocalMap | GeoJSONMap


def prepare(map_in: MapModel) -> PreparedMap:
    """The map as :func:`build_entry` reads it; a GeoJSON map as it is."""
    if isinstance(map_in, LocalMap):
        return PreparedLocalMap(
            map_in.model_copy(update={"obstacles": []}), obstacle_columns(map_in)
        )
    return map_in


def _build_local(
    prepared: PreparedLocalMap, map_id: str, document: bytes, limits: BuildLimits
) -> MapEntry:
    map_in, columns = prepared.shell, prepared.columns
    is_city = check_cells(map_in.bounds, map_in.resolution_m, limits)
    frame = LocalFrame(map_in.origin.lon, map_in.origin.lat) if map_in.origin else None
    zones = read_zone_files(
        map_in.zone_files or (), frame, map_in.ground_amsl_m, limits.zone_weights
    )
    zones = zones.without_soft() if is_city else zones
    default_top = map_in.default_height_m or math.inf
    obstacles = obstacles_of(columns, default_top) + list(zones.obstacles)
    if limits.deadline is not None:
        limits.deadline.check("map polygons")
    zone_count, zone_vertices = zone_file_counts(map_in.zone_files)
    counts = (len(columns.counts) + zone_count, columns.vertex_count + zone_vertices)
    city = _build(obstacles, map_in.bounds, map_in.resolution_m, limits, counts)
    ground = map_in.ground_altitude_w84_m or 0.0
    return MapEntry(
        map_id,
        city,
        frame,
        False,
        document,
        len(obstacles),
        counts[1],
        ignored=zones.ignored,
        ground_altitude_w84_m=ground,
        file_zones=zones.zones,
    )


def _feature_dict(index: int, feature: Feature) -> dict[str, Any]:
    """A kept feature as the planner reads it, named by its id or its index in the request."""
    properties = feature.properties or {}
    name = feature.id if feature.id is not None else properties.get("@id", properties.get("id"))
    geometry = feature.geometry
    coordinates: list[Any]
    if isinstance(geometry, PolygonGeometry):
        coordinates = [[p[:2] for p in ring] for ring in geometry.coordinates]
    elif isinstance(geometry, MultiPolygonGeometry):
        coordinates = [[[p[:2] for p in ring] for ring in poly] for poly in geometry.coordinates]
    else:  # _obstacle_features keeps polygonal features only
        raise InvalidMapError(f"feature {index} is not a polygon", obstacle_id=str(index))
    obstacle_id = str(name) if name not in (None, "") else str(index)
    _check_antimeridian(geometry, obstacle_id)
    kept = {tag: properties[tag] for tag in _KEPT_TAGS if tag in properties}
    return {
        "type": "Feature",
        "id": obstacle_id,
        "properties": {"kind": properties.get("kind"), **kept},
        "geometry": {"type": geometry.type, "coordinates": coordinates},
    }


_KEPT_TAGS = (
    "height",
    "building:levels",
    "min_height",
    "building:min_level",
    "floor_m",
    "ceiling_m",
    "active",
    "weight",
)


def _check_antimeridian(geometry: PolygonGeometry | MultiPolygonGeometry, name: str) -> None:
    """Refuse a ring with a step of more than 180 degrees of longitude (RFC 7946, 3.1.9)."""
    polygons = (
        [geometry.coordinates] if isinstance(geometry, PolygonGeometry) else geometry.coordinates
    )
    for polygon in polygons:
        for ring in polygon:
            lon = np.array([p[0] for p in ring])
            if len(lon) > 1 and np.abs(np.diff(lon)).max() > 180:
                raise InvalidMapError(
                    f"obstacle {name!r} crosses the antimeridian (a step of more than 180 degrees "
                    "of longitude): split it at 180 degrees into two polygons (RFC 7946, 3.1.9)",
                    obstacle_id=name,
                )


def _local_box(frame: LocalFrame, bbox: Sequence[float]) -> tuple[float, float, float, float]:
    """The local extent of a lon/lat box (corners and edge midpoints)."""
    min_lon, min_lat, max_lon, max_lat = bbox
    mid_lon, mid_lat = 0.5 * (min_lon + max_lon), 0.5 * (min_lat + max_lat)
    lon = np.array([min_lon, mid_lon, max_lon, min_lon, max_lon, min_lon, mid_lon, max_lon])
    lat = np.array([min_lat, min_lat, min_lat, mid_lat, mid_lat, max_lat, max_lat, max_lat])
    x, y = frame.to_local(lon, lat)
    return float(np.min(x)), float(np.min(y)), float(np.max(x)), float(np.max(y))


def _build_geojson(
    map_in: GeoJSONMap, map_id: str, document: bytes, limits: BuildLimits
) -> MapEntry:
    kept = obstacle_features(map_in)
    collection = {"type": "FeatureCollection", "features": [_feature_dict(*k) for k in kept]}
    frame = LocalFrame.centred_on(map_in.bbox) if map_in.bbox is not None else None
    default = HeightRule()
    rule = HeightRule(
        map_in.level_height_m or default.level_height_m,
        map_in.default_height_m or default.default_height_m,
    )
    obstacles, frame = obstacles_from_geojson(collection, frame, heights=rule)
    zones = read_zone_files(
        map_in.zone_files or (), frame, map_in.ground_amsl_m, limits.zone_weights
    )
    if map_in.bbox is not None:
        bounds = _local_box(frame, map_in.bbox)
    else:
        min_x, min_y, max_x, max_y = shapely.total_bounds([o.geometry for o in obstacles])
        margin = map_in.margin_m
        bounds = (min_x - margin, min_y - margin, max_x + margin, max_y + margin)
    if not np.isfinite(bounds).all():
        raise InvalidMapError("the map's extent cannot be projected to a local frame")
    counts = map_counts(map_in)
    try:
        if check_cells(bounds, map_in.resolution_m, limits):
            zones = zones.without_soft()
        obstacles += zones.obstacles  # zones do not widen the extent
        city = _build(obstacles, bounds, map_in.resolution_m, limits, counts)
    except (MapTooLargeError, MapTooComplexError) as error:  # say the extent in lon/lat
        local = as_bounds(bounds)
        extent = lonlat_text(map_in.bbox) if map_in.bbox else extent_text(frame, True, local)
        raise restate_build(error, extent, local) from None
    ground = map_in.ground_altitude_w84_m or 0.0
    return MapEntry(
        map_id,
        city,
        frame,
        True,
        document,
        len(obstacles),
        counts[1],
        ignored=zones.ignored,
        ground_altitude_w84_m=ground,
        file_zones=zones.zones,
    )


def build_entry(
    map_in: MapModel | PreparedMap, map_id: str, document: bytes, limits: BuildLimits
) -> MapEntry:
    """Build the grid and fields of a map (the expensive step the cache saves).

    ``map_in`` is the request's model, or what :func:`prepare` made of it (the model dropped).
    The grid size is checked before any polygon is touched, the edges' work before any cell.
    """
    if isinstance(map_in, LocalMap):
        map_in = prepare(map_in)
    if isinstance(map_in, PreparedLocalMap):
        return _build_local(map_in, map_id, document, limits)
    return _build_geojson(map_in, map_id, document, limits)
