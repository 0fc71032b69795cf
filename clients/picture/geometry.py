"""A map document's polygons in metres, and where a path comes closest to them (pure Python).

Local maps are in metres already. GeoJSON maps (lon/lat) are projected equirectangularly about
the centre of their area, which for a city-sized map is within a few centimetres per hundred
metres of the service's azimuthal-equidistant frame: good for drawing, not for measuring (the
figures in a picture are the service's own).

>>> shapes = shapes_from_document({"bounds": [0, 0, 10, 10],
...     "obstacles": [{"id": "box", "polygon": [[4, 4], [6, 4], [6, 6], [4, 6]]}]})
>>> closest_approach(shapes, [(0, 0), (10, 0)])
Approach(distance_m=4.0, on_path=(4.0, 0.0), on_obstacle=(4.0, 4.0), obstacle_id='box')
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

__all__ = ["Approach", "MapShapes", "Obstacle", "closest_approach", "shapes_from_document"]

XY = tuple[float, float]
EARTH_RADIUS_M = 6_371_008.8


@dataclass(frozen=True)
class Obstacle:
    """One obstacle in metres: its rings (exterior first, then holes), kind and id."""

    id: str
    kind: str
    rings: tuple[tuple[XY, ...], ...]

    @property
    def bbox(self) -> tuple[float, float, float, float]:
        """``(min_x, min_y, max_x, max_y)`` of the exterior ring."""
        xs = [p[0] for p in self.rings[0]]
        ys = [p[1] for p in self.rings[0]]
        return min(xs), min(ys), max(xs), max(ys)


@dataclass(frozen=True)
class MapShapes:
    """A map ready to draw: obstacles and area in metres, and the projection of its points."""

    bounds_m: tuple[float, float, float, float]
    obstacles: tuple[Obstacle, ...]
    geographic: bool
    to_metres: Callable[[float, float], XY]


class Approach(NamedTuple):
    """Where a path comes closest to an obstacle."""

    distance_m: float
    on_path: XY
    on_obstacle: XY
    obstacle_id: str


def _local(document: Mapping[str, Any]) -> MapShapes:
    obstacles = []
    for index, item in enumerate(document.get("obstacles") or ()):
        rings = [item["polygon"], *(item.get("holes") or ())]
        obstacles.append(
            Obstacle(
                str(item.get("id", index)),
                str(item.get("kind", "building")),
                tuple(tuple((float(x), float(y)) for x, y, *_ in ring) for ring in rings),
            )
        )
    min_x, min_y, max_x, max_y = (float(v) for v in document["bounds"])
    return MapShapes((min_x, min_y, max_x, max_y), tuple(obstacles), False, lambda x, y: (x, y))


def _kept(feature: Mapping[str, Any], only_buildings: bool) -> bool:
    properties = feature.get("properties") or {}
    if not only_buildings or properties.get("kind") == "no_fly":
        return True
    return properties.get("building") not in (None, False, "", "no")


def _polygons(geometry: Mapping[str, Any] | None) -> list[list[list[Sequence[float]]]]:
    if not geometry:
        return []
    if geometry.get("type") == "Polygon":
        return [geometry["coordinates"]]
    if geometry.get("type") == "MultiPolygon":
        return list(geometry["coordinates"])
    return []


def _geographic(document: Mapping[str, Any]) -> MapShapes:
    only_buildings = bool(document.get("only_buildings", False))
    raw: list[tuple[str, str, list[list[Sequence[float]]]]] = []
    for index, feature in enumerate(document.get("features") or ()):
        if not _kept(feature, only_buildings):
            continue
        kind = "no_fly" if (feature.get("properties") or {}).get("kind") == "no_fly" else "building"
        name = str(feature.get("id", index))
        raw.extend((name, kind, polygon) for polygon in _polygons(feature.get("geometry")))
    lons = [p[0] for _, _, poly in raw for p in poly[0]]
    lats = [p[1] for _, _, poly in raw for p in poly[0]]
    box = document.get("bbox") or (min(lons), min(lats), max(lons), max(lats))
    lon0, lat0 = (box[0] + box[2]) / 2, (box[1] + box[3]) / 2
    scale_x = math.radians(1) * EARTH_RADIUS_M * math.cos(math.radians(lat0))
    scale_y = math.radians(1) * EARTH_RADIUS_M

    def to_metres(lon: float, lat: float) -> XY:
        return (lon - lon0) * scale_x, (lat - lat0) * scale_y

    margin = 0.0 if document.get("bbox") else float(document.get("margin_m", 5.0))
    (min_x, min_y), (max_x, max_y) = to_metres(box[0], box[1]), to_metres(box[2], box[3])
    bounds = (min_x - margin, min_y - margin, max_x + margin, max_y + margin)
    obstacles = tuple(
        Obstacle(name, kind, tuple(tuple(to_metres(p[0], p[1]) for p in ring) for ring in poly))
        for name, kind, poly in raw
    )
    return MapShapes(bounds, obstacles, True, to_metres)


def shapes_from_document(document: Mapping[str, Any]) -> MapShapes:
    """The shapes of a local map or a GeoJSON FeatureCollection (as the service reads them)."""
    if document.get("type") == "FeatureCollection":
        return _geographic(document)
    return _local(document)


def _closest_on_segment(p: XY, a: XY, b: XY) -> XY:
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = (
        0.0
        if length2 == 0
        else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2))
    )
    return a[0] + t * dx, a[1] + t * dy


def _segments_closest(a: XY, b: XY, c: XY, d: XY) -> tuple[float, XY, XY]:
    """Distance between segments ab and cd (not crossing) and the two closest points."""
    candidates = []
    for p, q0, q1, p_on_first in (
        (a, c, d, True),
        (b, c, d, True),
        (c, a, b, False),
        (d, a, b, False),
    ):
        q = _closest_on_segment(p, q0, q1)
        on_path, on_obstacle = (p, q) if p_on_first else (q, p)
        candidates.append((math.dist(p, q), on_path, on_obstacle))
    return min(candidates, key=lambda item: item[0])


def _box_gap(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> float:
    gap_x = max(0.0, a[0] - b[2], b[0] - a[2])
    gap_y = max(0.0, a[1] - b[3], b[1] - a[3])
    return math.hypot(gap_x, gap_y)


def closest_approach(shapes: MapShapes, path_m: Sequence[XY]) -> Approach | None:
    """The point of ``path_m`` (metres) closest to any obstacle edge; None without obstacles."""
    best: Approach | None = None
    segments = list(zip(path_m[:-1], path_m[1:], strict=True)) or [(path_m[0], path_m[0])]
    for start, end in segments:
        seg_box = (
            min(start[0], end[0]),
            min(start[1], end[1]),
            max(start[0], end[0]),
            max(start[1], end[1]),
        )
        for obstacle in shapes.obstacles:
            if best is not None and _box_gap(seg_box, obstacle.bbox) >= best.distance_m:
                continue
            for ring in obstacle.rings:
                for c, d in zip(ring, ring[1:] + ring[:1], strict=True):
                    distance, on_path, on_obstacle = _segments_closest(start, end, c, d)
                    if best is None or distance < best.distance_m:
                        best = Approach(distance, on_path, on_obstacle, obstacle.id)
    return best
