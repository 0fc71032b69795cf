"""The work of one live replanning session (WebSocket), run on worker threads, message by message.

A :class:`SessionState` holds the session's map and :class:`planner.replan.session.ReplanSession`;
:func:`handle` applies one validated client message to it and returns the reply to send, or
None when the plan did not change. Each step that plans (``start``, and every observation or
position) has the planning deadline of one request, given by the route, and ends with the
session's ``stream_deadline_s`` at the latest. The session's map is held in the map cache
(:meth:`service.maps.cache.MapCache.hold`) for as long as the session has it, so it counts in
the cache's budget, and so is each map with a zone published during it
(:class:`service.flows.published_zones.HeldZoneMaps`); :meth:`SessionState.close` gives them
back and drops every reference.
"""

from __future__ import annotations

import threading
from dataclasses import replace
from typing import Any

from planner import (
    CityReplanner,
    Deadline,
    PlanningCancelledError,
    PlanningError,
    ReplanEvent,
    ReplanSession,
    ZoneRules,
)
from service.app.registry import resolve_map
from service.app.runtime import Runtime
from service.flows import convert, replan_events
from service.flows.published_zones import HeldZoneMaps, zone_in
from service.flows.streaming import ZONES_ACROSS, problem_of, terms_of
from service.flows.tracks import tracks_in
from service.maps.cache import MapCache, MapEntry
from service.problems.callers_terms import restate
from service.problems.errors import (
    NotOnCityMapError,
    SessionNotStartedError,
    SessionStartedError,
)
from service.schemas import Point
from service.schemas.streaming import (
    ObservationMessage,
    PlanData,
    PositionMessage,
    ReplanData,
    SessionStart,
    ZoneMessage,
)

__all__ = ["SessionState", "handle"]


class SessionState:
    """One WebSocket's session: its map, the planner's session, and the deadlines to cancel.

    ``endpoints`` are start and goal as the client sent them (its errors are said in them);
    ``deadline`` is the whole session's (from its start), ``step`` that of the step running.
    The map is held in ``cache`` from :meth:`hold` until :meth:`close` (or :meth:`unhold`
    after a start that failed); a hold asked for after :meth:`close` (a start still running
    on its thread when the client went away) is refused.
    """

    def __init__(self, cache: MapCache, tenant: str) -> None:
        self.tenant = tenant  # the API key's: an inline map is kept for it
        self.entry: MapEntry | None = None
        self.session: ReplanSession | None = None
        self.zone_maps: HeldZoneMaps | None = None
        self.endpoints: tuple[Point, Point] | None = None
        self.deadline = Deadline.never()
        self.step = Deadline.never()
        self._cache = cache
        self._held: str | None = None
        self._closed = False
        self._lock = threading.Lock()

    def begin_step(self, step: Deadline) -> Deadline:
        """The deadline of the step about to run: ``step``, or the session's end if sooner."""
        self.step = step.until(self.deadline)
        return self.step

    def hold(self, entry: MapEntry) -> MapEntry:
        """Hold the session's map in the cache; the cached entry to plan on."""
        with self._lock:
            if self._closed:
                raise PlanningCancelledError("the session is closed")
            held = self._cache.hold(entry)
            self._held = held.map_id
            return held

    def unhold(self) -> None:
        """Give the map back and forget the session's problem."""
        with self._lock:
            if self._held is not None:
                self._cache.release(self._held)
            self._held = None
            if self.zone_maps is not None:
                self.zone_maps.release()
            self.entry, self.session, self.endpoints = None, None, None
            self.zone_maps = None

    def close(self) -> None:
        """Stop any work of this session (the client went away) and give its map back."""
        self.deadline.cancel()
        self.step.cancel()
        with self._lock:
            self._closed = True
        self.unhold()


def _start(
    runtime: Runtime, state: SessionState, message: SessionStart, step: Deadline
) -> dict[str, Any]:
    if state.session is not None:
        raise SessionStartedError("the session has started; open a new one for a new problem")
    state.deadline = Deadline.after(runtime.settings.stream_deadline_s)  # close() cancels it
    deadline = state.begin_step(step)
    entry = resolve_map(runtime, message.map, message.map_id, state.tenant, deadline)
    entry = state.hold(entry)
    zone_maps = HeldZoneMaps(runtime.cache, entry)
    try:
        session = _session(runtime, entry, message, deadline, zone_maps)
    except BaseException:
        state.unhold()
        raise
    state.entry, state.session, state.zone_maps = entry, session, zone_maps
    state.endpoints = (message.start, message.goal)
    plan = replan_events.timed_plan(entry, session.plan, replan_events.cruise_of(session.problem))
    data = PlanData(time_s=float(session.plan.times_s[0]), plan=plan)
    return {"type": "plan", **data.model_dump(mode="json")}


def _session(
    runtime: Runtime,
    entry: MapEntry,
    message: SessionStart,
    deadline: Deadline,
    zone_maps: HeldZoneMaps,
) -> ReplanSession:
    """The planner's session of a start message, its first plan made by ``deadline``.

    The maps with the zones published during it are made by ``zone_maps``.

    Its errors are said in the caller's terms.
    """
    tracks = tracks_in(entry, message.moving_obstacles, runtime.settings, deadline)
    terms = terms_of(runtime, message)
    problem, replanner = problem_of(runtime, entry, message, deadline, terms)
    zones = ZoneRules(terms, zone_maps)
    try:
        problem = replace(problem, moving_obstacles=tracks)
        return ReplanSession(problem, zones=zones, replanner=replanner)
    except PlanningError as error:  # the first plan: said in the caller's frame
        raise restate(entry, error, message.start, message.goal) from None


def handle(
    runtime: Runtime,
    state: SessionState,
    message: SessionStart | ObservationMessage | PositionMessage | ZoneMessage,
    step: Deadline,
) -> dict[str, Any] | None:
    """Apply one message by ``step`` (the step's deadline, the session's end at the latest).

    The reply (``plan`` or ``replan``), or None if the plan is unchanged. A ``zone`` is
    checked against the map (:func:`~service.flows.published_zones.zone_in`) before the session
    sees it; a bad one is refused and the session goes on.
    """
    if isinstance(message, SessionStart):
        return _start(runtime, state, message, step)
    if state.session is None or state.entry is None or state.endpoints is None:
        raise SessionNotStartedError("send a 'start' message first", field="type")
    entry, session = state.entry, state.session
    session.bound_by(state.begin_step(step))
    event: ReplanEvent | None
    if isinstance(message, ZoneMessage):
        if isinstance(session.replanner, CityReplanner):
            raise NotOnCityMapError(ZONES_ACROSS, field="zone")
        zone = zone_in(entry, message.zone, runtime.settings.track_extent_margin_m, "zone")
    else:
        position = convert.to_local(entry, message.position)
    try:
        if isinstance(message, ZoneMessage):
            event = session.publish_zone(message.t, zone)
        elif isinstance(message, ObservationMessage):
            event = session.observe(message.obstacle_id, message.radius_m, message.t, position)
        else:
            event = session.update_uav(message.t, position)
    except PlanningError as error:  # a replan's error, said as the stream says it
        restated = restate(entry, error, *state.endpoints)
        if restated is error:
            raise
        raise restated from None
    if event is None:
        return None
    name, data = replan_events.event_out(entry, event, replan_events.cruise_of(session.problem))
    assert isinstance(data, ReplanData) and name == "replan"
    runtime.metrics.replan_events.labels(event=name).inc()
    return {"type": "replan", **data.model_dump(mode="json")}
