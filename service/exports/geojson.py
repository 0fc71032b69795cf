"""Write a planned path as an RFC 7946 GeoJSON Feature: a LineString with per-point times.

A pure function: numpy arrays in, a plain ``dict`` out, ready for ``json.dumps``. Nothing here
knows HTTP; invalid input raises :class:`ValueError` whose message names the offending argument,
and the service maps it to a problem response. The Feature keeps the caller's ``(x, y)`` order,
i.e. ``(lon, lat)`` as RFC 7946 wants, or local metres (east, north).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from service.exports.inputs import check_count, check_finite, float_array, vector

__all__ = ["geojson_feature"]


def geojson_feature(
    coords: npt.ArrayLike, times_s: npt.ArrayLike, properties: Mapping[str, Any]
) -> dict[str, Any]:
    """Return an RFC 7946 Feature whose LineString is the path, with per-point times.

    Parameters
    ----------
    coords : array_like, shape (N, 2) or (N, 3)
        The path's points in the caller's frame: ``(lon, lat)`` degrees or local ``(x, y)``
        metres, with the height above ground in metres as a third position if given. N >= 2,
        all finite.
    times_s : array_like, shape (N,)
        Seconds from departure at each point: finite, non-negative, non-decreasing.
    properties : mapping
        Further Feature properties (metrics, algorithm, ...), copied as given. The key
        ``"times"`` is this function's and may not be among them.

    Returns
    -------
    dict
        ``{"type": "Feature", "geometry": {"type": "LineString", "coordinates": [[x, y], ...]},
        "properties": {**properties, "times": [t, ...]}}`` with Python floats throughout;
        ``properties["times"][i]`` belongs to ``coordinates[i]``.

    Raises
    ------
    ValueError
        If the shapes do not match, fewer than two points are given, a number is not finite,
        time runs backwards, or ``properties`` already holds ``"times"``.

    Examples
    --------
    >>> feature = geojson_feature([[0, 0], [3, 4], [3, 8]], [0, 1.25, 2.25], {"length_m": 9.0})
    >>> feature["geometry"]
    {'type': 'LineString', 'coordinates': [[0.0, 0.0], [3.0, 4.0], [3.0, 8.0]]}
    >>> feature["properties"]
    {'length_m': 9.0, 'times': [0.0, 1.25, 2.25]}
    >>> geojson_feature([[0, 0, 0], [0, 0, 30], [3, 4, 30]], [0, 10, 11.25], {})["geometry"]
    {'type': 'LineString', 'coordinates': [[0.0, 0.0, 0.0], [0.0, 0.0, 30.0], [3.0, 4.0, 30.0]]}

    A single point is not a line:

    >>> geojson_feature([[0, 0]], [0], {})
    Traceback (most recent call last):
    ...
    ValueError: coords must hold at least 2 points, got 1
    """
    points = float_array(coords, "coords")
    if points.ndim != 2 or points.shape[1] not in (2, 3):
        raise ValueError(f"coords must have shape (N, 2) or (N, 3), got {points.shape}")
    check_count(len(points), "coords")
    check_finite(points, "coords")
    times = vector(times_s, "times_s")
    if len(times) != len(points):
        raise ValueError(f"times_s must have one time per point: {len(times)} for {len(points)}")
    check_finite(times, "times_s")
    if times[0] < 0 or np.any(np.diff(times) < 0):
        raise ValueError("times_s must be non-negative and non-decreasing")
    if "times" in properties:
        raise ValueError("properties may not contain 'times': the per-point times go there")
    return {
        "type": "Feature",
        "geometry": {"type": "LineString", "coordinates": points.tolist()},
        "properties": {**properties, "times": times.tolist()},
    }
