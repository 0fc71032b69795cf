"""WGS84 lon/lat <-> a local metric frame, and GeoJSON features to obstacles."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyproj
import shapely

from planner.core.errors import InvalidMapError
from planner.core.types import Obstacle, ObstacleKind
from planner.geometry.heights import HeightRule, feature_heights
from planner.geometry.periods import read_periods

__all__ = ["LocalFrame", "obstacles_from_geojson"]


@dataclass(frozen=True, eq=False)
class LocalFrame:
    """An azimuthal-equidistant frame in metres (x east, y north) centred on ``(lon, lat)``.

    >>> frame = LocalFrame(9.95, 53.57)
    >>> x, y = frame.to_local(np.array([9.95, 9.96]), np.array([53.57, 53.57]))
    >>> round(float(x[0]), 6), round(float(x[1])), round(float(y[1]))
    (0.0, 662, 0)
    >>> lon, lat = frame.to_lonlat(x, y)
    >>> [round(float(v), 9) for v in lon]
    [9.95, 9.96]
    """

    lon: float
    lat: float

    def __post_init__(self) -> None:
        if not (-180 <= self.lon <= 180 and -90 <= self.lat <= 90):
            raise InvalidMapError(f"frame centre ({self.lon}, {self.lat}) is not a lon/lat pair")
        local = pyproj.CRS.from_proj4(
            f"+proj=aeqd +lat_0={self.lat} +lon_0={self.lon} +datum=WGS84 +units=m +no_defs"
        )
        forward = pyproj.Transformer.from_crs("EPSG:4326", local, always_xy=True)
        inverse = pyproj.Transformer.from_crs(local, "EPSG:4326", always_xy=True)
        object.__setattr__(self, "_forward", forward)
        object.__setattr__(self, "_inverse", inverse)

    @classmethod
    def centred_on(cls, lon_lat_bounds: tuple[float, float, float, float]) -> LocalFrame:
        """The frame centred on a ``(min_lon, min_lat, max_lon, max_lat)`` box."""
        min_lon, min_lat, max_lon, max_lat = lon_lat_bounds
        return cls(0.5 * (min_lon + max_lon), 0.5 * (min_lat + max_lat))

    def to_local(self, lon: np.ndarray, lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Project lon/lat (degrees) to local x/y (metres)."""
        return self._forward.transform(lon, lat)  # type: ignore[attr-defined]

    def to_lonlat(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Unproject local x/y (metres) to lon/lat (degrees)."""
        return self._inverse.transform(x, y)  # type: ignore[attr-defined]

    def project(self, geometry: shapely.Geometry) -> shapely.Geometry:
        """A lon/lat geometry in the local frame."""
        return shapely.transform(geometry, self._project_coords)

    def _project_coords(self, coords: np.ndarray) -> np.ndarray:
        x, y = self.to_local(coords[:, 0], coords[:, 1])
        return np.column_stack([x, y])


def _is_polygonal(feature: Mapping[str, Any]) -> bool:
    geometry = feature.get("geometry") or {}
    return geometry.get("type") in ("Polygon", "MultiPolygon")


_KINDS = {"no_fly": ObstacleKind.NO_FLY, "soft": ObstacleKind.SOFT}


def _weight(properties: Mapping[str, Any], name: str) -> float:
    """A soft zone's ``weight``: a number (its range is checked with the obstacle's)."""
    weight = properties.get("weight")
    if isinstance(weight, bool) or not isinstance(weight, int | float):
        raise InvalidMapError(
            f"obstacle {name!r}: a soft zone needs its 'weight', a number >= 0 (got {weight!r})",
            obstacle_id=name,
        )
    return float(weight)


def obstacles_from_geojson(
    collection: Mapping[str, Any],
    frame: LocalFrame | None = None,
    keep: Callable[[Mapping[str, Any]], bool] | None = None,
    heights: HeightRule | None = None,
) -> tuple[list[Obstacle], LocalFrame]:
    """Obstacles in metres from a GeoJSON FeatureCollection in lon/lat (RFC 7946).

    Polygon and MultiPolygon features become obstacles (holes kept); a feature whose
    ``properties.kind`` is ``no_fly`` is a no-fly zone, one whose ``kind`` is ``soft`` a soft
    zone of ``properties.weight`` (a number, required), others are buildings. ``keep`` filters
    features (for example to OpenStreetMap buildings). The frame defaults to one centred on
    the features' extent. With ``heights`` each obstacle takes the heights its tags give
    (:func:`planner.geometry.heights.feature_heights`); without, every obstacle is a wall at
    every height. A no-fly zone's ``active`` periods are read by
    :func:`planner.geometry.periods.read_periods` (none: it holds at every time).
    """
    if collection.get("type") != "FeatureCollection":
        raise InvalidMapError("GeoJSON map must be a FeatureCollection")
    features = [
        f for f in collection.get("features", []) if _is_polygonal(f) and (keep is None or keep(f))
    ]
    shapes = []
    for index, feature in enumerate(features):
        try:
            shapes.append(shapely.geometry.shape(feature["geometry"]))
        except (ValueError, TypeError, KeyError, AttributeError) as error:
            raise InvalidMapError(
                f"feature {index} has a malformed geometry", obstacle_id=str(index)
            ) from error
    if frame is None:
        if not shapes:
            raise InvalidMapError("GeoJSON map has no polygon features to centre a frame on")
        frame = LocalFrame.centred_on(tuple(shapely.total_bounds(shapes)))
    obstacles = []
    for index, (feature, shape) in enumerate(zip(features, shapes, strict=True)):
        properties = feature.get("properties") or {}
        kind = _KINDS.get(str(properties.get("kind")), ObstacleKind.BUILDING)
        name = str(feature.get("id") or properties.get("@id") or properties.get("id") or index)
        base, top = (
            (0.0, np.inf) if heights is None else feature_heights(properties, kind, heights, name)
        )
        zone = kind is not ObstacleKind.BUILDING
        active = read_periods(properties.get("active"), name) if zone else ()
        weight = _weight(properties, name) if kind is ObstacleKind.SOFT else 0.0
        projected = frame.project(shape)
        obstacles.append(Obstacle(name, projected, kind, base, top, active, weight=weight))
    return obstacles, frame
