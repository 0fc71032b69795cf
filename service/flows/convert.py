"""The schema <-> planner mapping, both ways: points, settings, metrics and waypoints.

Points in the request's frame become local metres; the request's vehicle and planner settings
become the planner's config objects; plan results become response models in the request's
frame. Building maps is :mod:`service.app.registry`, their answer :mod:`service.flows.map_summary`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from planner import (
    AltitudeConfig,
    APFConfig,
    LevelConfig,
    LocalFrame,
    PlannerConfig,
    PlanResult,
    Separation,
    TimedPath,
    UAVConfig,
    ZoneTerms,
)
from service.maps.cache import MapEntry
from service.problems.errors import GeoreferenceNeededError
from service.schemas import (
    PlanMetrics,
    PlannerSettings,
    PlanUAVSettings,
    SeparationOut,
    UAVSettings,
    Waypoint,
    Waypoint3D,
)

__all__ = [
    "altitude_config",
    "endpoint_to_local",
    "flat_cruise_m",
    "from_local",
    "heights_of",
    "lonlat_of",
    "metrics_out",
    "path_3d",
    "separations_out",
    "planner_config",
    "require_georeference",
    "to_local",
    "uav_config",
    "waypoints_3d",
    "waypoints_out",
    "zone_terms",
]


def to_local(entry: MapEntry, point: Sequence[float]) -> tuple[float, float]:
    """A request point (in the map's frame) in local metres."""
    if not entry.geographic or entry.frame is None:
        return float(point[0]), float(point[1])
    x, y = entry.frame.to_local(np.asarray(float(point[0])), np.asarray(float(point[1])))
    return float(x), float(y)


def endpoint_to_local(entry: MapEntry, point: Sequence[float]) -> tuple[float, ...]:
    """A start or goal in local metres: ``(x, y)``, or ``(x, y, z)`` with its height kept."""
    return (*to_local(entry, point), *(float(z) for z in point[2:3]))


def from_local(entry: MapEntry, points: np.ndarray) -> np.ndarray:
    """Local points (N x 2, metres) in the map's frame: lon/lat for GeoJSON maps."""
    if not entry.geographic or entry.frame is None or len(points) == 0:
        return np.asarray(points, dtype=float)
    lon, lat = entry.frame.to_lonlat(points[:, 0], points[:, 1])
    return np.column_stack([lon, lat])


_NEEDS_LONLAT = {
    "geojson": "GeoJSON output is WGS84 lon/lat (RFC 7946)",
    "qgc_plan": "a QGroundControl mission is in lat/lon",
    "wpl": "a QGC WPL 110 mission is in lat/lon",
    "extents": "ASTM F3548 volumes are in WGS84 lon/lat",
}


def require_georeference(
    entry: MapEntry, format: str = "qgc_plan", field: str = "format"
) -> LocalFrame:
    """The map's lon/lat frame, or the error that says ``format`` (at ``field``) needs one."""
    if entry.frame is None:
        why = _NEEDS_LONLAT.get(format, "this format needs lon/lat")
        raise GeoreferenceNeededError(
            f"{why}, and this local map has no georeference: give it an 'origin' {{lon, lat}} "
            "(the lon/lat of its (0, 0)), or send the map as GeoJSON",
            field=field,
        )
    return entry.frame


def lonlat_of(entry: MapEntry, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Longitudes and latitudes of local points, for mission formats."""
    lon, lat = require_georeference(entry).to_lonlat(points[:, 0], points[:, 1])
    return np.asarray(lon, dtype=float), np.asarray(lat, dtype=float)


def uav_config(uav: UAVSettings, altitude: AltitudeConfig | None = None) -> UAVConfig:
    """The planner's vehicle (at a level with ``altitude``, else flat)."""
    return UAVConfig(
        radius_m=uav.radius_m,
        speed_mps=uav.speed_mps,
        safety_distance_m=uav.safety_distance_m,
        can_hover=uav.can_hover,
        altitude=altitude,
    )


def altitude_config(uav: UAVSettings, at_level: bool) -> AltitudeConfig | None:
    """The vertical envelope a plan flies in: the request's, else (``at_level``) the default.

    The default envelope prefers ``cruise_altitude_m`` held within its band; neither given
    nor ``at_level`` (a map without heights, endpoints on the ground): None, a flat plan.
    """
    given = uav.altitude if isinstance(uav, PlanUAVSettings) else None
    if given is not None:
        return AltitudeConfig(
            min_m=given.min_m,
            max_m=given.max_m,
            cruise_m=given.cruise_m,
            climb_mps=given.climb_mps,
            descent_mps=given.descent_mps,
            vertical_clearance_m=given.vertical_clearance_m,
        )
    if not at_level:
        return None
    band = AltitudeConfig()
    return AltitudeConfig(cruise_m=min(max(uav.cruise_altitude_m, band.min_m), band.max_m))


def flat_cruise_m(uav: UAVSettings) -> float:
    """The height a flat plan is written at: the envelope's preferred cruise, else the setting."""
    given = altitude_config(uav, at_level=False)
    return given.preferred_cruise_m if given is not None else float(uav.cruise_altitude_m)


def zone_terms(
    departure_at: float | None, authorizations: Sequence[str], now_s: float
) -> ZoneTerms:
    """A request's zone terms: its departure (UNIX seconds; None: ``now_s``), its authorisations.

    >>> zone_terms(None, ["R1"], 100.0)
    ZoneTerms(departure_unix_s=100.0, authorizations=frozenset({'R1'}))
    """
    departure = departure_at if departure_at is not None else now_s
    return ZoneTerms(float(departure), frozenset(authorizations))


def planner_config(settings: PlannerSettings, deadline_s: float) -> PlannerConfig:
    """The planner's tuning, with the deadline left for this plan."""
    apf = APFConfig(
        attraction_gain=settings.attraction_gain,
        repulsion_gain=settings.repulsion_gain,
        danger_distance_m=settings.danger_distance_m,
    )
    return PlannerConfig(
        apf=apf,
        potential_weight=settings.potential_weight,
        danger_band_weight=settings.danger_band_weight,
        shortcut_cap_m=settings.shortcut_cap_m,
        smoothing=settings.smoothing,
        local_detours=settings.local_detours,
        margin_keep=settings.margin_keep,
        deadline_s=deadline_s,
        levels=LevelConfig(climb_weight=settings.climb_weight),
    )


def _finite_or_none(value: float | None) -> float | None:
    return value if value is not None and math.isfinite(value) else None


def separations_out(found: Sequence[Separation]) -> list[SeparationOut]:
    """The planner's closest approach to each moving obstacle, as response models.

    Tracks of one name (the discs of an intent's volumes) are one obstacle: the closest kept,
    in the order of their first track.
    """
    closest: dict[str, Separation] = {}
    for s in found:
        kept = closest.setdefault(s.obstacle_id, s)
        if s.distance_m < kept.distance_m:
            closest[s.obstacle_id] = s
    return [
        SeparationOut(obstacle_id=s.obstacle_id, distance_m=s.distance_m, time_s=s.time_s)
        for s in closest.values()
    ]


def metrics_out(result: PlanResult, flat_cruise_m: float | None = None) -> PlanMetrics:
    """A plan's metrics as the response model (infinite distances become null).

    A plan that stops short of the goal (``apf`` in a local minimum) has no arrival: its
    ``arrival_s`` is null, and its length and flight time are those of the part it flew. A
    plan at a level gives its level, climb and descent; a flat one ``flat_cruise_m``.
    """
    metrics, level = result.metrics, result.level
    return PlanMetrics(
        length_m=metrics.length_m,
        min_clearance_m=_finite_or_none(metrics.min_clearance_m),
        mean_clearance_m=_finite_or_none(metrics.mean_clearance_m),
        danger_share=metrics.danger_share,
        soft_zone_length_m=metrics.soft_zone_length_m,
        weighted_length_m=metrics.weighted_length_m,
        waypoint_count=metrics.waypoint_count,
        max_turn_deg=metrics.max_turn_deg,
        flight_time_s=metrics.flight_time_s,
        planning_ms=metrics.planning_ms,
        expanded_nodes=metrics.expanded_nodes,
        detours_tried=metrics.detours_tried,
        detours_kept=metrics.detours_kept,
        min_separation_m=_finite_or_none(metrics.min_separation_m),
        separations=separations_out(metrics.separations),
        wait_s=metrics.wait_s,
        arrival_s=_finite_or_none(metrics.arrival_s) if result.reached else None,
        zone_wait_s=metrics.zone_wait_s,
        cruise_m=level.cruise_m if level is not None else flat_cruise_m,
        climb_m=level.climb_m if level is not None else None,
        descent_m=level.descent_m if level is not None else None,
        min_clearance_horizontal_m=(
            None if level is None else _finite_or_none(level.clearance_horizontal_m)
        ),
        clearance_3d_m=None if level is None else _finite_or_none(metrics.min_clearance_m),
        nearest_obstacle=None if level is None else level.nearest,
    )


def heights_of(result: PlanResult, flat_cruise_m: float) -> np.ndarray:
    """The height of each waypoint: the plan's profile, else ``flat_cruise_m`` throughout."""
    if result.level is not None:
        return result.level.heights_m
    return np.full(len(result.path.points), float(flat_cruise_m))


def waypoints_out(entry: MapEntry, path: TimedPath) -> list[Waypoint]:
    """A timed path's waypoints with their times, in the map's frame."""
    coords = from_local(entry, path.points)
    return [
        Waypoint(x=float(x), y=float(y), t=float(t))
        for (x, y), t in zip(coords.tolist(), path.times_s.tolist(), strict=True)
    ]


def waypoints_3d(entry: MapEntry, result: PlanResult, flat_cruise_m: float) -> list[Waypoint3D]:
    """A plan's waypoints with their heights (:func:`heights_of`) and times, in the map's frame."""
    return path_3d(entry, result.path, heights_of(result, flat_cruise_m))


def path_3d(entry: MapEntry, path: TimedPath, heights_m: np.ndarray) -> list[Waypoint3D]:
    """A timed path's waypoints with the height of each (metres) and times, in the map's frame."""
    coords = from_local(entry, path.points)
    return [
        Waypoint3D(x=float(x), y=float(y), z=float(z), t=float(t))
        for (x, y), z, t in zip(
            coords.tolist(), heights_m.tolist(), path.times_s.tolist(), strict=True
        )
    ]
