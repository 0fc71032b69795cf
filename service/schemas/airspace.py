"""Airspace intents: a plan kept as a 4D path (waypoints with times) that later plans avoid.

Times: ``departure_at`` is UNIX seconds (the clock every replica shares); a waypoint's ``t`` is
seconds after departure, as in a plan's answer, so a plan's ``waypoints`` can be sent as they
came. Positions are in the map's frame (metres, or lon/lat on a GeoJSON map).
"""

from __future__ import annotations

from pydantic import BaseModel, Field, model_validator

from service.schemas.common import Coordinate, Number, StrictModel
from service.schemas.plan import Waypoint
from service.schemas.tuning import UAVSettings

__all__ = ["IntentList", "IntentRequest", "IntentResponse", "ReservedAirspace", "TimedPoint"]


class TimedPoint(StrictModel):
    """A waypoint of an intent: where (map frame) and when (seconds after departure)."""

    x: Coordinate = Field(
        description="x in metres (local map) or longitude in [-180, 180] (GeoJSON map); "
        "within the map's extent plus the service's margin."
    )
    y: Coordinate = Field(
        description="y in metres (local map) or latitude in [-90, 90] (GeoJSON map); "
        "within the map's extent plus the service's margin."
    )
    t: Number = Field(ge=0, le=86_400, description="Seconds after departure.", examples=[12.5])


class IntentRequest(StrictModel):
    """A 4D path to reserve: its waypoints with times, the vehicle, and when it departs."""

    waypoints: list[TimedPoint] = Field(
        min_length=1,
        max_length=10_000,
        description="The path with times, non-decreasing (a plan's answer's waypoints).",
        examples=[[{"x": 8, "y": 8, "t": 0}, {"x": 392, "y": 388, "t": 137.5}]],
    )
    uav: UAVSettings = Field(
        default_factory=UAVSettings,
        description="The vehicle: its radius and safety distance set the separation.",
        examples=[{"radius_m": 0.5, "safety_distance_m": 0.6}],
    )
    departure_at: Number | None = Field(
        None,
        ge=0,
        description="Departure in UNIX seconds; defaults to now. At most the service's "
        "intent_max_ahead_s (7 days by default) after now (else 422 departure_too_far).",
        examples=[1_800_000_000.0],
    )

    @model_validator(mode="after")
    def _times_increase(self) -> IntentRequest:
        times = [point.t for point in self.waypoints]
        if any(later < earlier for earlier, later in zip(times, times[1:], strict=False)):
            raise ValueError("waypoint times must be non-decreasing")
        return self


class IntentResponse(BaseModel):
    """An accepted intent, as its owner sees it."""

    intent_id: str = Field(description="Its id (for DELETE).")
    map_id: str = Field(description="The map whose airspace it reserves.")
    departure_at: float = Field(description="Departure, UNIX seconds.")
    arrival_at: float = Field(description="Arrival at the last waypoint, UNIX seconds.")
    expires_at: float = Field(description="When it stops being active (arrival plus margin).")
    radius_m: float = Field(description="The vehicle's radius, metres.")
    safety_distance_m: float = Field(description="The vehicle's safety distance, metres.")
    waypoints: list[Waypoint] = Field(description="The path, t in seconds after departure.")


class ReservedAirspace(BaseModel):
    """Airspace another tenant's intent takes: where and when, never its id, owner or version."""

    departure_at: float = Field(description="Departure, UNIX seconds.")
    arrival_at: float = Field(description="Arrival at the last waypoint, UNIX seconds.")
    expires_at: float = Field(description="When it stops being active (arrival plus margin).")
    radius_m: float = Field(description="The vehicle's radius, metres.")
    safety_distance_m: float = Field(description="The vehicle's safety distance, metres.")
    waypoints: list[Waypoint] = Field(description="The path, t in seconds after departure.")


class IntentList(BaseModel):
    """The active intents of a map: the caller's own in full, the others' airspace only."""

    map_id: str = Field(description="The map.")
    intents: list[IntentResponse] = Field(
        description="The caller's (its API key's) active intents, ordered by id."
    )
    others: list[ReservedAirspace] = Field(
        description="The airspace other tenants' active intents take, ordered by departure "
        "(then expiry): the path and times to plan around, without id, owner or version."
    )
