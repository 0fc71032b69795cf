"""Positions of a request checked against its map: lon/lat ranges, finite, within the extent.

On a GeoJSON map a position is ``(lon, lat)`` with lon in [-180, 180] and lat in [-90, 90]
(checked before projecting: the projection wraps or returns NaN where it should refuse); in
both frames its local metres must be finite and lie within the map's extent grown by a
margin. Nothing that uses a position (a stored intent, a track) sees one that fails.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from planner import LocalFrame
from service.maps.cache import MapEntry
from service.problems.callers_terms import map_extent_text
from service.problems.errors import PositionOutOfRangeError, PositionOutsideMapError

__all__ = ["local_positions", "lonlat_positions", "outside_extent"]


def outside_extent(entry: MapEntry, points_m: np.ndarray, margin_m: float) -> np.ndarray:
    """Which local points (N x 2, metres) are not finite or lie beyond the extent plus margin.

    >>> from planner import build_map
    >>> entry = MapEntry("m", build_map([], bounds=(0, 0, 10, 10)), None, False, b"", 0, 0)
    >>> outside_extent(entry, np.array([[8, 8], [-20, 8], [np.nan, 8]]), 10.0).tolist()
    [False, True, True]
    """
    bounds = entry.bounds
    x, y = points_m[:, 0], points_m[:, 1]
    finite = np.isfinite(x) & np.isfinite(y)
    inside = (
        (x >= bounds.min_x - margin_m)
        & (x <= bounds.max_x + margin_m)
        & (y >= bounds.min_y - margin_m)
        & (y <= bounds.max_y + margin_m)
    )
    return np.asarray(~(finite & inside))


def _check_lonlat(positions: np.ndarray, field_of: Callable[[int], str]) -> None:
    lon, lat = positions[:, 0], positions[:, 1]
    bad = ~((np.abs(lon) <= 180.0) & (np.abs(lat) <= 90.0))
    if bad.any():
        index = int(np.flatnonzero(bad)[0])
        raise PositionOutOfRangeError(
            f"({lon[index]:g}, {lat[index]:g}) is not a lon/lat position: on a GeoJSON map "
            "longitude must lie in [-180, 180] and latitude in [-90, 90]",
            field=field_of(index),
        )


def local_positions(
    entry: MapEntry, positions: np.ndarray, margin_m: float, field_of: Callable[[int], str]
) -> np.ndarray:
    """Positions (N x 2, the map's frame) as local metres, every one checked.

    ``field_of(i)`` names position ``i`` in the request. Raises
    :class:`PositionOutOfRangeError` or :class:`PositionOutsideMapError`.
    """
    positions = np.asarray(positions, dtype=float).reshape(-1, 2)
    if entry.geographic and entry.frame is not None:
        return lonlat_positions(entry, entry.frame, positions, margin_m, field_of)
    _check_inside(entry, positions, positions, margin_m, field_of)
    return positions


def lonlat_positions(
    entry: MapEntry,
    frame: LocalFrame,
    lonlat: np.ndarray,
    margin_m: float,
    field_of: Callable[[int], str],
) -> np.ndarray:
    """Lon/lat positions (N x 2) as local metres in ``frame`` (the map's), every one checked.

    For what speaks lon/lat on any georeferenced map (ASTM F3548 volumes); raises as
    :func:`local_positions` does.
    """
    lonlat = np.asarray(lonlat, dtype=float).reshape(-1, 2)
    _check_lonlat(lonlat, field_of)
    x, y = frame.to_local(lonlat[:, 0], lonlat[:, 1])
    local = np.column_stack([x, y]).astype(float)
    _check_inside(entry, lonlat, local, margin_m, field_of)
    return local


def _check_inside(
    entry: MapEntry,
    sent: np.ndarray,
    local: np.ndarray,
    margin_m: float,
    field_of: Callable[[int], str],
) -> None:
    outside = outside_extent(entry, local, margin_m)
    if outside.any():
        index = int(np.flatnonzero(outside)[0])
        x_in, y_in = sent[index]
        raise PositionOutsideMapError(
            f"({x_in:g}, {y_in:g}) is more than {margin_m:g} m outside the map's extent "
            f"{map_extent_text(entry)}",
            field=field_of(index),
        )
