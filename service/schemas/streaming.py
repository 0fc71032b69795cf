"""The replanning endpoints: the stream's request, its events, and the WebSocket messages.

``POST /v1/replan/stream`` answers ``text/event-stream``; each event has a name (``plan``,
``replan``, ``progress``, ``done``, ``error``), an id (its sequence number from 0, for
``Last-Event-ID``) and JSON data of the model named after it here. ``WS /v1/replan/ws`` speaks
JSON messages with a ``type``: the client sends ``start``, ``observation``, ``position``,
``zone`` and ``ping``; the server sends ``plan``, ``replan``, ``error`` and ``pong``.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, Field

from service.schemas.common import Coordinate, Flag, Point, StrictModel
from service.schemas.maps import MapReference, ObstacleIn
from service.schemas.plan import PlanMetrics, Waypoint, Waypoint3D
from service.schemas.problems import Problem
from service.schemas.tracks import MovingObstacleIn, SeparationOut
from service.schemas.tuning import PlannerSettings, PlanUAVSettings
from service.schemas.zone_terms import Authorizations, DepartureAt

__all__ = [
    "STREAM_EVENTS",
    "DoneData",
    "FlightMetrics",
    "ObservationMessage",
    "PingMessage",
    "PlanData",
    "PositionMessage",
    "ProgressData",
    "PublishedZoneIn",
    "ReplanData",
    "ReplanReasonOut",
    "ReplanStreamRequest",
    "SessionStart",
    "SimulationSettings",
    "TimedPlan",
    "ZoneIn",
    "ZoneMessage",
]

Seconds = Annotated[float, Field(strict=True, allow_inf_nan=False)]
_UAV = (
    "The vehicle. With a vertical envelope (altitude, or on a map with heights) the flight is "
    "flown at its preferred cruise (flat among the movers, obstacles walls), its plans' "
    "waypoints carry that z, and a mover whose band of heights it cannot meet is left out."
)
ReplanMethod = Literal["apf_detour", "replan"]
FlightStatus = Literal["reached", "no_safe_plan", "timeout", "inside_zone"]
ReplanCause = Literal["conflict", "off_plan", "zone_published"]
_ZONE_AT = (
    "A no-fly zone an authority publishes during the flight (an accident, a fire), as a local "
    "map's obstacles are given (on a GeoJSON map its polygon in [lon, lat]; every coordinate "
    "finite and within the map's extent plus SKYROUTE_TRACK_EXTENT_MARGIN_M). From its time on "
    "the flight plans on the map with it, if it holds from then to the planner's horizon and "
    "reaches the flight's cruise; where the rest of the plan meets it the flight replans from "
    "where the UAV is (reason cause zone_published). A UAV within its clearance there cannot "
    "plan out: a stream ends with status inside_zone, a session answers the error inside_zone "
    "and keeps its plan and map."
)


class ZoneIn(ObstacleIn):
    """A published no-fly zone: a local map's obstacle of kind no_fly, with its id."""

    id: str = Field(
        min_length=1, max_length=200, description="Name of the zone.", examples=["fire-1"]
    )
    kind: Literal["no_fly"] = Field(
        "no_fly", description="Always no_fly: a published zone is hard.", examples=["no_fly"]
    )
    polygon: list[tuple[Coordinate, Coordinate]] = Field(
        min_length=3,
        max_length=10_000,
        description="Exterior ring in the map's frame: [[x, y], ...] metres on a local map, "
        "[[lon, lat], ...] on a GeoJSON map; the closing point may be left out.",
        examples=[[[40, 40], [60, 40], [60, 60], [40, 60]]],
    )
    holes: list[
        Annotated[list[tuple[Coordinate, Coordinate]], Field(min_length=3, max_length=10_000)]
    ] = Field(default_factory=list, max_length=100, description="Interior rings, as the polygon.")


class PublishedZoneIn(StrictModel):
    """A zone of a stream's published_zones: when it is published, and the zone."""

    at_s: Seconds = Field(ge=0, description="When it is published, seconds from departure.")
    zone: ZoneIn = Field(description=_ZONE_AT)


class SimulationSettings(StrictModel):
    """How the closed loop is flown."""

    dt_s: Seconds = Field(0.5, ge=0.05, le=10, description="Simulation step, seconds.")
    horizon_s: Seconds = Field(
        30.0, gt=0, le=600, description="How far ahead each step checks the plan, seconds."
    )
    observe: Literal["history", "full"] = Field(
        "history",
        description="history: the UAV sees the samples up to now and predicts by constant "
        "velocity from the last two; full: it knows the true tracks.",
    )
    realtime: Flag = Field(
        False, description="Pace the events at the simulation's clock (demos); else at once."
    )
    progress_every: int = Field(
        10, ge=1, le=10_000, description="Steps between two progress events."
    )
    max_steps: int = Field(
        5_000, ge=1, le=100_000, description="Step limit; past it the flight ends as timeout."
    )


class ReplanStreamRequest(MapReference):
    """A plan request plus the obstacles' true tracks and how to simulate the flight.

    A resumed stream (Last-Event-ID) flies the request again: give departure_at for it to
    meet the same zones as the first one did.
    """

    start: Point
    goal: Point
    uav: PlanUAVSettings = Field(default_factory=PlanUAVSettings, description=_UAV)
    planner: PlannerSettings = Field(
        default_factory=PlannerSettings, description="Algorithm and tuning."
    )
    moving_obstacles: list[MovingObstacleIn] = Field(
        default_factory=list,
        max_length=10_000,
        description="The true tracks (what the obstacles really do); the UAV sees them as "
        "'simulation.observe' says.",
    )
    simulation: SimulationSettings = Field(
        default_factory=SimulationSettings, description="Step, horizon, observation, pacing."
    )
    departure_at: DepartureAt = None
    authorizations: Authorizations = Field(default_factory=list)
    published_zones: list[PublishedZoneIn] = Field(
        default_factory=list,
        max_length=1_000,
        description="No-fly zones published during the flight, each taken at its at_s (at "
        "most SKYROUTE_MAX_PUBLISHED_ZONES).",
    )


class TimedPlan(BaseModel):
    """A plan: waypoints with absolute times (seconds from departure) and its figures."""

    waypoints: list[Waypoint3D] | list[Waypoint] = Field(
        description="The path, timed; a wait is two waypoints. With z (metres above ground, "
        "the cruise) when the flight has a vertical envelope, as POST /v1/plan's answer."
    )
    metrics: PlanMetrics = Field(description="Figures of the plan.")


class ReplanReasonOut(BaseModel):
    """Why the plan changed: the predicted conflict, and what fixed it."""

    obstacle_id: str | None = Field(description="The obstacle of the predicted conflict.")
    conflict_time_s: float | None = Field(description="When the conflict was predicted, s.")
    predicted_distance_m: float | None = Field(description="The predicted separation then, metres.")
    method: str = Field(description="apf_detour (a local detour) or replan (a fresh plan).")
    took_ms: float = Field(description="Time the replanning step took, milliseconds.")
    cause: ReplanCause = Field(
        description="Why: conflict (a predicted loss of separation from obstacle_id), off_plan "
        "(the UAV left its plan) or zone_published (the plan met the zone obstacle_id, "
        "published during the flight).",
    )


class PlanData(BaseModel):
    """Event ``plan``: the first plan, made at departure."""

    time_s: float = Field(description="Simulation time, seconds from departure.")
    plan: TimedPlan


class ReplanData(BaseModel):
    """Event ``replan``: a new plan from the UAV's position at ``time_s``, and why."""

    time_s: float = Field(description="Simulation time of the replan, seconds.")
    plan: TimedPlan
    reason: ReplanReasonOut


class ProgressData(BaseModel):
    """Event ``progress``: where the UAV is (every ``progress_every`` steps)."""

    step: int = Field(description="Simulation step.")
    time_s: float = Field(description="Simulation time, seconds.")
    position: tuple[float, float] = Field(description="UAV position in the map's frame.")


def _absent(value: object) -> bool:
    """A flat flight's height figures are left out of its answer (as before heights)."""
    return value is None


class FlightMetrics(BaseModel):
    """Figures of the flown path (and, with a vertical envelope, of its height profile)."""

    length_m: float = Field(description="Flown length, metres.")
    min_clearance_m: float | None = Field(
        description="Closest to a static obstacle, metres (in 3D for a flight at a level, each "
        "obstacle from its underside to its top)."
    )
    min_separation_m: float | None = Field(description="Closest to any mover, metres.")
    separations: list[SeparationOut] = Field(description="Closest approach to each mover.")
    replans: int = Field(description="Plan changes during the flight.")
    arrival_s: float | None = Field(description="Arrival time at the goal, seconds (if any).")
    collisions: int = Field(description="Movers it came closer to than the sum of the radii.")
    separation_losses: int = Field(
        description="Movers it came closer to than the required separation (UAV radius + "
        "obstacle radius + safety distance)."
    )
    steps: int = Field(description="Simulation steps flown.")
    cruise_m: float | None = Field(
        None,
        exclude_if=_absent,
        description="The level flown, metres above ground (the highest height of the flown "
        "path); left out for a flat flight, as every figure below.",
        examples=[30.0],
    )
    climb_m: float | None = Field(
        None, exclude_if=_absent, description="Metres climbed along the flown path."
    )
    descent_m: float | None = Field(
        None, exclude_if=_absent, description="Metres descended along the flown path."
    )
    clearance_3d_m: float | None = Field(
        None,
        exclude_if=_absent,
        description="Deprecated: the same value as min_clearance_m for a flight at a level "
        "(the least distance in 3D from the flown path to the map's buildings and no-fly "
        "zones, each from its underside to its top, metres); left out where nothing is near.",
    )
    nearest_obstacle: Literal["beside", "below", "above"] | None = Field(
        None,
        exclude_if=_absent,
        description="Where the obstacle at clearance_3d_m was, as in a plan's metrics.",
    )


class DoneData(BaseModel):
    """Event ``done``: how the flight ended, its path with times, and its figures."""

    status: FlightStatus = Field(
        description="reached, no_safe_plan (no plan keeps the separation from a conflict that "
        "is imminent, or out of a published zone the plan meets), timeout (the step limit) or "
        "inside_zone (a zone was published where the UAV is: no plan leaves it)."
    )
    detail: str | None = Field(None, description="Why the flight ended so, if not reached.")
    waypoints: list[Waypoint3D] | list[Waypoint] = Field(
        description="The flown path, timed. With z (metres above ground: the climb, the level "
        "and the descent flown) when the flight has a vertical envelope, as its plans' "
        "waypoints."
    )
    metrics: FlightMetrics


STREAM_EVENTS: dict[str, type[BaseModel]] = {
    "plan": PlanData,
    "replan": ReplanData,
    "progress": ProgressData,
    "done": DoneData,
    "error": Problem,
}


# --- WebSocket session messages --------------------------------------------------------------


class SessionStart(MapReference):
    """Client message ``start``: the problem of the session (answered with ``plan``)."""

    type: Literal["start"]
    start: Point
    goal: Point
    uav: PlanUAVSettings = Field(default_factory=PlanUAVSettings, description=_UAV)
    planner: PlannerSettings = Field(
        default_factory=PlannerSettings, description="Algorithm and tuning."
    )
    moving_obstacles: list[MovingObstacleIn] = Field(
        default_factory=list, max_length=10_000, description="Tracks known at the start."
    )
    departure_at: DepartureAt = None
    authorizations: Authorizations = Field(default_factory=list)


class ObservationMessage(StrictModel):
    """Client message ``observation``: where an obstacle was seen, and when."""

    type: Literal["observation"]
    obstacle_id: str = Field(min_length=1, max_length=200, description="The obstacle.")
    radius_m: float = Field(strict=True, allow_inf_nan=False, gt=0, le=10_000)
    t: Seconds = Field(description="Seconds from departure.")
    position: Point


class PositionMessage(StrictModel):
    """Client message ``position``: where the UAV is, and when."""

    type: Literal["position"]
    t: Seconds = Field(description="Seconds from departure.")
    position: Point


class ZoneMessage(StrictModel):
    """Client message ``zone``: a no-fly zone published now (answered as an observation is)."""

    type: Literal["zone"]
    t: Seconds = Field(description="When it is published, seconds from departure.")
    zone: ZoneIn = Field(description=_ZONE_AT)


class PingMessage(StrictModel):
    """Client message ``ping``: answered with ``pong`` (liveness, or a sync point in tests)."""

    type: Literal["ping"]
