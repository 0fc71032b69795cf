"""A map's zone-file zones as its summary shows them: in the map's frame, periods in UTC.

A local map's zones are in its metres; a GeoJSON map's in lon/lat, as the map's own
features are (a circle's centre too; its radius stays in metres). A circle is said as its
centre and radius only (its 64-sided outline would be 65 positions an answer, from one
published position and a radius). A period's open end is null.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from datetime import UTC, datetime

import numpy as np
import shapely

from planner import ActivePeriod, LocalFrame
from service.maps.cache import MapEntry
from service.maps.zone_parts import FileZone
from service.schemas import FileZoneOut
from service.schemas.zone_files import ZoneCircleOut, ZonePeriodOut

__all__ = ["file_zones_out", "instant_text"]

_ToFrame = Callable[[np.ndarray], np.ndarray]  # N x 2 local metres -> N x 2 in the map's frame


def instant_text(unix_s: float) -> str | None:
    """UNIX seconds as an RFC 3339 instant in UTC; an endless end (an infinity) as None.

    >>> instant_text(1_800_000_030.0), instant_text(-math.inf)
    ('2027-01-15T08:00:30Z', None)
    """
    if not math.isfinite(unix_s):
        return None
    return datetime.fromtimestamp(unix_s, UTC).isoformat().replace("+00:00", "Z")


def _to_frame(entry: MapEntry) -> _ToFrame:
    frame = entry.frame
    if not entry.geographic or frame is None:
        return lambda coords: coords
    return lambda coords: _lonlat(frame, coords)


def _lonlat(frame: LocalFrame, coords: np.ndarray) -> np.ndarray:
    lon, lat = frame.to_lonlat(coords[:, 0], coords[:, 1])
    return np.column_stack([lon, lat])


def _polygons(geometry: shapely.Geometry, to_frame: _ToFrame) -> list[list[list[list[float]]]]:
    """Each polygon of ``geometry``: its exterior ring, then its holes, as positions."""
    return [
        [to_frame(shapely.get_coordinates(ring)).tolist() for ring in shapely.get_rings(part)]
        for part in shapely.get_parts(geometry)
        if isinstance(part, shapely.Polygon)
    ]


def _period(period: ActivePeriod) -> ZonePeriodOut:
    return ZonePeriodOut(start=instant_text(period.start_s), end=instant_text(period.end_s))


def _zone_out(read: FileZone, to_frame: _ToFrame) -> FileZoneOut:
    zone = read.zone
    circle = None
    if zone.circle is not None:
        ((x, y),) = to_frame(np.array([[zone.circle.x_m, zone.circle.y_m]]))
        circle = ZoneCircleOut(center=(float(x), float(y)), radius_m=zone.circle.radius_m)
    return FileZoneOut(
        id=zone.id,
        name=read.name,
        file=read.file,
        restriction=read.restriction,
        weight=zone.weight if zone.is_soft else None,
        floor_m=zone.base_m,
        ceiling_m=zone.top_m if math.isfinite(zone.top_m) else None,
        active=[_period(p) for p in zone.active] or None,
        circle=circle,
        polygons=_polygons(zone.geometry, to_frame) if circle is None else None,
    )


def file_zones_out(entry: MapEntry) -> list[FileZoneOut]:
    """The zones read from ``entry``'s zone files, in its frame, in the order they were read."""
    to_frame = _to_frame(entry)
    return [_zone_out(zone, to_frame) for zone in entry.file_zones]
