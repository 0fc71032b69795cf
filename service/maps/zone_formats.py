"""The two zone file formats read zone by zone with the ``uas-standards`` types: ED-318, ED-269.

Each zone is parsed with its standard's types (``uas_standards.eurocae_ed318.UASZone`` and its
geometry's type, ``uas_standards.eurocae_ed269.UASZoneVersion``); one that does not parse, or that
:mod:`service.maps.zone_parts` leaves out, is named with its reason and the rest are read.
ED-318 gives each geometry its ``layer`` (limits, references, unit), a circle as a ``Point``
with ``extent: {subType: Circle, radius}`` and periods as ``limitedApplicability``; ED-269 gives
a zone's volumes in ``geometry`` (``horizontalProjection``: a ``Polygon`` or a ``Circle`` with a
``center`` [lon, lat] and a ``radius``) and periods as ``applicability`` (``permanent: YES``
holds always). Coordinates are [lon, lat] in both, as in GeoJSON.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import shapely
from implicitdict import ImplicitDict
from uas_standards import eurocae_ed269 as ed269
from uas_standards import eurocae_ed318 as ed318

from planner import ActivePeriod
from service.maps.zone_parts import (
    FileZone,
    Ignored,
    Limit,
    Restriction,
    Volume,
    ZoneNotReadError,
    ZoneReading,
    circle_outline,
    height_band,
    period_of,
    polygon_outline,
    restricted,
    zone_obstacles,
)

__all__ = ["ZonesRead", "read_ed269", "read_ed318"]

ZonesRead = tuple[list[FileZone], list[Ignored]]


@dataclass(frozen=True)
class _Zone:
    """One zone as read: identifier, volumes, periods, restriction, a schedule seen, name."""

    identifier: str
    volumes: list[Volume]
    active: tuple[ActivePeriod, ...]
    restriction: Restriction
    has_schedule: bool
    name: str | None = None


@dataclass(frozen=True)
class _Format:
    """A format: its name, how a zone is parsed with its types, and how a parsed one is read."""

    name: str
    parse: Callable[[Any], Any]
    read: Callable[[Any, ZoneReading], _Zone]
    properties: Callable[[Any], Any]  # where a raw zone keeps its identifier


def _name(raw: Any, fallback: str) -> str:
    if isinstance(raw, Mapping):
        identifier = raw.get("identifier")
        if isinstance(identifier, str) and identifier:
            return identifier
    return fallback


def _read(features: Sequence[Any], reading: ZoneReading, fmt: _Format) -> ZonesRead:
    zones: list[FileZone] = []
    ignored: list[Ignored] = []
    for index, raw in enumerate(features):
        name = _name(fmt.properties(raw), f"feature {index}")
        try:
            parsed = fmt.parse(raw)
        except (ValueError, TypeError, KeyError, AttributeError) as error:  # implicitdict's
            ignored.append(Ignored(reading.file, name, f"not an {fmt.name} UAS zone: {error}"))
            continue
        try:
            zone = fmt.read(parsed, reading)
        except ZoneNotReadError as left_out:
            ignored.append(Ignored(reading.file, name, left_out.reason))
            continue
        obstacles = zone_obstacles(zone.identifier, zone.volumes, zone.active, zone.restriction)
        kind = zone.restriction.name
        zones += [FileZone(obstacle, reading.file, zone.name, kind) for obstacle in obstacles]
        if zone.has_schedule:
            reason = "its daily schedule is not read: the zone holds throughout its period"
            ignored.append(Ignored(reading.file, zone.identifier, reason))
    return zones, ignored


def _periods(periods: Sequence[Any]) -> tuple[tuple[ActivePeriod, ...], bool]:
    """Periods with ``startDateTime``, ``endDateTime`` and ``schedule`` (both standards)."""
    read = tuple(
        period_of(
            p.startDateTime.datetime if p.startDateTime else None,
            p.endDateTime.datetime if p.endDateTime else None,
        )
        for p in periods
    )
    return read, any(p.schedule for p in periods)


_ED318_AREAS: dict[str, type] = {
    "Point": ed318.Point,  # a circle, with its extent
    "Polygon": ed318.Polygon,
    "MultiPolygon": ed318.MultiPolygon,
}


def _parse_ed318(raw: Any) -> tuple[ed318.UASZone | None, Any]:
    """A feature's zone and geometry, each parsed with its own ED-318 type.

    Not as one ``ed318.Feature``: uas-standards 4.4 parses its geometry union as a ``Point``
    only and its ``id`` as an ``int`` only, so Polygons and string ids would not parse.
    """
    properties, geometry = raw.get("properties"), raw.get("geometry")
    zone = ImplicitDict.parse(properties, ed318.UASZone) if properties is not None else None
    kind = geometry.get("type") if isinstance(geometry, Mapping) else None
    area = _ED318_AREAS.get(kind) if isinstance(kind, str) else None
    return zone, (ImplicitDict.parse(geometry, area) if area is not None else geometry)


def _ed318_zone(parsed: tuple[ed318.UASZone | None, Any], reading: ZoneReading) -> _Zone:
    zone, geometry = parsed
    if zone is None:
        raise ZoneNotReadError("a feature without UAS zone properties")
    restriction = restricted(zone.type.value, zone.identifier, reading.weights)
    active, schedule = _periods(zone.limitedApplicability or [])
    volume = _ed318_volume(geometry, reading)
    name = next((text.text for text in zone.name or () if text.text), None)
    return _Zone(zone.identifier, [volume], active, restriction, schedule, name)


def _ed318_volume(geometry: Any, reading: ZoneReading) -> Volume:
    circle = None
    if isinstance(geometry, ed318.Point):
        if geometry.extent is None:
            raise ZoneNotReadError("its geometry is a Point without a circle extent")
        outline, circle = circle_outline(
            geometry.coordinates, geometry.extent.radius, reading.frame
        )
    elif isinstance(geometry, ed318.Polygon):
        outline = polygon_outline(geometry.coordinates, reading.frame)
    elif isinstance(geometry, ed318.MultiPolygon):
        parts = [polygon_outline(rings, reading.frame) for rings in geometry.coordinates]
        outline = shapely.union_all(parts)
    else:
        kind = geometry.get("type") if isinstance(geometry, Mapping) else None
        raise ZoneNotReadError(
            f"its geometry ({kind}) is no area: a Polygon, a MultiPolygon or a circle"
        )
    layer = geometry.layer
    if layer is None:  # no limits published: from the ground up, without end
        return Volume(outline, (0.0, math.inf), circle)
    in_feet = layer.uom.value == "ft"
    lower = Limit(layer.lower, layer.lowerReference.value, in_feet)
    upper = Limit(layer.upper, layer.upperReference.value, in_feet)
    return Volume(outline, height_band(lower, upper, reading), circle)


def _ed269_zone(zone: ed269.UASZoneVersion, reading: ZoneReading) -> _Zone:
    restriction = restricted(zone.restriction.value, zone.identifier, reading.weights)
    permanent = any(p.permanent.value == "YES" for p in zone.applicability)
    active, schedule = ((), False) if permanent else _periods(zone.applicability)
    volumes = [_ed269_volume(volume, reading) for volume in zone.geometry]
    if not volumes:
        raise ZoneNotReadError("a zone without a volume")
    return _Zone(zone.identifier, volumes, active, restriction, schedule, zone.name or None)


def _ed269_volume(volume: ed269.UASZoneAirspaceVolume, reading: ZoneReading) -> Volume:
    projection = volume.horizontalProjection
    circle = None
    if projection.type.value == "Circle":
        if projection.center is None or projection.radius is None:
            raise ZoneNotReadError("a Circle without its center or radius")
        outline, circle = circle_outline(projection.center, projection.radius, reading.frame)
    else:
        if not projection.coordinates:
            raise ZoneNotReadError("a Polygon without coordinates")
        outline = polygon_outline(projection.coordinates, reading.frame)
    in_feet = volume.uomDimensions.value == "FT"
    lower = Limit(volume.lowerLimit, volume.lowerVerticalReference.value, in_feet)
    upper = Limit(volume.upperLimit, volume.upperVerticalReference.value, in_feet)
    return Volume(outline, height_band(lower, upper, reading), circle)


def _raw_properties(raw: Any) -> Any:
    return raw.get("properties") if isinstance(raw, Mapping) else None


_ED318 = _Format("ED-318", _parse_ed318, _ed318_zone, _raw_properties)
_ED269 = _Format(
    "ED-269", lambda raw: ImplicitDict.parse(raw, ed269.UASZoneVersion), _ed269_zone, lambda r: r
)


def read_ed318(features: Sequence[Any], reading: ZoneReading) -> ZonesRead:
    """The no-fly zones of an ED-318 FeatureCollection's features, and what was left out."""
    return _read(features, reading, _ED318)


def read_ed269(features: Sequence[Any], reading: ZoneReading) -> ZonesRead:
    """The no-fly zones of an ED-269 document's features, and what was left out."""
    return _read(features, reading, _ED269)
