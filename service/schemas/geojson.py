"""GeoJSON maps in: a FeatureCollection in WGS84 lon/lat, its features and geometries.

Every Polygon or MultiPolygon feature is an obstacle (holes respected), other geometry types are
ignored; ``properties.kind == "no_fly"`` marks a no-fly zone, ``properties.kind == "soft"`` a
soft zone of ``properties.weight`` (flown through at a cost, no obstacle), anything else is a
building. With ``only_buildings`` only features whose ``properties.building`` is set (and not
``"no"``) and the zones are kept, so raw OpenStreetMap extracts plan as they are.

Heights: a building's ``height`` or ``building:levels`` (times ``level_height_m``) is its top,
its ``min_height`` or ``building:min_level`` its underside; a zone's ``floor_m`` and
``ceiling_m`` its floor and ceiling (:mod:`planner.geometry.heights`); a building with no
height takes ``default_height_m`` (without end by default: a wall at every height). A
zone's ``active`` periods (:mod:`planner.geometry.periods`) say when it holds.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from service.schemas.common import (
    MAX_MAP_ITEMS,
    Flag,
    FreeJSON,
    GeoPosition,
    Latitude,
    Longitude,
    Number,
)
from service.schemas.zone_files import (
    GroundHeight,
    ZoneFileIn,
    ground_field,
    ground_w84_field,
    zone_files_field,
)

__all__ = [
    "Feature",
    "GeoJSONMap",
    "Geometry",
    "MultiPolygonGeometry",
    "OtherGeometry",
    "PolygonGeometry",
]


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
        description="Free-form properties; 'kind': 'no_fly' marks a no-fly zone, 'soft' a soft "
        "zone with its 'weight' (a number >= 0: the cost of a metre inside besides the metre), "
        "'building' marks an OpenStreetMap building; 'height', 'building:levels', 'min_height', "
        "'building:min_level' (buildings) and 'floor_m', 'ceiling_m' (zones) give heights; "
        "'active' (zones): [{start, end}, ...], RFC 3339 instants or seconds after departure.",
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
        max_length=MAX_MAP_ITEMS,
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
    level_height_m: Number | None = Field(
        None,
        gt=0,
        le=100,
        description="Metres per building level, for building:levels and building:min_level; "
        "default 3.",
        examples=[3.0],
    )
    default_height_m: Number | None = Field(
        None,
        gt=0,
        le=10_000,
        description="The top of a building with neither height nor building:levels, metres "
        "above ground; null: without end (a wall at every height).",
        examples=[12.0],
    )
    zone_files: list[ZoneFileIn] | None = zone_files_field()
    ground_amsl_m: GroundHeight | None = ground_field()
    ground_altitude_w84_m: Number | None = ground_w84_field()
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
