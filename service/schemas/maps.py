"""Maps in (local metres or GeoJSON lon/lat) and the summaries of registered maps.

GeoJSON maps: every Polygon or MultiPolygon feature is an obstacle (holes respected), other
geometry types are ignored; ``properties.kind == "no_fly"`` marks a no-fly zone, anything else is
a building. With ``only_buildings`` only features whose ``properties.building`` is set (and not
``"no"``) and no-fly zones are kept, so raw OpenStreetMap extracts plan as they are.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    field_validator,
    model_validator,
)

from service.schemas.common import (
    Coordinate,
    Flag,
    FrameName,
    FreeJSON,
    GeoPosition,
    Latitude,
    LocalPosition,
    Longitude,
    MapId,
    Number,
    StrictModel,
)

__all__ = [
    "Feature",
    "GeoJSONMap",
    "GeoPoint",
    "Geometry",
    "GridInfo",
    "LocalMap",
    "MapDocument",
    "MapIn",
    "MapReference",
    "MapSummary",
    "MultiPolygonGeometry",
    "ObstacleIn",
    "OtherGeometry",
    "PolygonGeometry",
]


class GeoPoint(StrictModel):
    """A WGS84 position in degrees."""

    lon: Longitude = Field(description="Longitude in degrees east.", examples=[9.9937])
    lat: Latitude = Field(description="Latitude in degrees north.", examples=[53.5511])


class ObstacleIn(StrictModel):
    """A polygonal obstacle of a local map, in metres."""

    id: str | None = Field(
        None,
        min_length=1,
        max_length=200,
        description="Name of the obstacle, unique within the map; defaults to its index.",
        examples=["b12-0"],
    )
    kind: Literal["building", "no_fly"] = Field(
        "building", description="What it is; both kinds are impassable.", examples=["no_fly"]
    )
    polygon: list[LocalPosition] = Field(
        min_length=3,
        max_length=100_000,
        description="Exterior ring [[x, y], ...] in metres; the closing point may be left out.",
        examples=[[[40, 40], [60, 40], [60, 60], [40, 60]]],
    )
    holes: list[Annotated[list[LocalPosition], Field(min_length=3, max_length=100_000)]] = Field(
        default_factory=list,
        max_length=1_000,
        description="Interior rings (courtyards) [[[x, y], ...], ...] in metres.",
        examples=[[[[45, 45], [55, 45], [55, 55], [45, 55]]]],
    )


class LocalMap(StrictModel):
    """A map in a local metric frame: x east, y north, metres."""

    bounds: tuple[Coordinate, Coordinate, Coordinate, Coordinate] = Field(
        description="Planning area [min_x, min_y, max_x, max_y] in metres.",
        examples=[[0, 0, 100, 100]],
    )
    resolution_m: Number = Field(
        1.0, ge=0.1, le=50, description="Grid cell size in metres.", examples=[1.0]
    )
    obstacles: list[ObstacleIn] = Field(
        default_factory=list,
        max_length=100_000,
        description="Buildings and no-fly zones.",
        examples=[[{"id": "tower", "polygon": [[40, 40], [60, 40], [60, 60], [40, 60]]}]],
    )
    origin: GeoPoint | None = Field(
        None,
        description="Georeference: the lon/lat of the local point (0, 0), x east and y north in "
        "an azimuthal-equidistant projection there. Needed only for the qgc_plan and wpl formats.",
        examples=[{"lon": 9.9937, "lat": 53.5511}],
    )

    @model_validator(mode="after")
    def _check(self) -> LocalMap:
        min_x, min_y, max_x, max_y = self.bounds
        if not (min_x < max_x and min_y < max_y):
            raise ValueError("bounds must be [min_x, min_y, max_x, max_y] with min < max")
        ids = [o.id for o in self.obstacles if o.id is not None]
        if len(set(ids)) != len(ids):
            raise ValueError("obstacle ids must be unique")
        return self


class PolygonGeometry(BaseModel):
    """A GeoJSON Polygon: exterior ring then holes, each [[lon, lat], ...]."""

    model_config = ConfigDict(extra="ignore", allow_inf_nan=False)
    type: Literal["Polygon"] = Field(description="GeoJSON geometry type.", examples=["Polygon"])
    coordinates: list[Annotated[list[GeoPosition], Field(min_length=3)]] = Field(
        min_length=1,
        description="Rings in lon/lat degrees: the exterior first, then holes.",
        examples=[
            [[[9.99, 53.55], [9.991, 53.55], [9.991, 53.551], [9.99, 53.551], [9.99, 53.55]]]
        ],
    )


class MultiPolygonGeometry(BaseModel):
    """A GeoJSON MultiPolygon: a list of Polygon coordinate arrays."""

    model_config = ConfigDict(extra="ignore", allow_inf_nan=False)
    type: Literal["MultiPolygon"] = Field(
        description="GeoJSON geometry type.", examples=["MultiPolygon"]
    )
    coordinates: list[
        Annotated[list[Annotated[list[GeoPosition], Field(min_length=3)]], Field(min_length=1)]
    ] = Field(
        min_length=1,
        description="Polygons, each as rings in lon/lat degrees.",
        examples=[[[[[9.99, 53.55], [9.991, 53.55], [9.991, 53.551], [9.99, 53.55]]]]],
    )


class OtherGeometry(BaseModel):
    """Any other GeoJSON geometry (points, lines): accepted and ignored."""

    model_config = ConfigDict(extra="ignore", allow_inf_nan=False)
    type: Literal["Point", "MultiPoint", "LineString", "MultiLineString", "GeometryCollection"] = (
        Field(description="GeoJSON geometry type; not an obstacle.", examples=["LineString"])
    )
    coordinates: FreeJSON = Field(
        None, description="Ignored.", examples=[[[9.99, 53.55], [9.991, 53.551]]]
    )
    geometries: FreeJSON = Field(None, description="Ignored.", examples=[None])


Geometry = Annotated[
    PolygonGeometry | MultiPolygonGeometry | OtherGeometry, Field(discriminator="type")
]


class Feature(BaseModel):
    """A GeoJSON Feature; foreign members are ignored."""

    model_config = ConfigDict(extra="ignore", allow_inf_nan=False)
    type: Literal["Feature"] = Field(description="GeoJSON object type.", examples=["Feature"])
    id: str | int | None = Field(
        None, description="Feature id, used as the obstacle id.", examples=["way/26153920"]
    )
    properties: dict[str, FreeJSON] | None = Field(
        None,
        description="Free-form properties; 'kind': 'no_fly' marks a no-fly zone, 'building' "
        "marks an OpenStreetMap building.",
        examples=[{"building": "yes"}],
    )
    geometry: Geometry | None = Field(
        description="The feature's geometry.",
        examples=[
            {
                "type": "Polygon",
                "coordinates": [[[9.99, 53.55], [9.991, 53.55], [9.991, 53.551], [9.99, 53.55]]],
            }
        ],
    )


class GeoJSONMap(BaseModel):
    """A map as a GeoJSON FeatureCollection in WGS84 lon/lat, with planning options."""

    model_config = ConfigDict(extra="ignore", allow_inf_nan=False)
    type: Literal["FeatureCollection"] = Field(
        description="GeoJSON object type.", examples=["FeatureCollection"]
    )
    features: list[Feature] = Field(
        max_length=200_000,
        description="Obstacles and other features.",
        examples=[
            [
                {
                    "type": "Feature",
                    "properties": {"building": "yes"},
                    "geometry": {
                        "type": "Polygon",
                        "coordinates": [
                            [[9.99, 53.55], [9.991, 53.55], [9.991, 53.551], [9.99, 53.55]]
                        ],
                    },
                }
            ]
        ],
    )
    bbox: tuple[Longitude, Latitude, Longitude, Latitude] | None = Field(
        None,
        description="Planning area [min_lon, min_lat, max_lon, max_lat]; defaults to the "
        "obstacles' extent widened by margin_m.",
        examples=[[9.98, 53.54, 10.0, 53.56]],
    )
    resolution_m: Number = Field(
        1.0, ge=0.1, le=50, description="Grid cell size in metres.", examples=[1.0]
    )
    margin_m: Number = Field(
        5.0,
        ge=0,
        le=10_000,
        description="Free band around the obstacles' extent when bbox is absent, in metres.",
        examples=[5.0],
    )
    only_buildings: Flag = Field(
        False,
        description="Keep only features with a 'building' property (and no-fly zones), as for "
        "raw OpenStreetMap extracts.",
        examples=[True],
    )
    crs: FreeJSON = Field(
        None,
        exclude=True,
        description="Pre-RFC 7946 CRS member: absent, or CRS84 (WGS84 lon/lat); any other CRS is "
        "refused (reproject the map to lon/lat first).",
        examples=[{"type": "name", "properties": {"name": "urn:ogc:def:crs:OGC:1.3:CRS84"}}],
    )

    @field_validator("crs")
    @classmethod
    def _only_crs84(cls, crs: Any) -> Any:
        if crs is None:
            return crs
        name = crs.get("properties", {}).get("name") if isinstance(crs, dict) else None
        if name not in _CRS84_NAMES:
            raise ValueError(
                f"the map's crs {name or crs!r} is not WGS84 lon/lat (CRS84): RFC 7946 GeoJSON "
                "is always lon/lat; reproject the map and drop the crs member"
            )
        return crs

    @model_validator(mode="after")
    def _check(self) -> GeoJSONMap:
        if self.bbox is not None:
            min_lon, min_lat, max_lon, max_lat = self.bbox
            if not (min_lon < max_lon and min_lat < max_lat):
                raise ValueError("bbox must be [min_lon, min_lat, max_lon, max_lat] with min < max")
        return self


_CRS84_NAMES = {
    "urn:ogc:def:crs:OGC:1.3:CRS84",
    "urn:ogc:def:crs:OGC::CRS84",
    "http://www.opengis.net/def/crs/OGC/1.3/CRS84",
    "OGC:CRS84",
    "CRS84",
}


def _map_kind(value: Any) -> str:
    if isinstance(value, dict):
        return "geojson" if value.get("type") == "FeatureCollection" else "local"
    return "geojson" if isinstance(value, GeoJSONMap) else "local"


MapIn = Annotated[
    Annotated[LocalMap, Tag("local")] | Annotated[GeoJSONMap, Tag("geojson")],
    Discriminator(_map_kind),
]


class MapReference(StrictModel):
    """A request's map: inline (``map``) or registered (``map_id``), exactly one of them."""

    map: MapIn | None = Field(
        None,
        description="The map inline; give this or map_id.",
        examples=[{"bounds": [0, 0, 100, 100], "obstacles": []}],
    )
    map_id: MapId | None = Field(
        None, description="A registered map; give this or map.", examples=["demo"]
    )

    @model_validator(mode="after")
    def _one_map(self) -> MapReference:
        if (self.map is None) == (self.map_id is None):
            raise ValueError("give exactly one of 'map' and 'map_id'")
        return self


class GridInfo(BaseModel):
    """The planning grid of a map."""

    rows: int = Field(description="Cells along y (north).")
    cols: int = Field(description="Cells along x (east).")
    resolution_m: float = Field(description="Cell size in metres.")


class MapSummary(BaseModel):
    """A registered map: its id and what was built from it."""

    map_id: str = Field(description="Content hash of the canonical map (or 'demo').")
    frame: FrameName = Field(description="Frame of the map's coordinates.")
    bounds_m: tuple[float, float, float, float] = Field(
        description="Planning area in the local metric frame [min_x, min_y, max_x, max_y]."
    )
    origin: GeoPoint | None = Field(None, description="lon/lat of the local frame's origin.")
    grid: GridInfo = Field(description="The planning grid.")
    obstacle_count: int = Field(description="Obstacles in the map (after any filter).")
    vertex_count: int = Field(description="Polygon vertices of those obstacles.")
    build_ms: float = Field(description="Time to build the grid and fields, milliseconds.")


class MapDocument(MapSummary):
    """A registered map with its canonical content."""

    map: dict[str, Any] = Field(description="The canonical map, as registered.")
