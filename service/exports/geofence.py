"""Write a QGroundControl ``.plan``'s ``geoFence``: exclusion polygons and circles, one inclusion.

Pure functions: lon/lat arrays in, a JSON-ready ``dict`` out, in the layout of QGroundControl's
plan file format (its ``GeoFence`` section, version 2): ``polygons`` and ``circles`` lists whose
items carry ``inclusion`` (true: stay inside; false: stay out) and ``version`` 1; a polygon is
its vertices as ``[lat, lon]`` in clockwise winding, the ring not closed (QGroundControl closes
it); a circle is ``{"center": [lat, lon], "radius": metres}``. QGroundControl's fences have no
heights: an autopilot keeps out of an exclusion fence at every height.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from service.exports.inputs import float_array, lonlat, positive

__all__ = ["CircleFence", "qgc_geofence"]

_GEOFENCE_VERSION = 2
_FENCE_ITEM_VERSION = 1


@dataclass(frozen=True)
class CircleFence:
    """A circle to keep out of: its centre (degrees) and radius (metres)."""

    lon: float
    lat: float
    radius_m: float


def qgc_geofence(
    exclusions: Sequence[npt.ArrayLike] = (),
    circles: Sequence[CircleFence] = (),
    inclusion: npt.ArrayLike | None = None,
) -> dict[str, Any]:
    """Return a ``.plan``'s ``geoFence`` object.

    Parameters
    ----------
    exclusions : sequence of array_like, each shape (N, 2)
        Polygons to keep out of, each its ring as ``(lon, lat)`` rows in degrees (N >= 3; a
        closing point equal to the first is dropped), in either winding.
    circles : sequence of CircleFence
        Circles to keep out of.
    inclusion : array_like, shape (N, 2), optional
        The one polygon to stay inside (the map's extent), as ``exclusions`` are given.

    Returns
    -------
    dict
        ``{"version": 2, "circles": [...], "polygons": [...]}``: the inclusion polygon first,
        then the exclusions in the given order.

    Raises
    ------
    ValueError
        If a ring has fewer than three distinct points or a position is not finite or out of
        range, or a radius is not positive.

    Examples
    --------
    >>> fence = qgc_geofence(
    ...     [[(10.0, 53.0), (10.001, 53.0), (10.001, 53.001)]],
    ...     [CircleFence(10.002, 53.002, 50.0)],
    ...     inclusion=[(9.99, 52.99), (10.01, 52.99), (10.01, 53.01), (9.99, 53.01)],
    ... )
    >>> fence["polygons"][0]["polygon"], fence["polygons"][0]["inclusion"]
    ([[53.01, 9.99], [53.01, 10.01], [52.99, 10.01], [52.99, 9.99]], True)
    >>> fence["polygons"][1]["polygon"], fence["polygons"][1]["inclusion"]
    ([[53.001, 10.001], [53.0, 10.001], [53.0, 10.0]], False)
    >>> fence["circles"]
    [{'circle': {'center': [53.002, 10.002], 'radius': 50.0}, 'inclusion': False, 'version': 1}]
    >>> qgc_geofence()
    {'version': 2, 'circles': [], 'polygons': []}
    >>> qgc_geofence([[(10.0, 53.0), (10.001, 53.0), (10.0, 53.0)]])
    Traceback (most recent call last):
    ...
    ValueError: a fence polygon needs at least 3 distinct points, got 2
    """
    polygons = [] if inclusion is None else [_polygon(inclusion, inclusion=True)]
    polygons += [_polygon(ring, inclusion=False) for ring in exclusions]
    return {
        "version": _GEOFENCE_VERSION,
        "circles": [_circle(circle) for circle in circles],
        "polygons": polygons,
    }


def _polygon(ring: npt.ArrayLike, *, inclusion: bool) -> dict[str, Any]:
    """One polygon fence: ``[lat, lon]`` vertices, clockwise, the ring left open."""
    points = float_array(ring, "fence polygon")
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError(f"a fence polygon must have shape (N, 2), got {points.shape}")
    if len(points) > 1 and np.array_equal(points[0], points[-1]):
        points = points[:-1]
    if len(np.unique(points, axis=0)) < 3:
        raise ValueError(f"a fence polygon needs at least 3 distinct points, got {len(points)}")
    lons, lats = lonlat(points[:, 0], points[:, 1])
    if _signed_area(lons, lats) > 0:  # counter-clockwise (east right, north up): turn it
        lons, lats = lons[::-1], lats[::-1]
    vertices = [[float(lat), float(lon)] for lon, lat in zip(lons, lats, strict=True)]
    return {"polygon": vertices, "inclusion": inclusion, "version": _FENCE_ITEM_VERSION}


def _circle(circle: CircleFence) -> dict[str, Any]:
    lon, lat = float(circle.lon), float(circle.lat)
    if not (abs(lon) <= 180 and abs(lat) <= 90):  # NaN fails too
        raise ValueError(f"a fence circle's centre ({lon}, {lat}) is no lon/lat in degrees")
    centre = [lat, lon]
    radius = positive(circle.radius_m, "a fence circle's radius")
    return {
        "circle": {"center": centre, "radius": radius},
        "inclusion": False,
        "version": _FENCE_ITEM_VERSION,
    }


def _signed_area(x: np.ndarray, y: np.ndarray) -> float:
    """Twice the signed area of the ring (positive: counter-clockwise)."""
    return float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
