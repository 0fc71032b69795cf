"""POST /v1/plan: the request and the answer in each format (settings: ``schemas.tuning``)."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from service.schemas.common import (
    AlgorithmName,
    Endpoint,
    Flag,
    FrameName,
    OutputFormat,
    PlanStatusName,
)
from service.schemas.maps import MapReference
from service.schemas.problems import Problem
from service.schemas.tracks import MovingObstacleIn, SeparationOut
from service.schemas.tuning import PlannerSettings, PlanUAVSettings
from service.schemas.utm import Volume4D
from service.schemas.zone_terms import Authorizations, DepartureAt

__all__ = [
    "BaselineResult",
    "LineStringFeature",
    "PlanMetrics",
    "PlanRequest",
    "PlanResponse",
    "QGCPlanDocument",
    "Waypoint",
    "Waypoint3D",
]

_PLAN_EXAMPLE: dict[str, Any] = {
    "map_id": "demo",
    "start": [8, 8],
    "goal": [392, 388],
    "compare": ["astar"],
}


class PlanRequest(MapReference):
    """One plan from start to goal, with optional baseline comparison and output format."""

    model_config = ConfigDict(json_schema_extra={"examples": [_PLAN_EXAMPLE]})
    start: Endpoint
    goal: Endpoint
    uav: PlanUAVSettings = Field(
        default_factory=PlanUAVSettings, description="The vehicle.", examples=[{"radius_m": 0.5}]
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
    moving_obstacles: list[MovingObstacleIn] = Field(
        default_factory=list,
        max_length=10_000,
        description="Obstacles that move (other UAVs, helicopters, cranes): the plan keeps its "
        "separation from each at every instant (the service's max_tracks setting caps their "
        "number).",
        examples=[
            [
                {
                    "id": "uav-7",
                    "radius_m": 0.5,
                    "t": 0.0,
                    "position": [300.0, 80.0],
                    "velocity": [-4.0, 0.0],
                },
            ]
        ],
    )
    format: OutputFormat = Field(
        "json",
        description="json (this schema), geojson (Feature LineString with per-point times, "
        "always WGS84 lon/lat as RFC 7946 requires), qgc_plan (QGroundControl .plan) or wpl "
        "(MAVLink QGC WPL 110 text). The last three need lon/lat: on a local map without an "
        "origin they are refused (422 format_needs_georeference) before any planning.",
        examples=["json"],
    )
    deconflict: Flag = Field(
        False,
        description="Plan around the map's active airspace intents as moving obstacles: "
        "those in the airspace between departure and the planner's horizon (other API keys' "
        "intents are named reserved-<n> in the separations; an intent sent as extents is the "
        "discs covering each volume, while it is open). The answer then carries the plan's "
        "F3548 volumes, checked against every active intent: where they meet one, the plan "
        "departs later (departure_at in the answer), so that posting its waypoints with that "
        "departure_at is accepted unless the airspace changed meanwhile; 409 "
        "airspace_not_clear when no plan clears within a few attempts and the planner's "
        "horizon.",
        examples=[True],
    )
    departure_at: DepartureAt = None
    authorizations: Authorizations = Field(default_factory=list)


class Waypoint(BaseModel):
    """A point of the path with its time; a wait is two waypoints at one position."""

    x: float = Field(description="x in metres (local map) or longitude in degrees (GeoJSON map).")
    y: float = Field(description="y in metres (local map) or latitude in degrees (GeoJSON map).")
    t: float = Field(description="Time at this point, seconds from departure (t = 0).")


class Waypoint3D(BaseModel):
    """A point of a plan with its height and time; a wait is two waypoints at one place.

    A vertical leg (take-off and climb at the start, descent and landing at the goal) is two
    waypoints at one x, y with different z.
    """

    x: float = Field(description="x in metres (local map) or longitude in degrees (GeoJSON map).")
    y: float = Field(description="y in metres (local map) or latitude in degrees (GeoJSON map).")
    z: float = Field(
        description="Height above ground, metres: the level and the vertical legs of a plan at "
        "a level; the cruise height (uav.cruise_altitude_m) throughout a flat plan.",
        examples=[30.0],
    )
    t: float = Field(description="Time at this point, seconds from departure (t = 0).")


class PlanMetrics(BaseModel):
    """Figures of the final path, measured exactly against the polygons.

    A path that stops short of the goal (reached false: apf in a local minimum) is measured as
    far as it goes: its length and flight time are of that part, and arrival_s is null.
    """

    length_m: float = Field(
        description="Horizontal path length in metres (the vertical legs are climb_m and "
        "descent_m); where reached is false, of the part before the run stopped short of the "
        "goal, not of a flight to it.",
        examples=[555.0],
    )
    min_clearance_m: float | None = Field(
        description="Smallest distance from the path to an obstacle, metres; null if none. For "
        "a plan at a level: the exact least distance in 3D from the flown path (its level "
        "stretches and vertical legs) to the buildings and no-fly zones that hold for it, each "
        "its footprint from its underside to its top (nearest_obstacle says whether it was "
        "beside, below or above; min_clearance_horizontal_m is the horizontal figure).",
        examples=[2.97],
    )
    mean_clearance_m: float | None = Field(
        description="Mean distance along the path to the nearest obstacle, metres (exact "
        "distance at the middle of each piece of at most 0.5 m, weighted by length); null if "
        "none. For a plan at a level: in 3D, as min_clearance_m, over the flown path, its "
        "vertical legs included, weighted by the length flown in 3D.",
        examples=[15.2],
    )
    soft_zone_length_m: float = Field(
        0.0,
        description="Horizontal length of the path inside soft zones, metres (exact, on the "
        "polygons; of the zones the flight meets in its heights and, with zone terms, holding "
        "for it).",
        examples=[12.5],
    )
    weighted_length_m: float | None = Field(
        None,
        description="length_m plus, for each soft zone, its weight times the length inside it: "
        "what the planner minimises. Equal to length_m without soft zones.",
        examples=[567.5],
    )
    danger_share: float = Field(
        0.0,
        description="Share of the path's length (0..1) closer to an obstacle than the danger "
        "distance (exact distance at the middle of each piece of at most 0.5 m). For a plan at "
        "a level: in 3D, as min_clearance_m, a share of the length flown in 3D (vertical legs "
        "included).",
        examples=[0.17],
    )
    waypoint_count: int = Field(description="Number of waypoints.", examples=[8])
    max_turn_deg: float = Field(description="Largest heading change at a waypoint, degrees.")
    flight_time_s: float = Field(
        description="Time to fly the path at cruise speed, seconds, with the climbs and descents "
        "of a plan at a level; where reached is false, of the part before the run stopped (no "
        "arrival: see arrival_s)."
    )
    planning_ms: float = Field(description="The planner's own time, milliseconds.")
    expanded_nodes: int = Field(description="Search nodes expanded (A*) or APF steps.")
    detours_tried: int = Field(description="APF local detours attempted.")
    detours_kept: int = Field(description="APF local detours kept (valid and clearer).")
    min_separation_m: float | None = Field(
        None,
        description="Smallest centre-to-centre distance to any moving obstacle, metres; null "
        "without moving obstacles.",
        examples=[7.4],
    )
    separations: list[SeparationOut] = Field(
        default_factory=list, description="The closest approach to each moving obstacle."
    )
    wait_s: float = Field(0.0, description="Time spent waiting in place, seconds.")
    arrival_s: float | None = Field(
        None,
        description="Arrival time at the goal, seconds from departure; null where the path does "
        "not reach the goal.",
        examples=[142.5],
    )
    zone_wait_s: float | None = Field(
        None,
        description="Seconds waited in place while a zone with active periods that the path "
        "crosses later holds; given where the plan was made by the time-aware planner with "
        "such zones kept out of only while they hold (it waited for a zone, or passed before "
        "one opened or after it closed), null where no zone was planned in time.",
        examples=[20.0],
    )
    cruise_m: float | None = Field(
        None,
        description="The level the plan cruises at, metres above ground (a plan that changes "
        "level within the flight: its highest; a flat plan: the cruise height it is written at).",
        examples=[30.0],
    )
    climb_m: float | None = Field(
        None,
        description="Metres climbed on the vertical legs of a plan at a level; null for a flat "
        "plan (its take-off and landing are the autopilot's).",
        examples=[30.0],
    )
    descent_m: float | None = Field(
        None,
        description="Metres descended on the vertical legs of a plan at a level; null for a "
        "flat plan.",
        examples=[30.0],
    )
    min_clearance_horizontal_m: float | None = Field(
        None,
        description="For a plan at a level: the smallest horizontal distance from each level "
        "stretch to what reaches its level (what the level's map keeps clear; the vertical "
        "legs keep the required clearance from what they pass), metres; null for a flat plan "
        "(min_clearance_m is horizontal there) or where nothing reaches.",
        examples=[4.5],
    )
    clearance_3d_m: float | None = Field(
        None,
        deprecated=True,
        description="Kept for compatibility: min_clearance_m of a plan at a level (the least "
        "distance in 3D), the same value; null for a flat plan. Read min_clearance_m.",
        examples=[8.0],
    )
    nearest_obstacle: Literal["beside", "below", "above"] | None = Field(
        None,
        description="For a plan at a level, where the obstacle at min_clearance_m was: beside "
        "the UAV (it reaches the UAV's height), below it (the UAV flies over its top) or above "
        "it (under its underside); null for a flat plan or where nothing is near.",
        examples=["below"],
    )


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
    waypoints: list[Waypoint3D] = Field(
        description="The path from the start to the goal, with heights, timed (where reached "
        "is false, to where the run stopped)."
    )
    metrics: PlanMetrics = Field(description="Figures of the path.")
    baselines: dict[str, BaselineResult] = Field(
        default_factory=dict, description="Per requested baseline algorithm."
    )
    departure_at: float | None = Field(
        None,
        description="deconflict only: when the plan departs, UNIX seconds (the request's "
        "departure_at, or later where the plan's volumes met an intent's then); post the "
        "waypoints with it.",
        examples=[1_800_000_000.0],
    )
    volumes: list[Volume4D] | None = Field(
        None,
        description="deconflict only: the ASTM F3548 volumes posting the waypoints makes "
        "(WGS84, W84 altitudes, RFC 3339), clear of every active intent when planned; null "
        "on a local map without an origin.",
    )
    reserved_area_time_m2s: float | None = Field(
        None,
        description="deconflict only: the area x time those volumes reserve, m^2 s.",
        examples=[152_000.0],
    )


class LineStringFeature(BaseModel):
    """The plan as a GeoJSON Feature with a LineString (format=geojson), in WGS84 lon/lat.

    Coordinates are ``[lon, lat]`` on every map (RFC 7946): a local map is georeferenced by
    its ``origin``. ``properties.times`` holds the seconds from departure of each point.
    """

    model_config = ConfigDict(extra="allow")
    type: Literal["Feature"]
    geometry: dict[str, Any]
    properties: dict[str, Any]


class QGCPlanDocument(BaseModel):
    """A QGroundControl .plan file (format=qgc_plan)."""

    model_config = ConfigDict(extra="allow")
    fileType: Literal["Plan"] = Field(description="Always 'Plan'.")  # noqa: N815 (QGC's key)
    mission: dict[str, Any] = Field(description="The mission: items, speeds, home position.")
