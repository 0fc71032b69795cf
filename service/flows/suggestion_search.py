"""The search for a refused intent's way out: its mission over a few cruise levels, cleared.

A refused intent's mission (the first waypoint to the last, the same vehicle, departure and
priority) is planned again at the cruise levels least crowded by the intents that could refuse
it, each made to clear them (:mod:`service.flows.clearing`: the time-aware planner, then a
later departure where its volumes still meet one); the earliest arrival wins. The suggested
body is the one refused with the new flight in it (so a refused change keeps its ``ovn``,
``state`` and ``priority`` as sent, and is the next ``PUT`` of that intent). When it is
planned and whether at all is :mod:`service.flows.suggestions`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from planner import AltitudeConfig, Deadline, PlanningError
from service.app.runtime import Runtime
from service.flows import clearing, planning
from service.flows.airspace_reads import TenantView
from service.flows.intent_documents import StoredIntent
from service.flows.intent_obstacles import in_band
from service.flows.utm_wire import wire_volumes
from service.maps.cache import MapEntry
from service.problems.errors import ServiceError
from service.schemas.airspace import IntentChange, IntentRequest
from service.schemas.suggestions import IntentSuggestion
from service.schemas.tuning import UAVSettings

__all__ = ["GOOD_ENOUGH_SHARE", "LEVEL_STEP_M", "MAX_LEVELS", "Refusal", "planned"]

LEVEL_STEP_M = 15.0
"""Cruise levels apart: two volume bands (the level +- 5 m) and 5 m of clearance between."""
MAX_LEVELS = 3
"""Levels planned at most for one suggestion."""
GOOD_ENOUGH_SHARE = 0.05
"""A suggestion arriving at most this share of the refused flight's time later ends the search."""


@dataclass(frozen=True)
class Refusal:
    """A refused intent as its way out is planned from: the body sent and the version refused.

    ``body`` is a ``POST``'s :class:`IntentRequest` or a ``PUT``'s :class:`IntentChange`;
    ``refused`` the intent (or next version) it made, whose priority and departure are the
    effective ones (a change without a priority keeps the intent's); ``tenant`` the caller.
    """

    body: IntentRequest | IntentChange
    refused: StoredIntent
    tenant: str

    @property
    def changes(self) -> str | None:
        """The intent a refused ``PUT`` changes (the body goes there), None for a ``POST``."""
        return self.refused.intent_id if isinstance(self.body, IntentChange) else None


def _levels(runtime: Runtime, entry: MapEntry, refusal: Refusal, view: TenantView) -> list[float]:
    """The cruise heights to try, the least crowded first (then the nearest the one refused).

    On a map with heights only the one refused: there the planner chooses the level itself
    (a time-aware plan at one level among the intents, round what reaches it). Else levels
    :data:`LEVEL_STEP_M` apart within the default envelope, each counted by the intents that
    could refuse it with a volume in its band.
    """
    uav = refusal.body.uav
    cruise = float(uav.cruise_altitude_m)
    if entry.has_heights:
        return [cruise]
    envelope = AltitudeConfig()
    below = range(1, int((cruise - envelope.min_m) // LEVEL_STEP_M) + 1)
    above = range(1, int((envelope.max_m - cruise) // LEVEL_STEP_M) + 1)
    levels = [cruise, *(cruise - k * LEVEL_STEP_M for k in below)]
    levels += [cruise + k * LEVEL_STEP_M for k in above]
    refusers = clearing.refusers_of((*view.own, *view.others), refusal.refused.priority)

    def crowd(level: float) -> tuple[int, float]:
        band = planning.flat_band(runtime, _at(uav, level))
        return sum(in_band(other, band) for other in refusers), abs(level - cruise)

    return sorted(levels, key=crowd)[:MAX_LEVELS]


def _at(uav: UAVSettings, level: float) -> UAVSettings:
    return uav.model_copy(update={"cruise_altitude_m": level})


def _suggestion(
    entry: MapEntry, refusal: Refusal, uav: UAVSettings, cleared: clearing.ClearedPlan
) -> IntentSuggestion:
    flight = {
        "waypoints": list(cleared.waypoints),
        "extents": None,
        "departure_at": cleared.departure_at,
        "uav": uav,
    }
    refused = refusal.refused
    return IntentSuggestion(
        body=refusal.body.model_copy(update=flight),
        intent_id=refusal.changes,
        extents=wire_volumes(entry, cleared.flight.volumes),
        reserved_area_time_m2s=cleared.flight.reserved_m2s,
        arrival_at=cleared.arrival_at,
        later_s=cleared.arrival_at - (refused.arrival_at or refused.departure_at),
        planning_ms=0.0,
    )


def planned(
    runtime: Runtime, entry: MapEntry, refusal: Refusal, view: TenantView, deadline: Deadline
) -> IntentSuggestion:
    """The earliest arrival over the levels tried in ``view``, until one is good enough.

    The refused intent's own id is left out of ``view``: a change's current version is being
    replaced, so it is in nobody's way. By the deadline (or a level without a plan) the best
    so far; raises when the first level has none.
    """
    view = view.without(refusal.refused.intent_id)
    waypoints = refusal.body.waypoints or []
    ends = ((waypoints[0].x, waypoints[0].y), (waypoints[-1].x, waypoints[-1].y))
    started = time.perf_counter()
    refused = refusal.refused
    flight_s = (refused.arrival_at or 0.0) - refused.departure_at
    best: IntentSuggestion | None = None
    for level in _levels(runtime, entry, refusal, view):
        uav = _at(refusal.body.uav, level)
        mission = planning.departing(runtime, entry, view, uav, ends, deadline)
        try:
            cleared = clearing.clear_plan(
                mission.clearing(refused.priority), refused.departure_at, deadline
            )
        except (PlanningError, ServiceError):
            if best is None:
                raise
            break  # out of time, or no plan at this level: the best one so far
        found = _suggestion(entry, refusal, uav, cleared)
        if best is None or found.arrival_at < best.arrival_at:
            best = found
        if best.later_s <= GOOD_ENOUGH_SHARE * flight_s:
            break
    assert best is not None  # at least one level, and a failure there raised
    return best.model_copy(update={"planning_ms": (time.perf_counter() - started) * 1e3})
