"""ED-318 zone files written over a local map's origin, for the viewer's browser tests.

Positions are given in the local map's metres and written as lon/lat by the WGS84 ellipsoid's
radii of curvature at the origin: within 200 m of it, the service's azimuthal-equidistant
frame to within 1 cm (farther, to within metres).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

ORIGIN = (9.99, 53.55)
WGS84_A_M, WGS84_E2 = 6378137.0, 0.0066943799901  # the ellipsoid's semi-major axis, e^2


def lonlat(x: float, y: float) -> list[float]:
    """A local point (metres from ORIGIN) as [lon, lat]."""
    lon0, lat0 = ORIGIN
    sin2 = math.sin(math.radians(lat0)) ** 2
    prime = WGS84_A_M / math.sqrt(1 - WGS84_E2 * sin2)  # east-west
    meridian = WGS84_A_M * (1 - WGS84_E2) / (1 - WGS84_E2 * sin2) ** 1.5  # north-south
    east = math.radians(1) * prime * math.cos(math.radians(lat0))
    return [lon0 + x / east, lat0 + y / (math.radians(1) * meridian)]


def layer(lower: float, upper: float, uom: str = "m") -> dict[str, Any]:
    """Vertical limits above ground."""
    return {
        "lower": lower,
        "lowerReference": "AGL",
        "upper": upper,
        "upperReference": "AGL",
        "uom": uom,
    }


def circle(centre: Sequence[float], radius_m: float, limits: dict[str, Any]) -> dict[str, Any]:
    """A circle round a local centre, as ED-318 gives one (a Point with its extent)."""
    return {
        "type": "Point",
        "coordinates": lonlat(*centre),
        "extent": {"subType": "Circle", "radius": radius_m},
        "layer": limits,
    }


def polygon(ring: Sequence[Sequence[float]], limits: dict[str, Any]) -> dict[str, Any]:
    """A polygon of a local ring (closed here)."""
    positions = [lonlat(x, y) for x, y in ring]
    return {"type": "Polygon", "coordinates": [[*positions, positions[0]]], "layer": limits}


def zone(identifier: str, kind: str, geometry: dict[str, Any], **properties: Any) -> dict:
    """One UAS zone feature: its identifier, restriction type and geometry."""
    fields = {"identifier": identifier, "country": "DEU", "type": kind, "variant": "COMMON"}
    fields["zoneAuthority"] = [{"purpose": "AUTHORIZATION"}]
    return {"type": "Feature", "properties": {**fields, **properties}, "geometry": geometry}


def zone_file(*zones: dict[str, Any]) -> dict[str, Any]:
    """An ED-318 document of these zones."""
    return {"type": "FeatureCollection", "features": list(zones)}


def origin() -> dict[str, float]:
    """ORIGIN as a local map's ``origin``."""
    return {"lon": ORIGIN[0], "lat": ORIGIN[1]}
