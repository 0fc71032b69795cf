"""Request and response models of HTTP API v1, with limits, units and examples on every field.

Frames: a *local* map is in metres (x east, y north); a *GeoJSON* map is a FeatureCollection in
WGS84 lon/lat (RFC 7946). Points in a request (start, goal) and in an answer (waypoints) are in
the frame of the map they refer to: ``[x, y]`` metres for local maps, ``[lon, lat]`` degrees for
GeoJSON maps. Every number must be finite: NaN and infinities are rejected.

GeoJSON maps: every Polygon or MultiPolygon feature is an obstacle (holes respected), other
geometry types are ignored; ``properties.kind == "no_fly"`` marks a no-fly zone, anything else is
a building. With ``only_buildings`` only features whose ``properties.building`` is set (and not
``"no"``) and no-fly zones are kept, so raw OpenStreetMap extracts plan as they are.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    model_validator,
)
from pydantic_core import PydanticCustomError

from planner import APFConfig, PlannerConfig, UAVConfig

_UAV, _APF, _PLANNER = UAVConfig(), APFConfig(), PlannerConfig()  # defaults come from the planner

__all__ = [
    "BaselineResult",
    "BatchItem",
    "BatchPair",
    "BatchRequest",
    "BatchResponse",
    "FieldError",
    "GeoJSONMap",
    "GeoPoint",
    "Health",
    "LineStringFeature",
    "LocalMap",
    "MapDocument",
    "MapIn",
    "MapSummary",
    "ObstacleIn",
    "PlanMetrics",
    "PlanRequest",
    "PlanResponse",
    "PlannerSettings",
    "Problem",
    "QGCPlanDocument",
    "Readiness",
    "UAVSettings",
    "Waypoint",
]

DEMO_MAP_ID = "demo"
MAP_ID_PATTERN = r"^(demo|[0-9a-f]{64})$"
_COORD_LIMIT = 1e7  # metres: 10,000 km either way of the origin is plenty for a city

AlgorithmName = Literal["astar_apf", "astar_smooth", "astar", "apf"]
OutputFormat = Literal["json", "geojson", "qgc_plan", "wpl"]
PlanStatusName = Literal["reached", "local_minimum", "oscillation", "iteration_limit", "collision"]
FrameName = Literal["local", "wgs84"]

# Numbers are strict: a JSON number (integer or not), never a string or a boolean.
Number = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Flag = Annotated[bool, Field(strict=True)]
Finite = Number
Coordinate = Annotated[Number, Field(ge=-_COORD_LIMIT, le=_COORD_LIMIT)]
Longitude = Annotated[Number, Field(ge=-180, le=180)]
Latitude = Annotated[Number, Field(ge=-90, le=90)]
LocalPosition = tuple[Coordinate, Coordinate]
Point = Annotated[
    tuple[Coordinate, Coordinate],
    Field(
        description="[x, y] in metres for a local map, [lon, lat] in degrees for a GeoJSON map.",
        examples=[[8.0, 8.0]],
    ),
]
GeoPosition = tuple[Longitude, Latitude] | tuple[Longitude, Latitude, Finite]
MapId = Annotated[
    str,
    Field(
        pattern=MAP_ID_PATTERN,
        description="Content hash of a registered map (sha256 of its canonical JSON), "
        "or 'demo' for the built-in demo district.",
        examples=["demo"],
    ),
]


def _finite_json(value: Any) -> Any:
    """Reject NaN and infinities anywhere inside free-form JSON (GeoJSON properties)."""
    stack = [value]
    while stack:
        item = stack.pop()
        if isinstance(item, float) and not math.isfinite(item):
            raise PydanticCustomError("finite_number", "Input should be a finite number")
        if isinstance(item, dict):
            stack.extend(item.values())
        elif isinstance(item, list):
            stack.extend(item)
    return value


FreeJSON = Annotated[Any, AfterValidator(_finite_json)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class GeoPoint(_Strict):
    """A WGS84 position in degrees."""

    lon: Longitude = Field(description="Longitude in degrees east.", examples=[9.9937])
    lat: Latitude = Field(description="Latitude in degrees north.", examples=[53.5511])


class ObstacleIn(_Strict):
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


class LocalMap(_Strict):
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

    @model_validator(mode="after")
    def _check(self) -> GeoJSONMap:
        if self.bbox is not None:
            min_lon, min_lat, max_lon, max_lat = self.bbox
            if not (min_lon < max_lon and min_lat < max_lat):
                raise ValueError("bbox must be [min_lon, min_lat, max_lon, max_lat] with min < max")
        return self


def _map_kind(value: Any) -> str:
    if isinstance(value, dict):
        return "geojson" if value.get("type") == "FeatureCollection" else "local"
    return "geojson" if isinstance(value, GeoJSONMap) else "local"


MapIn = Annotated[
    Annotated[LocalMap, Tag("local")] | Annotated[GeoJSONMap, Tag("geojson")],
    Discriminator(_map_kind),
]


class UAVSettings(_Strict):
    """The vehicle; the required clearance from obstacles is radius_m + safety_distance_m."""

    radius_m: Number = Field(
        _UAV.radius_m, gt=0, le=50, description="UAV radius in metres.", examples=[0.5]
    )
    speed_mps: Number = Field(
        _UAV.speed_mps,
        ge=0.1,
        le=100,
        description="Cruise speed in metres per second.",
        examples=[4.0],
    )
    safety_distance_m: Number = Field(
        _UAV.safety_distance_m,
        ge=0,
        le=100,
        description="Extra distance kept from obstacles, in metres.",
        examples=[0.6],
    )
    cruise_altitude_m: Number = Field(
        30.0,
        gt=0,
        le=10_000,
        description="Flight altitude above the take-off point, in metres (mission formats).",
        examples=[30.0],
    )


class PlannerSettings(_Strict):
    """How the plan is made; defaults are the paper's."""

    algorithm: AlgorithmName = Field(
        "astar_apf",
        description="astar_apf (A* on an APF cost, APF detours, smoothing), astar or apf.",
        examples=["astar_apf"],
    )
    attraction_gain: Number = Field(
        _APF.attraction_gain,
        gt=0,
        le=1_000,
        description="APF attraction gain (unitless).",
        examples=[_APF.attraction_gain],
    )
    repulsion_gain: Number = Field(
        _APF.repulsion_gain,
        ge=0,
        le=10_000,
        description="APF repulsion gain (unitless).",
        examples=[_APF.repulsion_gain],
    )
    danger_distance_m: Number = Field(
        _APF.danger_distance_m,
        gt=0,
        le=500,
        description="Distance within which obstacles repel, in metres.",
        examples=[_APF.danger_distance_m],
    )
    potential_weight: Number = Field(
        _PLANNER.potential_weight,
        ge=0,
        le=10_000,
        description="Weight of the repulsive potential in the A* step cost (0: plain A*).",
        examples=[_PLANNER.potential_weight],
    )
    smoothing: Flag = Field(
        _PLANNER.smoothing, description="Any-angle shortcutting of the grid path.", examples=[True]
    )
    local_detours: Flag = Field(
        _PLANNER.local_detours,
        description="APF detours near obstacles (astar_apf).",
        examples=[True],
    )


class _MapReference(_Strict):
    map: MapIn | None = Field(
        None,
        description="The map inline; give this or map_id.",
        examples=[{"bounds": [0, 0, 100, 100], "obstacles": []}],
    )
    map_id: MapId | None = Field(
        None, description="A registered map; give this or map.", examples=["demo"]
    )

    @model_validator(mode="after")
    def _one_map(self) -> _MapReference:
        if (self.map is None) == (self.map_id is None):
            raise ValueError("give exactly one of 'map' and 'map_id'")
        return self


_PLAN_EXAMPLE: dict[str, Any] = {
    "map_id": "demo",
    "start": [8, 8],
    "goal": [392, 388],
    "compare": ["astar"],
}


class PlanRequest(_MapReference):
    """One plan from start to goal, with optional baseline comparison and output format."""

    model_config = ConfigDict(json_schema_extra={"examples": [_PLAN_EXAMPLE]})
    start: Point
    goal: Point
    uav: UAVSettings = Field(
        default_factory=UAVSettings, description="The vehicle.", examples=[{"radius_m": 0.5}]
    )
    planner: PlannerSettings = Field(
        default_factory=PlannerSettings,
        description="Algorithm and tuning.",
        examples=[{"algorithm": "astar_apf"}],
    )
    compare: list[AlgorithmName] = Field(
        default_factory=list,
        max_length=3,
        description="Baseline algorithms whose metrics come back beside the main plan.",
        examples=[["astar", "apf"]],
    )
    format: OutputFormat = Field(
        "json",
        description="json (this schema), geojson (Feature LineString with per-point times), "
        "qgc_plan (QGroundControl .plan) or wpl (MAVLink QGC WPL 110 text).",
        examples=["json"],
    )


class BatchPair(_Strict):
    """One start/goal pair of a batch."""

    id: str | None = Field(
        None, max_length=200, description="Caller's name for the pair.", examples=["drone-7"]
    )
    start: Point
    goal: Point


class BatchRequest(_MapReference):
    """Many start/goal pairs on one map; each pair gets its own result or error."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {"map_id": "demo", "pairs": [{"start": [8, 8], "goal": [392, 388]}]},
            ]
        }
    )
    pairs: list[BatchPair] = Field(
        min_length=1,
        max_length=10_000,
        description="The pairs (the service's max_batch_size setting caps their number).",
        examples=[[{"id": "drone-7", "start": [8, 8], "goal": [392, 388]}]],
    )
    uav: UAVSettings = Field(
        default_factory=UAVSettings, description="The vehicle.", examples=[{"radius_m": 0.5}]
    )
    planner: PlannerSettings = Field(
        default_factory=PlannerSettings,
        description="Algorithm and tuning.",
        examples=[{"algorithm": "astar_apf"}],
    )


class Waypoint(BaseModel):
    """A point of the path with its arrival time."""

    x: float = Field(description="x in metres (local map) or longitude in degrees (GeoJSON map).")
    y: float = Field(description="y in metres (local map) or latitude in degrees (GeoJSON map).")
    t: float = Field(description="Arrival time in seconds after the start, at cruise speed.")


class PlanMetrics(BaseModel):
    """Figures of the final path, measured exactly against the polygons."""

    length_m: float = Field(description="Path length in metres.", examples=[555.0])
    min_clearance_m: float | None = Field(
        description="Smallest distance from the path to an obstacle, metres; null if none.",
        examples=[2.97],
    )
    mean_clearance_m: float | None = Field(
        description="Mean distance along the path to the nearest obstacle, metres; null if none.",
        examples=[15.2],
    )
    waypoint_count: int = Field(description="Number of waypoints.", examples=[8])
    max_turn_deg: float = Field(description="Largest heading change at a waypoint, degrees.")
    flight_time_s: float = Field(description="Flight time at cruise speed, seconds.")
    planning_ms: float = Field(description="The planner's own time, milliseconds.")
    expanded_nodes: int = Field(description="Search nodes expanded (A*) or APF steps.")
    detours_tried: int = Field(description="APF local detours attempted.")
    detours_kept: int = Field(description="APF local detours kept (valid and clearer).")


class FieldError(BaseModel):
    """One validation failure."""

    field: str = Field(description="Where, as a path into the request body.", examples=["start"])
    message: str = Field(description="What is wrong.")
    type: str = Field(description="Kind of failure (pydantic's error type).")


class Problem(BaseModel):
    """An error, as application/problem+json (RFC 9457), with a stable code."""

    type: str = Field(
        description="URI of the problem type.", examples=["urn:skyroute:problem:start_in_obstacle"]
    )
    title: str = Field(description="Short summary of the problem type.")
    status: int = Field(description="HTTP status code.", examples=[422])
    detail: str = Field(description="What happened in this case.")
    code: str = Field(description="Stable machine-readable code.", examples=["start_in_obstacle"])
    field: str | None = Field(None, description="The offending request field, if one is.")
    instance: str | None = Field(None, description="The request path.")
    obstacle_id: str | None = Field(None, description="The obstacle involved, if one is.")
    errors: list[FieldError] | None = Field(None, description="All validation failures.")


class BaselineResult(BaseModel):
    """A baseline planner's outcome on the same problem: its metrics or its error."""

    algorithm: AlgorithmName = Field(description="The baseline algorithm.")
    status: PlanStatusName | None = Field(None, description="How the run ended.")
    reached: bool = Field(description="Whether the baseline reached the goal.")
    metrics: PlanMetrics | None = Field(None, description="Its figures, if it produced a path.")
    error: Problem | None = Field(None, description="Why it failed, if it did.")


class PlanResponse(BaseModel):
    """A plan: time-stamped waypoints in the request's frame, metrics, baselines."""

    map_id: str = Field(description="The map's id, usable as map_id in later requests.")
    frame: FrameName = Field(description="local (metres) or wgs84 (lon/lat degrees).")
    algorithm: AlgorithmName = Field(description="The algorithm that made the plan.")
    status: PlanStatusName = Field(description="How the run ended; 'reached' is success.")
    reached: bool = Field(description="Whether the path ends at the goal.")
    waypoints: list[Waypoint] = Field(description="The path from start to goal, timed.")
    metrics: PlanMetrics = Field(description="Figures of the path.")
    baselines: dict[str, BaselineResult] = Field(
        default_factory=dict, description="Per requested baseline algorithm."
    )


class BatchItem(BaseModel):
    """One pair's outcome: a plan or an error."""

    index: int = Field(description="Position of the pair in the request.")
    id: str | None = Field(None, description="The pair's id from the request.")
    status: PlanStatusName | None = Field(None, description="How the run ended (if planned).")
    reached: bool = Field(False, description="Whether the path ends at the goal.")
    waypoints: list[Waypoint] | None = Field(None, description="The timed path (if planned).")
    metrics: PlanMetrics | None = Field(None, description="Figures of the path (if planned).")
    error: Problem | None = Field(None, description="Why the pair failed (if it did).")


class BatchResponse(BaseModel):
    """The outcomes of a batch, in request order."""

    map_id: str = Field(description="The map's id (as requested, or the inline map's hash).")
    frame: FrameName = Field(description="local (metres) or wgs84 (lon/lat degrees).")
    succeeded: int = Field(description="Pairs that produced a plan.")
    failed: int = Field(description="Pairs that ended in an error.")
    results: list[BatchItem] = Field(description="One outcome per pair, in request order.")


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


class LineStringFeature(BaseModel):
    """The plan as a GeoJSON Feature with a LineString (format=geojson)."""

    model_config = ConfigDict(extra="allow")
    type: Literal["Feature"]
    geometry: dict[str, Any]
    properties: dict[str, Any]


class QGCPlanDocument(BaseModel):
    """A QGroundControl .plan file (format=qgc_plan)."""

    model_config = ConfigDict(extra="allow")
    fileType: Literal["Plan"] = Field(description="Always 'Plan'.")  # noqa: N815 (QGC's key)
    mission: dict[str, Any] = Field(description="The mission: items, speeds, home position.")


class Health(BaseModel):
    """Liveness."""

    status: Literal["alive"] = Field(description="Always 'alive'.")


class Readiness(BaseModel):
    """Readiness: the kernels are compiled and the demo map is registered."""

    status: Literal["ready"] = Field(description="Always 'ready' (else a 503 problem).")
    warm_up_ms: float = Field(description="Time the warm-up took, milliseconds.")
