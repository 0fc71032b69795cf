"""ASTM F3548 volumes <-> a map's local volumes: lon/lat, W84 altitudes, RFC 3339, all checked.

On the wire a volume is WGS84 lon/lat, W84 metres and RFC 3339 UTC; inside skyroute it is a
:class:`service.utm.Volume` in the map's local frame (metres through the map's
:class:`planner.LocalFrame`; a circle keeps its radius in metres), heights above the map's
ground (W84 altitude minus its ``ground_altitude_w84_m``) and UNIX seconds. Both directions
need a georeferenced map (GeoJSON, or a local map with an ``origin``). An intent's extents are
checked before anything is kept: every position on the map (within the margin), times and
altitudes given and in order, a polygon simple, at most :data:`MAX_VERTICES` vertices in all,
the first start at most ``max_ahead_s`` after now and no end already past.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import UTC, datetime

import numpy as np
import shapely
from pydantic import TypeAdapter

from planner import LocalFrame
from service.app.settings import Settings
from service.flows.convert import require_georeference
from service.flows.positions import lonlat_positions, outside_extent
from service.maps.cache import MapEntry
from service.problems.errors import DepartureTooFarError, TooManyVerticesError
from service.problems.intent_errors import InvalidVolumeError
from service.schemas import utm as wire
from service.utm import PRECISION_M, Circle, Volume, VolumeSettings

__all__ = [
    "MAX_INTENT_S",
    "MAX_VERTICES",
    "ExtentLimits",
    "area_of_interest",
    "time_json",
    "volume_settings",
    "volumes_from_wire",
    "wire_volume_json",
    "wire_volumes",
]

MAX_VERTICES = wire.MAX_VERTICES
_WIRE_VOLUMES = TypeAdapter(list[wire.Volume4D])
MAX_INTENT_S = 86_400.0  # an intent's volumes span at most a day (as a path's t does)


@dataclass(frozen=True)
class ExtentLimits:
    """What an intent's extents must keep to: the map's margin (metres), now and the bound ahead."""

    margin_m: float
    now_s: float
    max_ahead_s: float


def volume_settings(settings: Settings) -> VolumeSettings:
    """The volumes' uncertainties the service's settings give."""
    return VolumeSettings(
        position_uncertainty_m=settings.intent_position_uncertainty_m,
        vertical_uncertainty_m=settings.intent_vertical_uncertainty_m,
        time_uncertainty_s=settings.intent_time_uncertainty_s,
    )


def time_json(unix_s: float) -> dict[str, object]:
    """A UNIX time as the JSON of F3548's Time (microseconds, ``Z``).

    >>> time_json(1_800_001_800.25)
    {'value': '2027-01-15T08:30:00.250000Z', 'format': 'RFC3339'}
    """
    return {"value": _rfc3339_text(unix_s), "format": "RFC3339"}


def _rfc3339_text(unix_s: float) -> str:
    moment = datetime.fromtimestamp(unix_s, UTC).isoformat(timespec="microseconds")
    return moment.replace("+00:00", "Z")


def _unix(time: wire.Time | None, field: str) -> float:
    if time is None:
        raise InvalidVolumeError(
            "an intent's volume needs its time_start and time_end", field=field
        )
    return wire.parse_rfc3339(time.value).timestamp()


def _height(entry: MapEntry, altitude: wire.Altitude | None, field: str) -> float:
    if altitude is None:
        raise InvalidVolumeError(
            "an intent's volume needs its altitude_lower and altitude_upper", field=field
        )
    return altitude.value - entry.ground_altitude_w84_m


def _polygon(
    entry: MapEntry, frame: LocalFrame, polygon: wire.Polygon, field: str, margin_m: float
) -> tuple[tuple[float, float], ...]:
    lonlat = np.array([(p.lng, p.lat) for p in polygon.vertices], dtype=float)
    local = lonlat_positions(entry, frame, lonlat, margin_m, lambda j: f"{field}.vertices[{j}]")
    outline = tuple((float(x), float(y)) for x, y in local)
    ring = shapely.LinearRing(local)
    width_m = 2 * shapely.Polygon(ring).area / ring.length  # a sliver's width
    if len(set(outline)) != len(outline) or not ring.is_simple or width_m < PRECISION_M:
        raise InvalidVolumeError(
            "the polygon is not simple: its edges cross, a vertex repeats, or it is narrower "
            "than 1 cm (F3548: edges may not cross and vertices may not be duplicated)",
            field=field,
        )
    return outline


def _circle(
    entry: MapEntry, frame: LocalFrame, circle: wire.Circle, field: str, margin_m: float
) -> Circle:
    centre = np.array([(circle.center.lng, circle.center.lat)], dtype=float)
    x, y = lonlat_positions(entry, frame, centre, margin_m, lambda _: f"{field}.center")[0]
    radius = float(circle.radius.value)
    rim = np.array([(x - radius, y - radius), (x + radius, y + radius)])
    if outside_extent(entry, rim, margin_m).any():
        raise InvalidVolumeError(
            f"the circle of {radius:g} m reaches more than {margin_m:g} m outside the map",
            field=f"{field}.radius",
        )
    return Circle(float(x), float(y), radius)


def _outline(
    entry: MapEntry, frame: LocalFrame, shape: wire.Volume3D, field: str, margin_m: float
) -> tuple[tuple[tuple[float, float], ...], Circle | None]:
    """The volume's outline in local metres: a polygon's vertices, or a circle."""
    if shape.outline_polygon is not None:
        polygon = shape.outline_polygon
        return _polygon(entry, frame, polygon, f"{field}.volume.outline_polygon", margin_m), None
    assert shape.outline_circle is not None  # the schema asks for exactly one outline
    return (), _circle(
        entry, frame, shape.outline_circle, f"{field}.volume.outline_circle", margin_m
    )


def _volume(
    entry: MapEntry, frame: LocalFrame, item: wire.Volume4D, field: str, margin_m: float
) -> Volume:
    shape = item.volume
    outline, circle = _outline(entry, frame, shape, field, margin_m)
    lower = _height(entry, shape.altitude_lower, f"{field}.volume.altitude_lower")
    upper = _height(entry, shape.altitude_upper, f"{field}.volume.altitude_upper")
    if not lower < upper:
        raise InvalidVolumeError(
            "altitude_lower must be below altitude_upper", field=f"{field}.volume.altitude_lower"
        )
    start, end = (
        _unix(item.time_start, f"{field}.time_start"),
        _unix(item.time_end, f"{field}.time_end"),
    )
    if not start < end:
        raise InvalidVolumeError("time_start must be before time_end", field=f"{field}.time_start")
    return Volume(outline, circle, lower, upper, start, end)


def _check_bounds(volumes: Sequence[Volume], limits: ExtentLimits, field: str) -> None:
    vertices = sum(volume.vertex_count for volume in volumes)
    if vertices > MAX_VERTICES:
        raise TooManyVerticesError(
            "vertices in the intent's volumes", vertices, MAX_VERTICES, field=field
        )
    first = min(range(len(volumes)), key=lambda i: volumes[i].start_s)
    ahead = volumes[first].start_s - limits.now_s
    if ahead > limits.max_ahead_s:
        raise DepartureTooFarError(
            f"the intent starts {ahead:.3g} s from now, later than the {limits.max_ahead_s:g} s "
            "ahead the service accepts",
            field=f"{field}[{first}].time_start",
        )
    last = max(range(len(volumes)), key=lambda i: volumes[i].end_s)
    past = [i for i, volume in enumerate(volumes) if volume.end_s <= limits.now_s]
    if past:
        raise InvalidVolumeError(
            "a volume ends in the past (F3548: it may not)", field=f"{field}[{past[0]}].time_end"
        )
    if volumes[last].end_s - volumes[first].start_s > MAX_INTENT_S:
        raise InvalidVolumeError(
            f"the intent's volumes span more than {MAX_INTENT_S:g} s",
            field=f"{field}[{last}].time_end",
        )


def volumes_from_wire(
    entry: MapEntry, extents: Sequence[wire.Volume4D], limits: ExtentLimits, field: str = "extents"
) -> tuple[Volume, ...]:
    """An intent's extents as local volumes, each checked (the errors name ``field[i]...``)."""
    frame = require_georeference(entry, "extents", field)
    volumes = tuple(
        _volume(entry, frame, item, f"{field}[{i}]", limits.margin_m)
        for i, item in enumerate(extents)
    )
    _check_bounds(volumes, limits, field)
    return volumes


def _bound(value: float | None, default: float) -> float:
    return default if value is None else value


def area_of_interest(
    entry: MapEntry, item: wire.Volume4D, margin_m: float, field: str = "area_of_interest"
) -> Volume:
    """A query's volume: as an extent's, but without altitudes or times it is unbounded there."""
    frame = require_georeference(entry, "extents", field)
    shape = item.volume
    outline, circle = _outline(entry, frame, shape, field, margin_m)
    ground = entry.ground_altitude_w84_m
    lower = _bound(
        None if shape.altitude_lower is None else shape.altitude_lower.value - ground, -math.inf
    )
    upper = _bound(
        None if shape.altitude_upper is None else shape.altitude_upper.value - ground, math.inf
    )
    start = -math.inf if item.time_start is None else _unix(item.time_start, f"{field}.time_start")
    end = math.inf if item.time_end is None else _unix(item.time_end, f"{field}.time_end")
    if not (lower < upper and start < end):
        raise InvalidVolumeError("its altitudes or times are out of order", field=field)
    return Volume(outline, circle, lower, upper, start, end)


def _altitude(value_m: float) -> dict[str, object]:
    return {"value": value_m, "reference": "W84", "units": "M"}


def _wire_volume(
    volume: Volume, ground_m: float, lonlat: list[tuple[float, float]]
) -> dict[str, object]:
    """One volume's wire JSON; ``lonlat`` are its vertices (or its centre), already unprojected.

    Every field the model writes is here, defaults too: the JSON is the model's dump.
    """
    circle = polygon = None
    if volume.circle is not None:
        (lng, lat), radius = lonlat[0], volume.circle.radius_m
        circle = {"center": {"lng": lng, "lat": lat}, "radius": {"value": radius, "units": "M"}}
    else:
        polygon = {"vertices": [{"lng": lng, "lat": lat} for lng, lat in lonlat]}
    shape = {
        "outline_circle": circle,
        "outline_polygon": polygon,
        "altitude_lower": _altitude(volume.lower_m + ground_m),
        "altitude_upper": _altitude(volume.upper_m + ground_m),
    }
    return {
        "volume": shape,
        "time_start": time_json(volume.start_s),
        "time_end": time_json(volume.end_s),
    }


def _local_points(volume: Volume) -> list[tuple[float, float]]:
    return (
        [(volume.circle.x, volume.circle.y)] if volume.circle is not None else list(volume.outline)
    )


def wire_volume_json(entry: MapEntry, volumes: Sequence[Volume]) -> list[dict[str, object]] | None:
    """Local volumes as the JSON of F3548 Volume4D, unvalidated (None without a georeference).

    Every vertex is unprojected in one call. The answers that write their JSON themselves use
    this; :func:`wire_volumes` gives the models.
    """
    if entry.frame is None:
        return None
    if not volumes:
        return []
    points = [_local_points(volume) for volume in volumes]
    local = np.array([point for some in points for point in some], dtype=float)
    lon, lat = entry.frame.to_lonlat(local[:, 0], local[:, 1])
    lonlat = list(zip(np.asarray(lon).tolist(), np.asarray(lat).tolist(), strict=True))
    ends = np.cumsum([len(some) for some in points]).tolist()
    ground = entry.ground_altitude_w84_m
    return [
        _wire_volume(volume, ground, lonlat[end - len(some) : end])
        for volume, some, end in zip(volumes, points, ends, strict=True)
    ]


def wire_volumes(entry: MapEntry, volumes: Sequence[Volume]) -> list[wire.Volume4D] | None:
    """Local volumes as F3548 Volume4D (None on a map without a georeference)."""
    wired = wire_volume_json(entry, volumes)
    # one validation of them all: a model built at a time costs pydantic's call each
    return None if wired is None else _WIRE_VOLUMES.validate_python(wired)
