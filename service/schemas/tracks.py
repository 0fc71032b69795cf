"""Moving obstacles in requests: a track per obstacle, as samples or as position and velocity.

Positions are in the map's frame (``[x, y]`` metres on a local map, ``[lon, lat]`` degrees on a
GeoJSON map); velocities are always metres per second east and north; ``t`` is seconds from the
UAV's departure at its start (t = 0). Between samples an obstacle moves linearly, after the last
one it goes on at the last segment's velocity (a single sample with ``velocity``: constant
velocity), before the first it holds the first position.

Radius, sample order, speed, count and extent are checked against the service's settings when
the request is planned, each with its own problem code (``track_radius_not_positive``,
``track_times_not_increasing``, ``track_too_fast``, ``too_many_tracks``,
``too_many_track_samples``, ``track_outside_map``, ``duplicate_track_id``); NaN and infinities
are rejected as everywhere (``non_finite_number``).
"""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, Field, model_validator

from service.schemas.common import Point, StrictModel

__all__ = ["MovingObstacleIn", "SeparationOut", "TrackSample"]

_TIME_LIMIT_S = 1e6  # about 11 days either way of the departure
_SPEED_LIMIT = 1e4  # the settings' max_track_speed_mps is the real limit

Seconds = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-_TIME_LIMIT_S)]
Height = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0, le=100_000)]
Velocity = tuple[
    Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-_SPEED_LIMIT, le=_SPEED_LIMIT)],
    Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-_SPEED_LIMIT, le=_SPEED_LIMIT)],
]


class TrackSample(StrictModel):
    """Where an obstacle is at one time."""

    t: Seconds = Field(
        le=_TIME_LIMIT_S,
        description="Seconds from the UAV's departure (t = 0); earlier samples are history.",
        examples=[0.0],
    )
    position: Point


class MovingObstacleIn(StrictModel):
    """One moving obstacle: ``samples``, or ``position`` and ``velocity`` at time ``t``."""

    id: str = Field(
        min_length=1,
        max_length=200,
        description="Name of the obstacle, unique within the request.",
        examples=["heli-1"],
    )
    radius_m: float = Field(
        strict=True,
        allow_inf_nan=False,
        le=10_000,
        description="Radius in metres (> 0); the UAV keeps its own radius + this radius + its "
        "safety distance from the obstacle's centre.",
        examples=[5.0],
    )
    samples: list[TrackSample] | None = Field(
        None,
        min_length=1,
        max_length=100_000,
        description="Time-stamped positions, times strictly increasing (the service's "
        "max_track_samples setting caps their number).",
        examples=[[{"t": 0.0, "position": [120.0, 40.0]}, {"t": 30.0, "position": [120.0, 360.0]}]],
    )
    t: Seconds | None = Field(
        None,
        le=_TIME_LIMIT_S,
        description="Time of position (constant-velocity form); 0 if left out.",
        examples=[0.0],
    )
    position: Point | None = Field(
        None, description="Position at time t (constant-velocity form).", examples=[[300.0, 80.0]]
    )
    velocity: Velocity | None = Field(
        None,
        description="Velocity in metres per second, [east, north] (constant-velocity form).",
        examples=[[-4.0, 0.0]],
    )
    z_min_m: Height | None = Field(
        None,
        description="The lowest it flies, metres above ground (default 0: from the ground). A "
        "plan at a level (uav.altitude, or a map with heights) leaves out an obstacle whose "
        "band stays the vertical clearance clear of the heights it flies: the ground up to "
        "its cruise.",
        examples=[150.0],
    )
    z_max_m: Height | None = Field(
        None,
        description="The highest it flies, metres above ground (default: without end); above "
        "z_min_m.",
        examples=[300.0],
    )

    @model_validator(mode="after")
    def _one_form(self) -> MovingObstacleIn:
        velocity_form = self.position is not None or self.velocity is not None
        if (self.samples is None) == (not velocity_form):
            raise ValueError("give either 'samples' or 'position' and 'velocity'")
        if self.samples is None and (self.position is None or self.velocity is None):
            raise ValueError("the constant-velocity form needs both 'position' and 'velocity'")
        if self.samples is not None and self.t is not None:
            raise ValueError("'t' belongs to the constant-velocity form; samples carry their own")
        if self.z_max_m is not None and self.z_max_m <= (self.z_min_m or 0.0):
            raise ValueError("z_max_m must be above z_min_m (or above the ground)")
        return self


class SeparationOut(BaseModel):
    """The closest the path comes to one moving obstacle."""

    obstacle_id: str = Field(description="The moving obstacle.", examples=["heli-1"])
    distance_m: float = Field(
        description="Smallest centre-to-centre distance in metres.", examples=[12.4]
    )
    time_s: float = Field(description="When it happens, seconds from departure.", examples=[8.5])
