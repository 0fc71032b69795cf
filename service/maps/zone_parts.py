"""What ED-318 and ED-269 zones share once read: their kind, heights, outlines and periods.

A zone file's zone becomes zones (one per volume): ``PROHIBITED`` is a no-fly zone for every flight;
``REQ_AUTHORIZATION`` (ED-269 spells it ``REQ_AUTHORISATION``) one unless the plan names the zone's
identifier in its authorisations; ``CONDITIONAL`` and ``NO_RESTRICTION`` are soft zones of the
weights :class:`ZoneWeights` gives (the settings'; by default 1 and 0: kept and named, costing
nothing); ED-318's ``USPACE`` is left out, named. Limits are metres (or feet) AGL, or AMSL less the
map's ground height; without one an AMSL limit leaves the zone out, as does a WGS84 (ellipsoid)
limit. A circle is a polygon that contains it. Periods are the zone's applicability; a daily
schedule within one is not read (the zone holds throughout the period), and says so.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import datetime
from typing import Literal

import numpy as np
import shapely

from planner import ActivePeriod, LocalFrame, Obstacle, ObstacleKind, ZoneCircle

__all__ = [
    "FEET_M",
    "FileZone",
    "Ignored",
    "Restriction",
    "Limit",
    "Volume",
    "ZoneNotReadError",
    "ZoneReading",
    "circle_outline",
    "height_band",
    "period_of",
    "polygon_outline",
    "restricted",
    "zone_obstacles",
    "ZoneWeights",
]

FEET_M = 0.3048
_QUAD_SEGMENTS = 16  # a circle as 64 sides, widened so that the polygon contains it


@dataclass(frozen=True)
class Ignored:
    """An element of a zone file left out (or read only in part): where, which, and why."""

    file: int
    identifier: str
    reason: str


RestrictionName = Literal["PROHIBITED", "REQ_AUTHORIZATION", "CONDITIONAL", "NO_RESTRICTION"]


@dataclass(frozen=True)
class Restriction:
    """What a published restriction becomes: its name, then a no-fly zone or a soft zone.

    ``authorization`` is the one that lets a flight into a no-fly zone (None: none does);
    ``weight`` a soft zone's (None: a no-fly zone).
    """

    name: RestrictionName
    authorization: str | None = None
    weight: float | None = None


@dataclass(frozen=True)
class ZoneWeights:
    """The soft zones' weights of the two soft restrictions (the settings')."""

    conditional: float = 1.0
    no_restriction: float = 0.0


@dataclass(frozen=True)
class FileZone:
    """A zone read from a zone file: the zone planned round (or priced), its file, its name.

    ``restriction`` is as published (``REQ_AUTHORIZATION`` in either spelling as published).
    """

    zone: Obstacle
    file: int
    name: str | None = None
    restriction: RestrictionName = "PROHIBITED"


@dataclass(frozen=True)
class ZoneReading:
    """How a file's zones are read: its index, the map's frame, the ground's height AMSL.

    ``weights`` are the soft zones' weights of ``CONDITIONAL`` and ``NO_RESTRICTION``.
    """

    file: int
    frame: LocalFrame
    ground_amsl_m: float | None
    weights: ZoneWeights = ZoneWeights()


class ZoneNotReadError(Exception):
    """One zone (or volume) that cannot be planned round as published; its reason is named."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


@dataclass(frozen=True)
class Limit:
    """One vertical limit as published: a value (None: none given), its reference and unit."""

    value: float | None
    reference: str  # AGL, AMSL or WGS84
    in_feet: bool


def _agl(limit: Limit, reading: ZoneReading, which: str) -> float | None:
    if limit.value is None:
        return None
    metres = limit.value * (FEET_M if limit.in_feet else 1.0)
    if limit.reference == "AGL":
        return metres
    if limit.reference == "AMSL":
        if reading.ground_amsl_m is None:
            raise ZoneNotReadError(
                f"its {which} limit is AMSL and the map gives no ground_amsl_m to read it above "
                "ground"
            )
        return metres - reading.ground_amsl_m
    raise ZoneNotReadError(f"its {which} limit is {limit.reference} (ellipsoid): give AGL or AMSL")


def height_band(lower: Limit, upper: Limit, reading: ZoneReading) -> tuple[float, float]:
    """``(floor_m, ceiling_m)`` above ground: no lower limit is the ground, no upper none.

    >>> reading = ZoneReading(0, LocalFrame(9.99, 53.55), 8.0)
    >>> height_band(Limit(60, "AGL", False), Limit(400, "AMSL", True), reading)
    (60.0, 113.92)
    """
    floor = _agl(lower, reading, "lower")
    ceiling = _agl(upper, reading, "upper")
    floor_m = max(floor, 0.0) if floor is not None else 0.0
    ceiling_m = ceiling if ceiling is not None else math.inf
    if ceiling_m <= floor_m:
        raise ZoneNotReadError(
            f"its upper limit ({ceiling_m:g} m) is not above its lower ({floor_m:g} m)"
        )
    return floor_m, ceiling_m


def _lonlat(position: Sequence[float]) -> tuple[float, float]:
    if len(position) < 2:
        raise ZoneNotReadError("a position needs [lon, lat]")
    lon, lat = float(position[0]), float(position[1])
    if not (-180 <= lon <= 180 and -90 <= lat <= 90):
        raise ZoneNotReadError(f"a position [{lon:g}, {lat:g}] is no [lon, lat] in degrees")
    return lon, lat


def polygon_outline(rings: Sequence[Sequence[Sequence[float]]], frame: LocalFrame):
    """A lon/lat polygon (exterior, then holes) in the map's metres."""
    if not rings or any(len(ring) < 3 for ring in rings):
        raise ZoneNotReadError("a polygon ring has fewer than three positions")
    lonlat = [[_lonlat(p) for p in ring] for ring in rings]
    return frame.project(shapely.Polygon(lonlat[0], lonlat[1:]))


def circle_outline(
    centre: Sequence[float], radius_m: float, frame: LocalFrame
) -> tuple[shapely.Geometry, ZoneCircle]:
    """A circle round a lon/lat centre, as a polygon in the map's metres that contains it.

    With the circle itself, in the map's metres.
    """
    if not 0 < radius_m <= 1e6:
        raise ZoneNotReadError("a circle needs a radius > 0 (and up to 1000 km)")
    lon, lat = _lonlat(centre)
    x, y = frame.to_local(np.asarray(lon), np.asarray(lat))
    widened = radius_m / math.cos(math.pi / (4 * _QUAD_SEGMENTS))
    outline = shapely.Point(float(x), float(y)).buffer(widened, quad_segs=_QUAD_SEGMENTS)
    return outline, ZoneCircle(float(x), float(y), float(radius_m))


def restricted(kind: str, identifier: str, weights: ZoneWeights) -> Restriction:
    """What a zone of this restriction becomes: a no-fly zone (and its authorisation) or soft.

    Raises :class:`ZoneNotReadError` for the kinds that are neither here.

    >>> restricted("CONDITIONAL", "Z1", ZoneWeights(conditional=2.5))
    Restriction(name='CONDITIONAL', authorization=None, weight=2.5)
    >>> restricted("REQ_AUTHORISATION", "Z2", ZoneWeights()).authorization
    'Z2'
    """
    if kind == "PROHIBITED":
        return Restriction("PROHIBITED")
    if kind in ("REQ_AUTHORIZATION", "REQ_AUTHORISATION"):
        return Restriction("REQ_AUTHORIZATION", authorization=identifier)
    if kind == "CONDITIONAL":
        return Restriction("CONDITIONAL", weight=weights.conditional)
    if kind == "NO_RESTRICTION":
        return Restriction("NO_RESTRICTION", weight=weights.no_restriction)
    raise ZoneNotReadError(f"{kind}: not a restriction skyroute plans round")


def period_of(start: datetime | None, end: datetime | None) -> ActivePeriod:
    """A period between two aware instants; an open end is without end that way."""
    start_s = start.timestamp() if start is not None else -math.inf
    end_s = end.timestamp() if end is not None else math.inf
    if not start_s < end_s:
        raise ZoneNotReadError("an applicability period does not start before it ends")
    return ActivePeriod(start_s, end_s)


@dataclass(frozen=True)
class Volume:
    """One volume of a zone: its outline (metres), its band above ground, its circle if one."""

    outline: shapely.Geometry
    band: tuple[float, float]
    circle: ZoneCircle | None = None


def zone_obstacles(
    identifier: str,
    volumes: Sequence[Volume],
    active: tuple[ActivePeriod, ...],
    restriction: Restriction,
) -> list[Obstacle]:
    """The zones of one zone: one per volume (``identifier``, then ``identifier#k``)."""
    named = (
        [identifier] if len(volumes) == 1 else [f"{identifier}#{k}" for k in range(len(volumes))]
    )
    soft = restriction.weight is not None
    return [
        Obstacle(
            name,
            volume.outline,
            ObstacleKind.SOFT if soft else ObstacleKind.NO_FLY,
            *volume.band,
            active,
            restriction.authorization,
            volume.circle,
            weight=restriction.weight or 0.0,
        )
        for name, volume in zip(named, volumes, strict=True)
    ]
