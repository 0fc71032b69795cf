"""A refused intent answered with a plan: whether its 409 gets one, planned in the lane.

When ``POST .../intents`` refuses an intent sent as waypoints, or ``PUT .../intents/{id}``
refuses a change that sends them, its mission is planned again to clear the airspace
(:mod:`service.flows.suggestion_search`). The 409 carries the body to send instead, with its
volumes and arrival: a ``POST``'s to post, a change's to ``PUT`` to the same intent
(``intent_id``), with the ``ovn`` the change presented: the intent's current one, which a
refusal leaves as it was. Sent at once it is accepted unless the airspace changed meanwhile.

It never takes longer than the request's deadline: ``intent_suggestion_deadline_s`` from the
request's arrival. It is planned in the process's suggestion lane
(:class:`~service.app.suggestion_lane.SuggestionLane`: one at a time, at most
``intent_suggestion_share`` of a thread while refusals crowd it; else null at once, busy); a
refusal still waiting for it when another check arrives is answered with where to read it
later (:mod:`service.flows.suggestion_hand_off`). The
planning takes a place in the planning queue like any plan (a full
queue, a service stopping or still warming up gives no suggestion), and every way it fails
still answers the 409, with ``suggestion`` null and the reason. An intent sent as extents has
no start, goal or vehicle to plan again, nor has a change that sends no flight (a state or a
priority alone): null, with the reason, as has one whose start or goal no plan can use
(inside a building or its margin, or under one that every climb passes): that is known
before the lane is asked. The check that refused it gives its thread back first: the refusal
waits for its suggestion on the event loop (:func:`answered`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

from planner import PlanningError, PlanningMap, PlanningProblem, check_ground_ends
from service.app.runtime import Runtime
from service.flows import convert
from service.flows.airspace_reads import TenantView, airspace_view
from service.flows.reach import mission_horizon_s, window_of
from service.flows.suggestion_hand_off import Handed, Suggested, waited, why_not
from service.flows.suggestion_search import Refusal, planned
from service.maps.cache import MapEntry
from service.problems.bodies import problem_for
from service.problems.errors import IntentConflictError, ServiceError

__all__ = [
    "BUSY_REASON",
    "EXTENTS_REASON",
    "NO_WAYPOINTS_REASON",
    "PendingSuggestion",
    "Refusal",
    "answered",
    "suggestion_for",
]

T = TypeVar("T")

EXTENTS_REASON = (
    "the intent was sent as extents: there is no start, goal and vehicle to plan again (send "
    "a plan's waypoints for a suggestion)"
)
NO_WAYPOINTS_REASON = (
    "the change sends no waypoints (a state or a priority alone): there is no mission to plan "
    "again (send the change with a plan's waypoints for a suggestion)"
)
BUSY_REASON = (
    "no suggestion: refusals come faster than suggestions are planned here, so this one was "
    "answered at once (post it again later for one)"
)


def _unusable_why(error: Exception) -> str:
    """Why an end no plan can use leaves no way out: said apart from a plan made in vain."""
    return f"no suggestion from these ends ({problem_for(error).code}): {error}"


def _none_why(refusal: Refusal) -> str | None:
    """Why the refusal has no mission to plan again, or None when it has one."""
    if refusal.body.waypoints:
        return None
    return EXTENTS_REASON if refusal.body.extents is not None else NO_WAYPOINTS_REASON


@dataclass(frozen=True)
class PendingSuggestion:
    """A refusal whose way out is still to plan: the map, the refusal, the request's arrival.

    ``arrived_at`` is ``time.monotonic`` at the request's arrival: the deadline counts from it.
    The check that refused it attaches it to its :class:`IntentConflictError` (``pending``);
    :func:`answered` plans it once the check's thread is given back.
    """

    entry: MapEntry
    refusal: Refusal
    arrived_at: float


async def answered(runtime: Runtime, work: Callable[..., T], *args: object) -> T:
    """``work(*args)`` on a check thread; a conflict it raises gets its way out, then is raised.

    The suggestion is planned in the lane after the check's thread is free again, so a refusal
    whose suggestion plans for seconds holds none of the threads the other checks need; its
    arrival tells a refusal that waits for its suggestion to stop waiting
    (:mod:`service.flows.suggestion_hand_off`).
    """
    runtime.check_arrivals.arrived()
    try:
        return await runtime.run(work, *args)
    except IntentConflictError as error:
        if isinstance(error.pending, PendingSuggestion):
            handed = await suggestion_for(runtime, error.pending)
            error.suggestion, error.suggestion_reason, error.suggestion_url = handed
            runtime.metrics.suggestions.labels(outcome=_outcome(handed)).inc()
        raise


def _outcome(handed: Handed) -> str:
    """What a refusal's suggestion became, as ``skyroute_intent_suggestions`` counts it."""
    suggestion, reason, url = handed
    if suggestion is not None:
        return "carried"
    if url is not None:
        return "handed_out"
    return "busy" if reason == BUSY_REASON else "none"


async def suggestion_for(runtime: Runtime, pending: PendingSuggestion) -> Handed:
    """The way out of ``pending.refusal``, or None, why not and where it will be (or None).

    The airspace is read as the refusal's tenant sees it, in the lane: only the intents that
    can refuse its way out (:func:`reach_of`).
    """
    why = _none_why(pending.refusal) or _unusable_ends(pending)
    if why is not None:
        return None, why, None
    warming = runtime.warming()
    if warming is not None:
        return None, f"no suggestion: {warming}", None
    if not runtime.suggestion_lane.enter():
        return None, BUSY_REASON, None
    tenant, map_id = pending.refusal.tenant, pending.entry.map_id
    return await waited(runtime, map_id, tenant, lambda: _in_lane(runtime, pending))


def _unusable_ends(pending: PendingSuggestion) -> str | None:
    """Why no plan can start or end where the refusal does, or None (then the lane plans it).

    The endpoints do not depend on the airspace, so such a refusal is answered before the
    lane, without reading the intents or taking a planning place. On a map of walls the check
    is the planner's own; on a map with heights, or with zones that hold only at times or by
    authorisation, it is the least vertical leg every level's plan flies from the ground
    (:func:`planner.check_ground_ends`), among the obstacles that hold for every flight. The
    waypoints are in the map's frame (lon/lat on a GeoJSON map): checked in local metres.
    """
    city, body = pending.entry.city, pending.refusal.body
    if not isinstance(city, PlanningMap):
        return None
    waypoints = body.waypoints or []
    first, last = waypoints[0], waypoints[-1]
    ends = (
        convert.to_local(pending.entry, (first.x, first.y)),
        convert.to_local(pending.entry, (last.x, last.y)),
    )
    uav = convert.uav_config(body.uav)
    try:
        if city.world.has_heights or len(city.world.ruled):
            altitude = convert.altitude_config(body.uav, at_level=True)
            assert altitude is not None  # at a level, the default envelope at least
            check_ground_ends(city.world, ends, altitude, uav.required_clearance_m)
        else:
            PlanningProblem.checked(city, *ends, uav=uav)
    except PlanningError as error:
        return _unusable_why(error)
    return None


def _in_lane(runtime: Runtime, pending: PendingSuggestion) -> Suggested:
    refusal = pending.refusal
    window = reach_of(runtime, refusal.refused.departure_at)
    view = airspace_view(runtime, pending.entry, refusal.tenant, window)
    return _admitted(runtime, pending.entry, _Asked(refusal, view, pending.arrived_at))


def reach_of(runtime: Runtime, departure_at: float) -> tuple[float, float]:
    """When a way out departing from ``departure_at`` on may hold airspace (UNIX seconds).

    It departs at most one mission horizon later and arrives at most one more after that
    (:func:`service.flows.reach.mission_horizon_s`): the window of
    :func:`service.flows.reach.window_of`, as a ``deconflict`` plan's of the same mission. Only
    the intents active then can refuse it: the suggestion reads those, not the whole airspace.
    """
    return window_of(runtime.settings, departure_at, 2 * mission_horizon_s())


@dataclass(frozen=True)
class _Asked:
    """A suggestion admitted to the lane: the refusal, the airspace read, the request's arrival."""

    refusal: Refusal
    view: TenantView
    arrived_at: float


def _admitted(runtime: Runtime, entry: MapEntry, asked: _Asked) -> Suggested:
    try:
        place = runtime.work.admit(asked.arrived_at)
    except ServiceError as refused:  # the queue is full, or the service is stopping
        return None, why_not(refused)
    try:
        deadline = place.deadline(runtime.settings.intent_suggestion_deadline_s)
        return planned(runtime, entry, asked.refusal, asked.view, deadline), None
    except (PlanningError, ServiceError) as error:  # the 409 still comes, saying why
        return None, why_not(error)
    finally:
        runtime.work.release(place)
