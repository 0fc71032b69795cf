"""Zone files in (EUROCAE ED-318 GeoJSON, ED-269 JSON) and the elements a map left out of them.

A map (local with an ``origin``, or GeoJSON) may carry ``zone_files``: each one document as its
authority publishes it, read by :mod:`service.maps.zone_files` with the ``uas-standards`` types.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, Field

from service.schemas.common import FreeJSON, Number, StrictModel

__all__ = [
    "FileZoneOut",
    "GroundHeight",
    "IgnoredZone",
    "ZoneCircleOut",
    "ZoneFileIn",
    "ZonePeriodOut",
]

_ED318_EXAMPLE: dict[str, Any] = {
    "type": "FeatureCollection",
    "metadata": {"provider": [{"lang": "en-GB", "text": "City airspace office"}]},
    "features": [
        {
            "type": "Feature",
            "properties": {
                "identifier": "HH-CLINIC",
                "country": "DEU",
                "type": "PROHIBITED",
                "variant": "COMMON",
                "zoneAuthority": [{"purpose": "AUTHORIZATION"}],
            },
            "geometry": {
                "type": "Point",
                "coordinates": [9.9937, 53.5511],
                "extent": {"subType": "Circle", "radius": 80},
                "layer": {
                    "lower": 60,
                    "lowerReference": "AGL",
                    "upper": 120,
                    "upperReference": "AGL",
                    "uom": "m",
                },
            },
        }
    ],
}


class ZoneFileIn(StrictModel):
    """One published zone file: its format and the document as published."""

    format: Literal["ed318", "ed269"] = Field(
        description="ed318: EUROCAE ED-318 (a GeoJSON FeatureCollection of UAS zones); ed269: "
        "EUROCAE ED-269 JSON ({features: [UASZoneVersion, ...]}).",
        examples=["ed318"],
    )
    document: dict[str, FreeJSON] = Field(
        description="The zone file's JSON, as published. Coordinates [lon, lat] in WGS84.",
        examples=[_ED318_EXAMPLE],
    )


GroundHeight = Number  # the ground's height above mean sea level, metres


class IgnoredZone(BaseModel):
    """A zone file's element the map left out (or read only in part), and why."""

    file: int = Field(description="The zone file's index in zone_files.")
    identifier: str = Field(description="The zone's identifier (or its feature's index).")
    reason: str = Field(description="Why it is left out, or what of it is not read.")


class ZoneCircleOut(BaseModel):
    """The circle a zone was published as, in the map's frame."""

    center: tuple[float, float] = Field(
        description="[x, y] metres (local map) or [lon, lat] degrees (GeoJSON map).",
        examples=[[50.0, 150.0]],
    )
    radius_m: float = Field(description="Its radius, metres.", examples=[15.0])


class ZonePeriodOut(BaseModel):
    """A period a zone file's zone holds in, as RFC 3339 instants in UTC."""

    start: str | None = Field(
        description="When it starts; null: it holds from any time before the end.",
        examples=["2027-01-15T08:00:30Z"],
    )
    end: str | None = Field(
        description="When it ends; null: without end.", examples=["2027-01-15T08:01:30Z"]
    )


class FileZoneOut(BaseModel):
    """A zone read from one of the map's zone files: a no-fly zone kept out of, or a soft zone."""

    id: str = Field(
        description="The zone's identifier (identifier#k for the k-th volume of a zone with "
        "several): what a plan's authorizations name.",
        examples=["HH-R1"],
    )
    name: str | None = Field(None, description="Its published name, if any (the first text).")
    file: int = Field(description="The zone file's index in zone_files.")
    restriction: Literal["PROHIBITED", "REQ_AUTHORIZATION", "CONDITIONAL", "NO_RESTRICTION"] = (
        Field(
            description="PROHIBITED: it holds for every flight; REQ_AUTHORIZATION: for flights "
            "that do not name it in their authorizations; CONDITIONAL and NO_RESTRICTION: a "
            "soft zone, flown through at the cost of its weight.",
        )
    )
    weight: float | None = Field(
        None,
        description="A soft zone's weight (SKYROUTE_ZONE_CONDITIONAL_WEIGHT or "
        "SKYROUTE_ZONE_NO_RESTRICTION_WEIGHT): what a metre inside costs besides the metre; "
        "null for a no-fly zone.",
        examples=[1.0],
    )
    floor_m: float = Field(description="Its floor, metres above ground.", examples=[60.0])
    ceiling_m: float | None = Field(
        description="Its ceiling, metres above ground; null: without end.", examples=[120.0]
    )
    active: list[ZonePeriodOut] | None = Field(
        None, description="The periods it holds in; null: at every time."
    )
    circle: ZoneCircleOut | None = Field(
        None,
        description="The circle it was published as, if one: planned round as the 64-sided "
        "polygon that contains it (polygons is then null).",
    )
    polygons: list[list[list[tuple[float, float]]]] | None = Field(
        None,
        description="The outline of a zone published as polygons: each its exterior ring then "
        "its holes, in the map's frame; null for a circle.",
    )


def ground_field() -> Any:
    """The maps' ``ground_amsl_m`` field: the ground's height for zone limits given AMSL."""
    return Field(
        None,
        ge=-500,
        le=9_000,
        description="The ground's height above mean sea level, metres, the same over the whole "
        "map: a zone file's limits given AMSL are read as AMSL minus it; without it such a "
        "zone is left out (named in the map's ignored).",
        examples=[8.0],
    )


def ground_w84_field() -> Any:
    """The maps' ``ground_altitude_w84_m`` field: the ground's altitude for F3548's W84 volumes."""
    return Field(
        None,
        ge=-1_000,
        le=10_000,
        description="The altitude of the map's ground above the WGS84 ellipsoid, metres (default "
        "0): heights here are above the ground, and an ASTM F3548 volume's W84 altitude is "
        "the height plus this (ground_amsl_m is the same ground above mean sea level).",
        examples=[40.0],
    )


def zone_files_field() -> Any:
    """The maps' ``zone_files`` field."""
    return Field(
        None,
        min_length=1,
        max_length=100,
        description="Published zone files (ED-318 or ED-269) whose zones become no-fly zones: "
        "PROHIBITED ones, and REQ_AUTHORIZATION ones unless a plan names the zone in its "
        "authorizations; lower and upper limits give the floor and ceiling, applicability the "
        "active periods. A local map needs its origin. Zones do not widen a GeoJSON map's "
        "extent. What is left out is named in the map's ignored.",
        examples=[[{"format": "ed318", "document": _ED318_EXAMPLE}]],
    )
