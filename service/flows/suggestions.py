"""A refused intent answered with a plan: the same mission replanned so its volumes clear.

When ``POST .../intents`` refuses an intent sent as waypoints, its mission (the first waypoint
to the last, the same vehicle, departure, state and priority) is planned again around every
accepted intent and made to clear those that could refuse it (:mod:`service.flows.clearing`:
the time-aware planner, then a later departure where its volumes still meet one). The 409
carries the intent to post instead, with its volumes and arrival; posting it at once is
accepted unless the airspace changed meanwhile.

It never takes longer than the request's deadline: ``intent_suggestion_deadline_s`` from the
request's arrival. It is planned in the process's suggestion lane
(:class:`~service.app.suggestion_lane.SuggestionLane`: one at a time, at most
``intent_suggestion_share`` of a thread while refusals crowd it; else null at once, busy). The
planning takes a place in the planning queue like any plan (a full
queue, a service stopping or still warming up gives no suggestion), and every way it fails
still answers the 409, with ``suggestion`` null and the reason. An intent sent as extents has
no start, goal or vehicle to plan again: null, with the reason.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from planner import AltitudeConfig, Deadline, PlanningError
from service.app.runtime import Runtime
from service.flows import clearing, planning
from service.flows.airspace_reads import TenantView, airspace_view
from service.flows.intent_documents import StoredIntent
from service.flows.intent_obstacles import in_band
from service.flows.utm_wire import wire_volumes
from service.maps.cache import MapEntry
from service.problems.bodies import problem_for
from service.problems.errors import ServiceError
from service.schemas.airspace import IntentRequest
from service.schemas.suggestions import IntentSuggestion
from service.schemas.tuning import UAVSettings

__all__ = ["BUSY_REASON", "EXTENTS_REASON", "suggestion_for"]

EXTENTS_REASON = (
    "the intent was sent as extents: there is no start, goal and vehicle to plan again (send "
    "a plan's waypoints for a suggestion)"
)
BUSY_REASON = (
    "no suggestion: refusals come faster than suggestions are planned here, so this one was "
    "answered at once (post it again later for one)"
)

LEVEL_STEP_M = 15.0
"""Cruise levels apart: two volume bands (the level +- 5 m) and 5 m of clearance between."""
MAX_LEVELS = 3
"""Levels planned at most for one suggestion."""
GOOD_ENOUGH_SHARE = 0.05
"""A suggestion arriving at most this share of the refused flight's time later ends the search."""

Suggested = tuple[IntentSuggestion | None, str | None]


def _why_not(error: Exception) -> str:
    return f"no suggestion ({problem_for(error).code}): {error}"


@dataclass(frozen=True)
class _Refusal:
    """What a suggestion is planned from: the body refused, its intent, the airspace it met."""

    body: IntentRequest
    refused: StoredIntent
    view: TenantView


def _levels(runtime: Runtime, entry: MapEntry, refusal: _Refusal) -> list[float]:
    """The cruise heights to try, the least crowded first (then the nearest the one refused).

    On a map with heights only the one refused (the time-aware plan is flat there, its
    obstacles walls, and the level is not the planner's to choose yet). Else levels
    :data:`LEVEL_STEP_M` apart within the default envelope, each counted by the intents that
    could refuse it with a volume in its band.
    """
    cruise = float(refusal.body.uav.cruise_altitude_m)
    if entry.has_heights:
        return [cruise]
    envelope = AltitudeConfig()
    below = range(1, int((cruise - envelope.min_m) // LEVEL_STEP_M) + 1)
    above = range(1, int((envelope.max_m - cruise) // LEVEL_STEP_M) + 1)
    levels = [cruise, *(cruise - k * LEVEL_STEP_M for k in below)]
    levels += [cruise + k * LEVEL_STEP_M for k in above]
    view = refusal.view
    refusers = clearing.refusers_of((*view.own, *view.others), refusal.body.priority)

    def crowd(level: float) -> tuple[int, float]:
        band = planning.flat_band(runtime, _at(refusal.body.uav, level))
        return sum(in_band(other, band) for other in refusers), abs(level - cruise)

    return sorted(levels, key=crowd)[:MAX_LEVELS]


def _at(uav: UAVSettings, level: float) -> UAVSettings:
    return uav.model_copy(update={"cruise_altitude_m": level})


def _suggestion(
    entry: MapEntry, refusal: _Refusal, uav: UAVSettings, cleared: clearing.ClearedPlan
) -> IntentSuggestion:
    body, refused = refusal.body, refusal.refused
    post = IntentRequest(
        waypoints=list(cleared.waypoints),
        departure_at=cleared.departure_at,
        uav=uav,
        state=body.state,
        priority=body.priority,
    )
    return IntentSuggestion(
        body=post,
        extents=wire_volumes(entry, cleared.flight.volumes),
        reserved_area_time_m2s=cleared.flight.reserved_m2s,
        arrival_at=cleared.arrival_at,
        later_s=cleared.arrival_at - (refused.arrival_at or refused.departure_at),
        planning_ms=0.0,
    )


def _planned(
    runtime: Runtime, entry: MapEntry, refusal: _Refusal, deadline: Deadline
) -> IntentSuggestion:
    """The earliest arrival over the levels tried, until one is good enough.

    By the deadline (or a level without a plan) the best so far.
    """
    waypoints = refusal.body.waypoints or []
    ends = ((waypoints[0].x, waypoints[0].y), (waypoints[-1].x, waypoints[-1].y))
    started = time.perf_counter()
    flight_s = (refusal.refused.arrival_at or 0.0) - refusal.refused.departure_at
    best: IntentSuggestion | None = None
    for level in _levels(runtime, entry, refusal):
        uav = _at(refusal.body.uav, level)
        mission = planning.departing(runtime, entry, refusal.view, uav, ends, deadline)
        try:
            cleared = clearing.clear_plan(
                mission.clearing(refusal.body.priority), refusal.refused.departure_at, deadline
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


def suggestion_for(
    runtime: Runtime,
    entry: MapEntry,
    body: IntentRequest,
    refused: StoredIntent,
    tenant: str,
    arrived_at: float,
) -> Suggested:
    """The way out of the refusal of ``refused`` (sent as ``body``), or None and why not.

    ``tenant`` is the caller (the airspace is read as it sees it); ``arrived_at`` the request's
    arrival (``time.monotonic``): the deadline counts from it.
    """
    if refused.path is None or not body.waypoints:
        return None, EXTENTS_REASON
    warming = runtime.warming()
    if warming is not None:
        return None, f"no suggestion: {warming}"
    if not runtime.suggestion_lane.enter():
        return None, BUSY_REASON
    try:
        view = airspace_view(runtime, entry, tenant)
        refusal = _Refusal(body, refused, view)
        return runtime.suggestion_lane.run(lambda: _admitted(runtime, entry, refusal, arrived_at))
    finally:
        runtime.suggestion_lane.leave()


def _admitted(runtime: Runtime, entry: MapEntry, asked: _Refusal, arrived_at: float) -> Suggested:
    try:
        place = runtime.work.admit(arrived_at)
    except ServiceError as refusal:  # the queue is full, or the service is stopping
        return None, _why_not(refusal)
    try:
        deadline = place.deadline(runtime.settings.intent_suggestion_deadline_s)
        return _planned(runtime, entry, asked, deadline), None
    except (PlanningError, ServiceError) as error:  # the 409 still comes, saying why
        return None, _why_not(error)
    finally:
        runtime.work.release(place)
