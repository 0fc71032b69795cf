"""POST /v1/plan/batch: many start/goal pairs on one map, and one outcome per pair."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from service.schemas.common import Endpoint, FrameName, PlanStatusName, StrictModel
from service.schemas.maps import MapReference
from service.schemas.plan import PlanMetrics, Waypoint3D
from service.schemas.problems import Problem
from service.schemas.tracks import MovingObstacleIn
from service.schemas.tuning import PlannerSettings, PlanUAVSettings
from service.schemas.zone_terms import Authorizations, DepartureAt

__all__ = ["BatchItem", "BatchPair", "BatchRequest", "BatchResponse"]


class BatchPair(StrictModel):
    """One start/goal pair of a batch."""

    id: str | None = Field(
        None, max_length=200, description="Caller's name for the pair.", examples=["drone-7"]
    )
    start: Endpoint
    goal: Endpoint


class BatchRequest(MapReference):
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
    uav: PlanUAVSettings = Field(
        default_factory=PlanUAVSettings, description="The vehicle.", examples=[{"radius_m": 0.5}]
    )
    planner: PlannerSettings = Field(
        default_factory=PlannerSettings,
        description="Algorithm and tuning.",
        examples=[{"algorithm": "astar_apf"}],
    )
    moving_obstacles: list[MovingObstacleIn] = Field(
        default_factory=list,
        max_length=10_000,
        description="Moving obstacles every pair's plan keeps its separation from (pairs are "
        "planned independently: they do not avoid each other; see /v1/fleet for that).",
    )
    departure_at: DepartureAt = None  # one departure and one set for every pair
    authorizations: Authorizations = Field(default_factory=list)


class BatchItem(BaseModel):
    """One pair's outcome: a plan or an error."""

    index: int = Field(description="Position of the pair in the request.")
    id: str | None = Field(None, description="The pair's id from the request.")
    status: PlanStatusName | None = Field(None, description="How the run ended (if planned).")
    reached: bool = Field(False, description="Whether the path ends at the goal.")
    waypoints: list[Waypoint3D] | None = Field(
        None, description="The timed path with heights (if planned)."
    )
    metrics: PlanMetrics | None = Field(None, description="Figures of the path (if planned).")
    error: Problem | None = Field(None, description="Why the pair failed (if it did).")


class BatchResponse(BaseModel):
    """The outcomes of a batch, in request order."""

    map_id: str = Field(description="The map's id (as requested, or the inline map's hash).")
    frame: FrameName = Field(description="local (metres) or wgs84 (lon/lat degrees).")
    succeeded: int = Field(description="Pairs that produced a plan.")
    failed: int = Field(description="Pairs that ended in an error.")
    results: list[BatchItem] = Field(description="One outcome per pair, in request order.")
