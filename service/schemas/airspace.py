"""Airspace intents asked for: a plan's waypoints or F3548 extents, a change, a query.

Times: ``departure_at`` is UNIX seconds (the clock every replica shares); a waypoint's ``t`` is
seconds after departure, as in a plan's answer, so a plan's ``waypoints`` can be sent as they
came. Positions are in the map's frame (metres, or lon/lat on a GeoJSON map). ``extents`` are
ASTM F3548 Volume4D (:mod:`service.schemas.utm`): WGS84 lon/lat, W84 altitudes, RFC 3339. The
answers are :mod:`service.schemas.intent_answers`.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from service.schemas.common import Coordinate, Number, StrictModel
from service.schemas.tuning import UAVSettings
from service.schemas.utm import MAX_VERTICES, OperationalIntentState, Volume4D

__all__ = ["FlightBody", "IntentChange", "IntentQuery", "IntentRequest", "TimedPoint"]

Priority = Field(
    0,
    ge=0,
    le=65_535,
    strict=True,
    description="F3548 priority: an intent is refused by intents of equal or higher priority "
    "that it meets; a lower one it meets is accepted over (and its GET lists the conflict).",
    examples=[0],
)


class TimedPoint(StrictModel):
    """A waypoint of an intent: where (map frame), how high, and when (after departure)."""

    x: Coordinate = Field(
        description="x in metres (local map) or longitude in [-180, 180] (GeoJSON map); "
        "within the map's extent plus the service's margin."
    )
    y: Coordinate = Field(
        description="y in metres (local map) or latitude in [-90, 90] (GeoJSON map); "
        "within the map's extent plus the service's margin."
    )
    z: Number | None = Field(
        None,
        ge=0,
        le=10_000,
        description="Height above the map's ground, metres (a plan's answer's z); default "
        "uav.cruise_altitude_m.",
        examples=[30.0],
    )
    t: Number = Field(ge=0, le=86_400, description="Seconds after departure.", examples=[12.5])


def _times_increase(waypoints: list[TimedPoint] | None) -> None:
    times = [point.t for point in waypoints or ()]
    if any(later < earlier for earlier, later in zip(times, times[1:], strict=False)):
        raise ValueError("waypoint times must be non-decreasing")


class FlightBody(StrictModel):
    """The volumes of an intent: a 4D path (made into volumes) or F3548 extents, not both."""

    waypoints: list[TimedPoint] | None = Field(
        None,
        min_length=1,
        max_length=10_000,
        description="The path with times, non-decreasing (a plan's answer's waypoints): its "
        "volumes are made from it, and plans fly around it. Give this or extents.",
        examples=[[{"x": 8, "y": 8, "t": 0}, {"x": 392, "y": 388, "t": 137.5}]],
    )
    extents: list[Volume4D] | None = Field(
        None,
        min_length=1,
        max_length=MAX_VERTICES,
        description="ASTM F3548 Volume4D, each with altitude_lower/upper and time_start/end; "
        f"at most {MAX_VERTICES:,} vertices in all (a circle counts one); needs a "
        "georeferenced map. Give this or waypoints.",
    )
    uav: UAVSettings = Field(
        default_factory=UAVSettings,
        description="The vehicle of waypoints: its radius and safety distance widen the volumes.",
        examples=[{"radius_m": 0.5, "safety_distance_m": 0.6}],
    )
    departure_at: Number | None = Field(
        None,
        ge=0,
        description="Departure of waypoints in UNIX seconds; defaults to now. At most the "
        "service's intent_max_ahead_s (7 days by default) after now (else 422 "
        "departure_too_far); extents say their times themselves.",
        examples=[1_800_000_000.0],
    )

    @model_validator(mode="after")
    def _check_flight(self) -> FlightBody:
        if self.waypoints is not None and self.extents is not None:
            raise ValueError("give waypoints or extents, not both")
        _times_increase(self.waypoints)
        return self


class IntentRequest(FlightBody):
    """A new intent: waypoints or extents (exactly one), its state and priority."""

    state: Literal["Accepted", "Activated"] = Field(
        "Accepted", description="F3548 creates an intent Accepted or Activated."
    )
    priority: int = Priority

    @model_validator(mode="after")
    def _some_flight(self) -> IntentRequest:
        if self.waypoints is None and self.extents is None:
            raise ValueError("give waypoints or extents")
        return self


class IntentChange(FlightBody):
    """A change of an intent: new waypoints or extents and/or another state, with its OVN."""

    ovn: str = Field(
        min_length=1,
        max_length=128,
        description="The intent's current ovn (else 409 stale_ovn with current_version).",
    )
    state: OperationalIntentState | None = Field(
        None,
        description="The new state (default: as it is). Accepted -> Activated; Activated <-> "
        "Nonconforming; Activated or Nonconforming -> Contingent; any other change is 409 "
        "invalid_state_transition. To end it, DELETE it.",
    )
    priority: int | None = Field(None, ge=0, le=65_535, strict=True, description="A new priority.")


class IntentQuery(StrictModel):
    """A 4D volume to search: the intents whose volumes meet it."""

    area_of_interest: Volume4D = Field(
        description="F3548 Volume4D; without altitudes or times it is unbounded there."
    )
