"""The geofence of a plan's ``.plan``: the hard zones that touch its flight, and the map's extent.

A no-fly zone is fenced when the plan passes within ``near_m`` of it while it holds (its
periods on the flight's clock), at heights that reach it (a plan at a level; a flat plan meets
every zone near, walls as it planned them), and the flight does not hold its authorisation
(:func:`planner.zones_near_flight`). A ground station's fence has no height and no hours, so a
zone the path crosses in plan view (flown over or under, or through outside its hours) is left
out: fenced, it would stop the flight it let through. A zone published as a circle is a circle
fence (the published circle, inside the polygon the plan kept clear of); every other zone is a
polygon fence per part, its outer ring only (a hole is fenced with the rest). The map's extent
is the one inclusion fence.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely

from planner import CityMap, Obstacle, PlanResult, ZoneClearance, ZoneTerms, zones_near_flight
from service.exports.geofence import CircleFence, qgc_geofence
from service.flows import convert
from service.maps.cache import MapEntry

__all__ = ["FenceTerms", "plan_geofence"]


@dataclass(frozen=True)
class FenceTerms:
    """Which zones touch a flight: its zone terms, how near (m), the vertical clearance (m)."""

    zones: ZoneTerms
    near_m: float
    vertical_clearance_m: float


def plan_geofence(entry: MapEntry, result: PlanResult, terms: FenceTerms) -> dict[str, Any]:
    """The ``.plan``'s ``geoFence`` (:func:`service.exports.geofence.qgc_geofence`) of a plan.

    ``entry`` must be georeferenced (the ``.plan`` format is refused before planning if not).
    """
    city = entry.city
    world = city if isinstance(city, CityMap) else city.world  # both index their obstacles
    obstacles, tree = world.obstacles, world.tree
    clearance = ZoneClearance(terms.near_m, terms.vertical_clearance_m)
    touched = zones_near_flight(obstacles, tree, result, terms.zones, clearance)
    points = result.path.points
    path = shapely.LineString(points) if len(points) > 1 else shapely.Point(points[0])
    rings: list[np.ndarray] = []
    circles: list[CircleFence] = []
    for index in touched:
        zone = obstacles[index]
        if zone.circle is not None:
            circles += _circle_fence(entry, zone, path)
        else:
            rings += _polygon_fences(entry, zone, path)
    return qgc_geofence(rings, circles, inclusion=_extent(entry))


def _circle_fence(entry: MapEntry, zone: Obstacle, path: shapely.Geometry) -> list[CircleFence]:
    circle = zone.circle
    assert circle is not None
    centre = shapely.Point(circle.x_m, circle.y_m)
    if centre.distance(path) <= circle.radius_m:  # crossed in plan view
        return []
    lon, lat = convert.lonlat_of(entry, np.array([[circle.x_m, circle.y_m]]))
    return [CircleFence(float(lon[0]), float(lat[0]), circle.radius_m)]


def _polygon_fences(entry: MapEntry, zone: Obstacle, path: shapely.Geometry) -> list[np.ndarray]:
    fences = []
    for part in shapely.get_parts(zone.geometry):
        if not isinstance(part, shapely.Polygon) or part.is_empty:
            continue
        outline = shapely.Polygon(part.exterior)
        if outline.intersects(path):  # crossed in plan view
            continue
        lon, lat = convert.lonlat_of(entry, np.asarray(part.exterior.coords))
        fences.append(np.column_stack([lon, lat]))
    return fences


def _extent(entry: MapEntry) -> np.ndarray:
    """The map's extent as a lon/lat ring (its local corners, converted)."""
    box = entry.bounds
    corners = np.array(
        [
            [box.min_x, box.min_y],
            [box.max_x, box.min_y],
            [box.max_x, box.max_y],
            [box.min_x, box.max_y],
        ]
    )
    lon, lat = convert.lonlat_of(entry, corners)
    return np.column_stack([lon, lat])
