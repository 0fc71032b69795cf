"""What ED-318 and ED-269 zones share once read: their kind, heights, outlines and periods.

A zone file's zone becomes no-fly zones (one per volume): ``PROHIBITED`` holds for every
flight; ``REQ_AUTHORIZATION`` (ED-269 spells it ``REQ_AUTHORISATION``) holds unless the plan
names the zone's identifier in its authorisations; ``CONDITIONAL``, ``NO_RESTRICTION`` and
ED-318's ``USPACE`` are left out, named. Limits are metres (or feet) AGL, or AMSL less the map's
ground height; without one an AMSL limit leaves the zone out, as does a WGS84 (ellipsoid)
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
]

FEET_M = 0.3048
_QUAD_SEGMENTS = 16  # a circle as 64 sides, widened so that the polygon contains it


@dataclass(frozen=True)
class Ignored:
    """An element of a zone file left out (or read only in part): where, which, and why."""

    file: int
    identifier: str
    reason: str


@dataclass(frozen=True)
class FileZone:
    """A no-fly zone read from a zone file: the zone planned round, its file and its name.

    Its restriction is the one its authorisation says: a zone that a flight's authorisation
    lets it into is ``REQ_AUTHORIZATION`` (either spelling as published), else ``PROHIBITED``.
    """

    zone: Obstacle
    file: int
    name: str | None = None

    @property
    def restriction(self) -> Literal["PROHIBITED", "REQ_AUTHORIZATION"]:
        """``PROHIBITED`` or ``REQ_AUTHORIZATION``: the two kinds read as no-fly zones."""
        return "PROHIBITED" if self.zone.authorization is None else "REQ_AUTHORIZATION"


@dataclass(frozen=True)
class ZoneReading:
    """How a file's zones are read: its index, the map's frame, the ground's height AMSL."""

    file: int
    frame: LocalFrame
    ground_amsl_m: float | None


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


def restricted(kind: str, identifier: str) -> str | None:
    """The authorisation a zone of this restriction needs (None: none lets a flight in).

    Raises :class:`ZoneNotReadError` for the kinds that are no no-fly zone here.
    """
    if kind == "PROHIBITED":
        return None
    if kind in ("REQ_AUTHORIZATION", "REQ_AUTHORISATION"):
        return identifier
    if kind == "CONDITIONAL":
        raise ZoneNotReadError(
            "CONDITIONAL: soft zones are not planned yet, so it is flown through"
        )
    if kind == "NO_RESTRICTION":
        raise ZoneNotReadError("NO_RESTRICTION: nothing to keep out of")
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
    authorization: str | None,
) -> list[Obstacle]:
    """The no-fly zones of one zone: one per volume (``identifier``, then ``identifier#k``)."""
    named = (
        [identifier] if len(volumes) == 1 else [f"{identifier}#{k}" for k in range(len(volumes))]
    )
    return [
        Obstacle(
            name,
            volume.outline,
            ObstacleKind.NO_FLY,
            *volume.band,
            active,
            authorization,
            volume.circle,
        )
        for name, volume in zip(named, volumes, strict=True)
    ]
