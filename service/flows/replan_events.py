"""The closed loop's events (``planner.replan.loop``) as the response models of the stream.

One function per direction of the conversion, beside :mod:`service.flows.convert` (plans, maps) and
:mod:`service.flows.tracks` (tracks): positions come back in the map's frame, infinite distances as
null.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import BaseModel

from planner import DoneEvent, PlanEvent, PlanResult, ProgressEvent, ReplanEvent
from service.flows import convert
from service.maps.cache import MapEntry
from service.schemas.streaming import (
    DoneData,
    FlightMetrics,
    PlanData,
    ProgressData,
    ReplanData,
    ReplanReasonOut,
    TimedPlan,
)

__all__ = ["event_out", "time_of", "timed_plan"]


def _finite_or_none(value: float | None) -> float | None:
    return value if value is not None and math.isfinite(value) else None


def timed_plan(entry: MapEntry, plan: PlanResult) -> TimedPlan:
    """A plan with its absolute times and metrics, in the map's frame."""
    return TimedPlan(
        waypoints=convert.waypoints_out(entry, plan.path), metrics=convert.metrics_out(plan)
    )


def _done(entry: MapEntry, event: DoneEvent) -> DoneData:
    metrics = event.metrics
    return DoneData(
        status=event.status,
        detail=event.detail or None,
        waypoints=convert.waypoints_out(entry, event.path),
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
        ),
    )


def event_out(entry: MapEntry, event: object) -> tuple[str, BaseModel]:
    """The stream's event name and data for one event of the simulation."""
    if isinstance(event, PlanEvent):
        plan = timed_plan(entry, event.plan)
        return "plan", PlanData(time_s=float(event.plan.times_s[0]), plan=plan)
    if isinstance(event, ReplanEvent):
        reason = event.reason
        return "replan", ReplanData(
            time_s=float(event.plan.times_s[0]),
            plan=timed_plan(entry, event.plan),
            reason=ReplanReasonOut(
                obstacle_id=reason.obstacle_id,
                conflict_time_s=_finite_or_none(reason.conflict_time_s),
                predicted_distance_m=_finite_or_none(reason.predicted_distance_m),
                method=reason.method,
                took_ms=reason.took_ms,
            ),
        )
    if isinstance(event, ProgressEvent):
        x, y = convert.from_local(entry, np.asarray([event.position], dtype=float))[0]
        return "progress", ProgressData(
            step=event.step, time_s=event.time_s, position=(float(x), float(y))
        )
    if isinstance(event, DoneEvent):
        return "done", _done(entry, event)
    raise TypeError(f"not an event of the closed loop: {type(event).__name__}")


def time_of(data: BaseModel) -> float:
    """The simulation time an event's data belongs to (for real-time pacing)."""
    if isinstance(data, DoneData):
        return data.waypoints[-1].t if data.waypoints else 0.0
    return float(getattr(data, "time_s", 0.0))
