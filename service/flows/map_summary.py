"""What a map answer says of a registered map: its frame, grid, counts and zone files' zones."""

from __future__ import annotations

from planner import CityMap, Grid
from service.flows.zone_views import file_zones_out
from service.maps.cache import MapEntry
from service.schemas import GeoPoint, GridInfo, IgnoredZone, MapSummary

__all__ = ["map_summary"]


def map_summary(entry: MapEntry, map_id: str | None = None) -> MapSummary:
    """What was built from a map."""
    world_bounds = entry.bounds
    grid = _grid_of(entry)
    origin = GeoPoint(lon=entry.frame.lon, lat=entry.frame.lat) if entry.frame else None
    return MapSummary(
        map_id=map_id or entry.map_id,
        frame="wgs84" if entry.geographic else "local",
        bounds_m=(world_bounds.min_x, world_bounds.min_y, world_bounds.max_x, world_bounds.max_y),
        origin=origin,
        grid=grid,
        obstacle_count=entry.obstacle_count,
        heights=entry.has_heights,
        vertex_count=entry.vertex_count,
        build_ms=entry.city.build_ms,
        ignored=[
            IgnoredZone(file=i.file, identifier=i.identifier, reason=i.reason)
            for i in entry.ignored
        ],
        file_zones=file_zones_out(entry),
        kind="city" if entry.is_city else "grid",
    )


def _grid_of(entry: MapEntry) -> GridInfo:
    """The map's grid: a city's at its resolution over its whole extent (never built whole)."""
    city = entry.city
    if isinstance(city, CityMap):
        grid = Grid.over(city.bounds, city.resolution_m)
    else:
        grid = city.grid
    return GridInfo(rows=grid.rows, cols=grid.cols, resolution_m=grid.resolution_m)
