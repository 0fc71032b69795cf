"""POST /v1/fleet/plan: many missions on one map, deconflicted in priority order.

Times: a mission's ``departure_s`` is seconds on the fleet's clock, whose zero is
``departure_at`` (UNIX seconds, default now); each plan's waypoint ``t`` is seconds after its
own mission's departure, as in a plan's answer.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from service.schemas.common import Flag, FrameName, Number, PlanStatusName, Point, StrictModel
from service.schemas.intent_answers import IntentResponse
from service.schemas.maps import MapReference
from service.schemas.plan import PlanMetrics, Waypoint3D
from service.schemas.problems import Problem
from service.schemas.tuning import PlannerSettings, PlanUAVSettings
from service.schemas.zone_terms import Authorizations

__all__ = ["FleetPlanItem", "FleetRequest", "FleetReservation", "FleetResponse", "MissionIn"]

MethodName = Literal["solo", "level", "time_aware", "ground_delay", "cleared"]


class MissionIn(StrictModel):
    """One UAV's trip."""

    id: str = Field(
        min_length=1, max_length=200, description="Unique in the fleet.", examples=["d1"]
    )
    start: Point
    goal: Point
    departure_s: Number = Field(
        0.0, ge=0, le=86_400, description="Departure on the fleet's clock, seconds.", examples=[0]
    )
    priority: int = Field(
        0,
        strict=True,
        ge=-1_000_000,
        le=1_000_000,
        description="Higher plans first (ties: request order); the first keeps its solo plan.",
        examples=[1],
    )
    uav: PlanUAVSettings = Field(
        default_factory=PlanUAVSettings,
        description="The vehicle. Its plan is flat, flown at its cruise height (altitude's "
        "cruise_m, else cruise_altitude_m); altitude's min_m to max_m (else the default "
        "envelope, 20-120 m) are the levels it may be moved to (the service's "
        "fleet_level_step_m).",
        examples=[{"radius_m": 0.5}],
    )
    authorizations: Authorizations = Field(default_factory=list)


_MISSIONS: list[dict[str, Any]] = [
    {"id": "east", "start": [8, 200], "goal": [392, 200]},
    {"id": "north", "start": [200, 8], "goal": [200, 392], "departure_s": 2},
]
_EXAMPLE: dict[str, Any] = {"map_id": "demo", "missions": _MISSIONS}


class FleetRequest(MapReference):
    """The missions of a fleet on one map, and how to plan them."""

    model_config = ConfigDict(json_schema_extra={"examples": [_EXAMPLE]})
    missions: list[MissionIn] = Field(
        min_length=1,
        max_length=10_000,
        description="The missions (the service's max_batch_size setting caps their number).",
        examples=[_MISSIONS],
    )
    planner: PlannerSettings = Field(
        default_factory=PlannerSettings,
        description="Algorithm and tuning, for every mission.",
        examples=[{"algorithm": "astar_apf"}],
    )
    departure_at: Number | None = Field(
        None,
        ge=0,
        description="UNIX seconds of the fleet clock's zero; defaults to now. The zones with "
        "active periods that hold for a mission are those of its own departure, departure_at "
        "plus its departure_s (as POST /v1/plan's departure_at decides them).",
    )
    avoid_intents: Flag = Field(
        True,
        description="Plan around the map's active airspace intents too (those in the airspace "
        "from the first departure to the last one's horizon, as a deconflicted plan reads them).",
        examples=[True],
    )

    reserve: Flag = Field(
        False,
        description="Reserve the plans as airspace intents (F3548 operational intents, state "
        "Accepted, priority 0, the caller's): all of them, or none. Each mission, in priority "
        "order, is planned so that its volumes clear the active intents and the volumes of the "
        "missions before it (a later departure where they must; its method 'cleared'), then "
        "all are accepted at once, atomically across replicas; each planned mission's answer "
        "carries its intent. If one meets an intent accepted meanwhile, none is stored and "
        "reservation.problem names the mission (missions[i]) and the intent met. If any "
        "mission fails to plan, none is reserved either (reservation.problem is its problem): "
        "the fleet was asked for as one reservation, and a part of it would hold airspace the "
        "failed missions may need to be planned again through; send the fleet again without "
        "them to reserve the rest. With reserve the intents are always planned around.",
        examples=[False],
    )

    @model_validator(mode="after")
    def _unique_ids(self) -> FleetRequest:
        ids = [mission.id for mission in self.missions]
        if len(set(ids)) != len(ids):
            raise ValueError("mission ids must be unique")
        return self


class FleetPlanItem(BaseModel):
    """One mission's deconflicted plan (in a plan answer's shape), or its problem."""

    index: int = Field(description="Position of the mission in the request.")
    id: str = Field(description="The mission's id.")
    departure_s: float = Field(description="Its departure on the fleet's clock, seconds.")
    method: MethodName | None = Field(
        None,
        description="solo (its solo plan was clear), level (its solo plan, clear at another "
        "cruise level: cruise_m), time_aware (planned around the others' tracks near its "
        "height), ground_delay (its solo path, flown later after a wait at the start) or "
        "cleared (reserve: planned so that its volumes clear the others', departing later "
        "where they must).",
    )
    cruise_m: float | None = Field(
        None,
        description="The cruise height it flies at, metres above ground (if planned): its own "
        "(uav.altitude.cruise_m, else uav.cruise_altitude_m), or with method level the level "
        "it was moved to. Its volumes' band, and its separation from the others, are there.",
        examples=[30.0],
    )
    status: PlanStatusName | None = Field(None, description="How the run ended (if planned).")
    reached: bool = Field(False, description="Whether the path ends at the goal.")
    waypoints: list[Waypoint3D] | None = Field(
        None, description="The timed path (if planned), each waypoint's z at cruise_m."
    )
    metrics: PlanMetrics | None = Field(None, description="Figures of the path (if planned).")
    delay_s: float | None = Field(None, description="Arrival later than its solo plan's, s.")
    extra_length_m: float | None = Field(None, description="Length beyond its solo plan's, m.")
    departure_at: float | None = Field(
        None,
        description="Its departure, UNIX seconds: departure_at + departure_s (reserve: when its "
        "volumes clear).",
    )
    error: Problem | None = Field(None, description="Why it has no plan (if it has none).")
    intent: IntentResponse | None = Field(
        None, description="reserve: its intent as accepted (id, ovn, operational_intent)."
    )


class FleetReservation(BaseModel):
    """What ``reserve`` did: every plan accepted as an intent, or none (and why)."""

    reserved: bool = Field(description="Whether every mission's intent was accepted.")
    intents: int = Field(description="Intents stored: every mission's, or 0.")
    problem: Problem | None = Field(
        None,
        description="Why none was stored: intent_conflict naming the mission (missions[i]) "
        "and the intent it met, or the problem of a mission that failed to plan.",
    )


class FleetResponse(BaseModel):
    """Every mission's outcome, and the fleet's figures."""

    map_id: str = Field(description="The map's id.")
    frame: FrameName = Field(description="local (metres) or wgs84 (lon/lat degrees).")
    departure_at: float = Field(description="UNIX seconds of the fleet clock's zero.")
    planned: int = Field(description="Missions with a deconflicted plan.")
    failed: int = Field(description="Missions with a problem instead.")
    makespan_s: float = Field(description="Earliest departure to latest arrival, seconds.")
    solo_conflicts: int = Field(
        description="Conflicting pairs among the solo plans (and solo plans and intents); "
        "with reserve, pairs whose volumes meet."
    )
    conflicts: int = Field(
        description="Conflicting pairs among the returned plans and the intents, checked "
        "exactly (height bands nearer than fleet_vertical_separation_m and a closest approach "
        "below both radii plus the larger safety distance, or the horizontal separation; with "
        "reserve, volumes that meet, exactly in 4D): 0."
    )
    intents_avoided: int = Field(description="Active airspace intents planned around.")
    planning_ms: float = Field(description="Time to plan the whole fleet, milliseconds.")
    plans: list[FleetPlanItem] = Field(description="One per mission, in request order.")
    reservation: FleetReservation | None = Field(
        None, description="With reserve: what was stored (else null)."
    )
