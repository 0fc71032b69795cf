"""The closed loop's events (``planner.replan.loop``) as the response models of the stream.

One function per direction of the conversion, beside :mod:`service.flows.convert` (plans, maps) and
:mod:`service.flows.tracks` (tracks): positions come back in the map's frame, infinite distances as
null. A flight with a vertical envelope carries z: its plans' waypoints their heights (a plan at
a level, as ``POST /v1/plan``'s; one flown flat, across a city's windows, at the preferred
cruise: :func:`cruise_of`), its flown path's waypoints the heights flown and its figures the
profile (cruise, climb, descent, 3D clearance).
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import BaseModel

from planner import (
    DoneEvent,
    PlanEvent,
    PlanningProblem,
    PlanResult,
    ProgressEvent,
    ReplanEvent,
)
from service.flows import convert
from service.maps.cache import MapEntry
from service.schemas.plan import Waypoint, Waypoint3D
from service.schemas.streaming import (
    DoneData,
    FlightMetrics,
    PlanData,
    ProgressData,
    ReplanData,
    ReplanReasonOut,
    TimedPlan,
)

__all__ = ["cruise_of", "event_out", "time_of", "timed_plan"]


def _finite_or_none(value: float | None) -> float | None:
    return value if value is not None and math.isfinite(value) else None


def cruise_of(problem: PlanningProblem) -> float | None:
    """The height a flight among movers is written at: its envelope's cruise (None: flat)."""
    altitude = problem.uav.altitude
    return altitude.preferred_cruise_m if altitude is not None else None


def timed_plan(entry: MapEntry, plan: PlanResult, cruise_m: float | None = None) -> TimedPlan:
    """A plan with its absolute times and metrics, in the map's frame; z at ``cruise_m``."""
    if cruise_m is None:
        waypoints: list[Waypoint3D] | list[Waypoint] = convert.waypoints_out(entry, plan.path)
    else:
        waypoints = convert.waypoints_3d(entry, plan, cruise_m)
    return TimedPlan(waypoints=waypoints, metrics=convert.metrics_out(plan, cruise_m))


def _flown(
    entry: MapEntry, event: DoneEvent, cruise_m: float | None
) -> list[Waypoint3D] | list[Waypoint]:
    """The flown path's waypoints in the map's frame: at its heights, else at ``cruise_m``."""
    path = event.path
    if event.level is not None:
        return convert.path_3d(entry, path, event.level.heights_m)
    if cruise_m is None:
        return convert.waypoints_out(entry, path)
    return convert.path_3d(entry, path, np.full(len(path.points), cruise_m))


def _done(entry: MapEntry, event: DoneEvent, cruise_m: float | None) -> DoneData:
    metrics, level = event.metrics, event.level
    return DoneData(
        status=event.status,
        detail=event.detail or None,
        waypoints=_flown(entry, event, cruise_m),
        metrics=FlightMetrics(
            length_m=metrics.length_m,
            min_clearance_m=_finite_or_none(metrics.min_clearance_m),
            min_separation_m=_finite_or_none(metrics.min_separation_m),
            separations=convert.separations_out(metrics.separations),
            replans=metrics.replans,
            arrival_s=_finite_or_none(metrics.arrival_s),
            collisions=metrics.collisions,
            separation_losses=metrics.separation_losses,
            steps=metrics.steps,
            cruise_m=None if level is None else level.cruise_m,
            climb_m=None if level is None else level.climb_m,
            descent_m=None if level is None else level.descent_m,
            clearance_3d_m=None if level is None else _finite_or_none(metrics.min_clearance_m),
            nearest_obstacle=None if level is None else level.nearest,
        ),
    )


def event_out(
    entry: MapEntry, event: object, cruise_m: float | None = None
) -> tuple[str, BaseModel]:
    """The stream's event name and data for one event of the simulation (z at ``cruise_m``)."""
    if isinstance(event, PlanEvent):
        plan = timed_plan(entry, event.plan, cruise_m)
        return "plan", PlanData(time_s=float(event.plan.times_s[0]), plan=plan)
    if isinstance(event, ReplanEvent):
        reason = event.reason
        return "replan", ReplanData(
            time_s=float(event.plan.times_s[0]),
            plan=timed_plan(entry, event.plan, cruise_m),
            reason=ReplanReasonOut(
                obstacle_id=reason.obstacle_id,
                conflict_time_s=_finite_or_none(reason.conflict_time_s),
                predicted_distance_m=_finite_or_none(reason.predicted_distance_m),
                method=reason.method,
                took_ms=reason.took_ms,
                cause=reason.cause,
            ),
        )
    if isinstance(event, ProgressEvent):
        x, y = convert.from_local(entry, np.asarray([event.position], dtype=float))[0]
        return "progress", ProgressData(
            step=event.step, time_s=event.time_s, position=(float(x), float(y))
        )
    if isinstance(event, DoneEvent):
        return "done", _done(entry, event, cruise_m)
    raise TypeError(f"not an event of the closed loop: {type(event).__name__}")


def time_of(data: BaseModel) -> float:
    """The simulation time an event's data belongs to (for real-time pacing)."""
    if isinstance(data, DoneData):
        return data.waypoints[-1].t if data.waypoints else 0.0
    return float(getattr(data, "time_s", 0.0))
