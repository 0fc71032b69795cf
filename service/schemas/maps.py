"""Maps in (local metres or GeoJSON lon/lat) and the summaries of registered maps.

GeoJSON maps are read by :mod:`service.schemas.geojson`; :data:`MapIn` takes either kind.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, Discriminator, Field, Tag, model_validator

from service.schemas.common import (
    MAX_MAP_ITEMS,
    Coordinate,
    FrameName,
    Latitude,
    LocalPosition,
    Longitude,
    MapId,
    Number,
    StrictModel,
)
from service.schemas.common import HeightAboveGround as Height
from service.schemas.geojson import GeoJSONMap
from service.schemas.zone_files import (
    FileZoneOut,
    GroundHeight,
    IgnoredZone,
    ZoneFileIn,
    ground_field,
    ground_w84_field,
    zone_files_field,
)

__all__ = [
    "GeoPoint",
    "GridInfo",
    "LocalMap",
    "MapDocument",
    "MapIn",
    "MapReference",
    "MapSummary",
    "ObstacleIn",
    "PeriodIn",
]


class GeoPoint(StrictModel):
    """A WGS84 position in degrees."""

    lon: Longitude = Field(description="Longitude in degrees east.", examples=[9.9937])
    lat: Latitude = Field(description="Latitude in degrees north.", examples=[53.5511])


class PeriodIn(StrictModel):
    """A time a zone holds: both RFC 3339 instants (UTC offset), or both seconds after departure.

    Instants are compared with the plan's ``departure_at``; numbers are on the plan's own clock
    (t = 0 at departure, the clock of the waypoints' ``t``).
    """

    start: Annotated[str, Field(max_length=64)] | Number = Field(
        description="When it starts: an RFC 3339 instant, or seconds after departure.",
        examples=["2026-06-01T10:00:00Z"],
    )
    end: Annotated[str, Field(max_length=64)] | Number = Field(
        description="When it ends (after start), as start.", examples=["2026-06-01T12:00:00Z"]
    )


class ObstacleIn(StrictModel):
    """A polygonal obstacle of a local map, in metres."""

    id: str | None = Field(
        None,
        min_length=1,
        max_length=200,
        description="Name of the obstacle, unique within the map; defaults to its index.",
        examples=["b12-0"],
    )
    kind: Literal["building", "no_fly", "soft"] = Field(
        "building",
        description="What it is: a building or a no-fly zone is impassable where it reaches the "
        "UAV's level; a soft zone may be flown through at a cost (its weight), and is no "
        "obstacle for clearance.",
        examples=["no_fly"],
    )
    weight: Number | None = Field(
        None,
        ge=0,
        le=1e6,
        description="A soft zone's weight (required there, >= 0): what a metre flown inside it "
        "costs besides the metre itself (1: each metre inside counts as 2).",
        examples=[1.0],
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
    height_m: Height | None = Field(
        None,
        gt=0,
        description="A building's top, metres above ground; default the map's default_height_m "
        "(without end by default: a wall at every height).",
        examples=[12.0],
    )
    min_height_m: Height | None = Field(
        None,
        description="A building's underside (a bridge, an overhang), metres above ground; "
        "default 0.",
        examples=[0.0],
    )
    floor_m: Height | None = Field(
        None,
        description="A no-fly or soft zone's floor, metres above ground; default 0.",
        examples=[60.0],
    )
    ceiling_m: Height | None = Field(
        None,
        gt=0,
        description="A no-fly or soft zone's ceiling, metres above ground; default without end.",
        examples=[150.0],
    )
    active: list[PeriodIn] | None = Field(
        None,
        min_length=1,
        max_length=1_000,
        description="A no-fly or soft zone's active periods; default: it holds at every time. A "
        "plan keeps out of a no-fly zone only when one of them overlaps the time the flight may "
        "be in the air (from departure to departure plus planner.time_aware.horizon_s); a soft "
        "zone then costs the whole flight.",
        examples=[[{"start": 30, "end": 90}]],
    )

    @model_validator(mode="after")
    def _heights(self) -> ObstacleIn:
        name = repr(self.id) if self.id is not None else "this obstacle"
        given = {
            "building": ("floor_m", "ceiling_m", "active", "weight"),
            "no_fly": ("height_m", "min_height_m", "weight"),
            "soft": ("height_m", "min_height_m"),
        }
        wrong = [key for key in given[self.kind] if getattr(self, key) is not None]
        if wrong:
            right = (
                "height_m and min_height_m" if self.kind == "building" else "floor_m and ceiling_m"
            )
            raise ValueError(f"obstacle {name}: a {self.kind} takes {right}, not {wrong[0]}")
        if self.kind == "soft" and self.weight is None:
            raise ValueError(f"obstacle {name}: a soft zone needs its weight (>= 0)")
        base = self.min_height_m if self.kind == "building" else self.floor_m
        top = self.height_m if self.kind == "building" else self.ceiling_m
        if base is not None and top is not None and base >= top:
            raise ValueError(
                f"obstacle {name}: its underside ({base:g} m) must be below its top ({top:g} m)"
            )
        return self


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
        max_length=MAX_MAP_ITEMS,
        description="Buildings and no-fly zones.",
        examples=[[{"id": "tower", "polygon": [[40, 40], [60, 40], [60, 60], [40, 60]]}]],
    )
    origin: GeoPoint | None = Field(
        None,
        description="Georeference: the lon/lat of the local point (0, 0), x east and y north in "
        "an azimuthal-equidistant projection there. Needed only for the qgc_plan and wpl formats.",
        examples=[{"lon": 9.9937, "lat": 53.5511}],
    )
    default_height_m: Height | None = Field(
        None,
        gt=0,
        description="The top of a building without height_m, metres above ground; null: "
        "without end (a wall at every height).",
        examples=[12.0],
    )
    zone_files: list[ZoneFileIn] | None = zone_files_field()
    ground_amsl_m: GroundHeight | None = ground_field()
    ground_altitude_w84_m: Number | None = ground_w84_field()

    @model_validator(mode="after")
    def _check(self) -> LocalMap:
        min_x, min_y, max_x, max_y = self.bounds
        if not (min_x < max_x and min_y < max_y):
            raise ValueError("bounds must be [min_x, min_y, max_x, max_y] with min < max")
        ids = [o.id for o in self.obstacles if o.id is not None]
        if len(set(ids)) != len(ids):
            raise ValueError("obstacle ids must be unique")
        return self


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
    heights: bool = Field(
        False,
        description="Whether any obstacle has a top or an underside (a plan on it is at a level).",
    )
    vertex_count: int = Field(description="Polygon vertices of those obstacles.")
    build_ms: float = Field(description="Time to build the grid and fields, milliseconds.")
    ignored: list[IgnoredZone] = Field(
        default_factory=list,
        description="What of the map's zone files was left out or read only in part, and why.",
    )
    file_zones: list[FileZoneOut] = Field(
        default_factory=list,
        description="The no-fly zones read from the map's zone files, in the map's frame, with "
        "their restriction, floor, ceiling and periods (the map's own zones are in its "
        "content).",
    )
    kind: Literal["grid", "city"] = Field(
        "grid",
        description="'grid': one grid of the whole map; 'city': a map past max_cells, its "
        "obstacles indexed and fine windows built along each route (static plans only so far).",
    )


class MapDocument(MapSummary):
    """A registered map with its canonical content."""

    map: dict[str, Any] = Field(description="The canonical map, as registered.")
