"""A refused intent answered with a plan: the same mission replanned so its volumes clear.

When ``POST .../intents`` refuses an intent sent as waypoints, its mission (the first waypoint
to the last, the same vehicle, departure, state and priority) is planned again around every
accepted intent and made to clear those that could refuse it (:mod:`service.flows.clearing`:
the time-aware planner, then a later departure where its volumes still meet one). The 409
carries the intent to post instead, with its volumes and arrival; posting it at once is
accepted unless the airspace changed meanwhile.

It never takes longer than the request's deadline: ``intent_suggestion_deadline_s`` from the
request's arrival. The planning takes a place in the planning queue like any plan (a full
queue, a service stopping or still warming up gives no suggestion), and every way it fails
still answers the 409, with ``suggestion`` null and the reason. An intent sent as extents has
no start, goal or vehicle to plan again: null, with the reason.
"""

from __future__ import annotations

import time

from planner import Deadline, PlanningError
from service.app.runtime import Runtime
from service.flows import clearing, planning
from service.flows.airspace_reads import airspace_view
from service.flows.intent_documents import StoredIntent
from service.flows.utm_wire import wire_volumes
from service.maps.cache import MapEntry
from service.problems.errors import ServiceError
from service.problems.table import problem_for
from service.schemas.airspace import IntentRequest
from service.schemas.suggestions import IntentSuggestion

__all__ = ["EXTENTS_REASON", "suggestion_for"]

EXTENTS_REASON = (
    "the intent was sent as extents: there is no start, goal and vehicle to plan again (send "
    "a plan's waypoints for a suggestion)"
)

Suggested = tuple[IntentSuggestion | None, str | None]


def _why_not(error: Exception) -> str:
    return f"no suggestion ({problem_for(error).code}): {error}"


def _planned(
    runtime: Runtime,
    entry: MapEntry,
    body: IntentRequest,
    refused: StoredIntent,
    deadline: Deadline,
    tenant: str,
) -> IntentSuggestion:
    waypoints = body.waypoints or []
    ends = ((waypoints[0].x, waypoints[0].y), (waypoints[-1].x, waypoints[-1].y))
    view = airspace_view(runtime, entry, tenant)
    mission = planning.departing(runtime, entry, view, body.uav, ends, deadline)
    started = time.perf_counter()
    cleared = clearing.clear_plan(mission.clearing(body.priority), refused.departure_at, deadline)
    planning_ms = (time.perf_counter() - started) * 1e3
    post = IntentRequest(
        waypoints=list(cleared.waypoints),
        departure_at=cleared.departure_at,
        uav=body.uav,
        state=body.state,
        priority=body.priority,
    )
    return IntentSuggestion(
        body=post,
        extents=wire_volumes(entry, cleared.flight.volumes),
        reserved_area_time_m2s=cleared.flight.reserved_m2s,
        arrival_at=cleared.arrival_at,
        later_s=cleared.arrival_at - (refused.arrival_at or refused.departure_at),
        planning_ms=planning_ms,
    )


def suggestion_for(
    runtime: Runtime,
    entry: MapEntry,
    body: IntentRequest,
    refused: StoredIntent,
    tenant: str,
    arrived_at: float,
) -> Suggested:
    """The way out of the refusal of ``refused`` (sent as ``body``), or None and why not.

    ``arrived_at`` is the request's arrival (``time.monotonic``): its deadline counts from it.
    """
    if refused.path is None or not body.waypoints:
        return None, EXTENTS_REASON
    warming = runtime.warming()
    if warming is not None:
        return None, f"no suggestion: {warming}"
    try:
        place = runtime.work.admit(arrived_at)
    except ServiceError as refusal:  # the queue is full, or the service is stopping
        return None, _why_not(refusal)
    try:
        deadline = place.deadline(runtime.settings.intent_suggestion_deadline_s)
        return _planned(runtime, entry, body, refused, deadline, tenant), None
    except (PlanningError, ServiceError) as error:  # the 409 still comes, saying why
        return None, _why_not(error)
    finally:
        runtime.work.release(place)
