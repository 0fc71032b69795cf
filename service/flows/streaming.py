"""The closed loop as a stream: the flight of a request, and its events pulled off the event loop.

:func:`prepare_flight` turns a request into the planner's problem and true tracks (on a worker
thread, every limit checked, so a bad request is a problem+json answer before any event), starts
the simulation and pulls its first event (the first plan) in the same thread hop, so that the
answer's headers and the first event leave together as soon as that plan is made.
:func:`flight_events` is the one async generator behind ``POST /v1/replan/stream``: it pulls the
next event of :func:`planner.replan.loop.simulate` on a planning thread (shared with every other
planning request: :meth:`service.app.work.WorkGate.run_step`), one at a time, so the work
runs only as far ahead of the client as the response's buffers hold; when the client goes away
the pull is abandoned and the flight's :class:`~planner.Deadline` cancelled, which stops the
simulation at its next check. While it paces its events (``realtime``) or waits for its client
the stream holds no planning thread and no planning place. When the service stops, the stream
ends at once (a pacing or a step in progress is cut) with an ``error`` event ``shutting_down``
whose id is that of the last event sent, the ``Last-Event-ID`` to resume from elsewhere.
"""

from __future__ import annotations

from collections.abc import AsyncGenerator, AsyncIterator, Iterator
from contextlib import aclosing
from dataclasses import dataclass, replace

from fastapi.sse import ServerSentEvent
from pydantic import BaseModel

from planner import (
    Algorithm,
    CityMap,
    CityReplanner,
    Deadline,
    LevelReplanner,
    PlanningCancelledError,
    PlanningError,
    PlanningProblem,
    Replanner,
    SimulationConfig,
    Track,
    ZoneFeed,
    ZoneRules,
    ZoneTerms,
    city_flight_problem,
    level_flight,
    map_for_flight,
    simulate,
)
from service.app.registry import resolve_map
from service.app.runtime import Runtime
from service.flows import convert, replan_events
from service.flows.published_zones import HeldZoneMaps, published_in
from service.flows.stream_stops import STOPPED, shutting_down_event, unless_stopping
from service.flows.tracks import tracks_in
from service.maps.cache import MapEntry
from service.problems.bodies import problem_for
from service.problems.callers_terms import restate
from service.problems.errors import NotOnCityMapError, ServiceError
from service.schemas import Problem
from service.schemas.streaming import ReplanStreamRequest, SessionStart

__all__ = ["ZONES_ACROSS", "Flight", "flight_events", "prepare_flight", "problem_of"]

# what a flight across a city's windows does not take yet (its loop plans on no one map)
ZONES_ACROSS = "zones published during a flight farther than one window"


@dataclass(frozen=True)
class Flight:
    """A prepared closed loop: the problem, the true tracks, how to simulate, how to pace."""

    entry: MapEntry
    problem: PlanningProblem
    true_tracks: tuple[Track, ...]
    simulation: SimulationConfig
    realtime: bool
    endpoints: tuple[tuple[float, float], tuple[float, float]]  # start and goal as sent
    events: Iterator[object]  # the simulation, started
    first: tuple[str, BaseModel] | PlanningError | ServiceError | object  # its first event...
    zone_maps: HeldZoneMaps  # the maps with its published zones, held in the cache until it ends


def terms_of(runtime: Runtime, request: ReplanStreamRequest | SessionStart) -> ZoneTerms:
    """The zone terms of a stream's or session's flight: its departure and authorisations."""
    return convert.zone_terms(request.departure_at, request.authorizations, runtime.clock.unix_s())


def problem_of(
    runtime: Runtime,
    entry: MapEntry,
    request: ReplanStreamRequest | SessionStart,
    deadline: Deadline,
    terms: ZoneTerms,
) -> tuple[PlanningProblem, Replanner | None]:
    """The planner's problem of a stream's or session's request (checked), and its replanner.

    On a city map whose one window round the flight's coarse route does not hold it, the
    problem of a flight across the city (:func:`planner.city_flight_problem`) and the
    :class:`planner.CityReplanner` that makes its plans there (the zones that cannot meet the
    flight left out; flat at the preferred cruise); else, with a vertical envelope,
    ``planner.LevelReplanner(planner.level_flight)`` (the level ``POST /v1/plan`` chooses,
    kept for the flight); else None (a flat flight on the problem's own map).

    The vehicle has its vertical envelope where the request gives one or the map has heights
    (movers out of reach of its heights are left out: :mod:`planner.moving.bands`). The map is
    that of the zones that hold for the request's zone terms (:func:`planner.map_for_flight`:
    one map for the whole closed loop, so a zone that holds at some time from departure to the
    planner's horizon is held throughout; ``terms``: :func:`terms_of`). An endpoint's error is
    said in the caller's frame.
    """
    endpoints = (request.start, request.goal)
    start, goal = (convert.to_local(entry, point) for point in endpoints)
    config = convert.planner_config(request.planner, runtime.settings.planning_deadline_s)
    config = replace(config, algorithm=Algorithm(request.planner.algorithm))
    altitude = convert.altitude_config(request.uav, entry.has_heights)
    uav = convert.uav_config(request.uav, altitude)
    try:
        grid = entry.grid_map("replanning streams and sessions", [(start, goal)], deadline)
        if grid is None:
            assert isinstance(entry.city, CityMap)
            across = city_flight_problem(entry.city, (start, goal), uav, config, deadline, terms)
            return across, CityReplanner(entry.city, terms)
        flight_map = map_for_flight(grid, terms, config.time_aware.horizon_s, deadline)
        problem = PlanningProblem.checked(flight_map, start, goal, uav, config, deadline)
        return problem, LevelReplanner(level_flight) if altitude is not None else None
    except PlanningError as error:
        raise restate(entry, error, *endpoints) from None


def prepare_flight(
    runtime: Runtime, request: ReplanStreamRequest, deadline: Deadline, tenant: str
) -> Flight:
    """Resolve the map (an inline one kept for ``tenant``), check the endpoints and tracks.

    Raises the errors that become 4xx. ``deadline`` bounds the whole flight
    (``stream_deadline_s``); cancelling it stops it. Its published zones are checked here, and
    taken by the simulation at their times (their maps held in the cache: ``zone_maps``).
    """
    entry = resolve_map(runtime, request.map, request.map_id, tenant, deadline)
    tracks = tracks_in(entry, request.moving_obstacles, runtime.settings, deadline)
    zones = published_in(entry, request.published_zones, runtime.settings)
    terms = terms_of(runtime, request)
    problem, replanner = problem_of(runtime, entry, request, deadline, terms)
    if isinstance(replanner, CityReplanner) and zones:
        raise NotOnCityMapError(ZONES_ACROSS, field="published_zones")
    sim = request.simulation
    config = SimulationConfig(
        dt_s=sim.dt_s,
        horizon_s=sim.horizon_s,
        observe=sim.observe,
        max_steps=sim.max_steps,
        progress_every=sim.progress_every,
    )
    zone_maps = HeldZoneMaps(runtime.cache, entry)
    feed = ZoneFeed(zones, ZoneRules(terms, zone_maps))
    events = simulate(problem, tracks, config, feed, replanner)
    endpoints = (request.start, request.goal)
    flight = Flight(
        entry, problem, tracks, config, sim.realtime, endpoints, events, _END, zone_maps
    )
    try:
        first = _pull(runtime, flight, events)
    except (PlanningError, ServiceError) as error:  # the stream's first event will say it
        first = error
    return replace(flight, first=first)


_END = object()


def _pull(
    runtime: Runtime, flight: Flight, events: Iterator[object]
) -> tuple[str, BaseModel] | object:
    """The next event as (name, data), or ``_END``; runs on a worker thread."""
    runtime.metrics.replan_work.inc()
    try:
        event = next(events, _END)
        if event is _END:
            return _END
        cruise_m = replan_events.cruise_of(flight.problem)
        name, data = replan_events.event_out(flight.entry, event, cruise_m)
        runtime.metrics.replan_events.labels(event=name).inc()
        return name, data
    finally:
        runtime.metrics.replan_work.dec()


def _pace(time_s: float, start: list[float], now_s: float) -> float:
    """Seconds to wait at ``now_s`` (monotonic) until ``time_s`` of simulation time has passed.

    The first call records the start, ``(now_s, time_s)``, in ``start`` (no wait).

    >>> start = []
    >>> _pace(2.0, start, 100.0), _pace(3.5, start, 100.5), _pace(4.0, start, 103.0)
    (0.0, 1.0, 0.0)
    """
    if not start:
        start.extend((now_s, time_s))
        return 0.0
    wall_start, sim_start = start
    return max(0.0, wall_start + (time_s - sim_start) - now_s)


async def flight_events(
    runtime: Runtime, flight: Flight, resume_after: int | None = None
) -> AsyncIterator[ServerSentEvent]:
    """The flight's events with ids 0, 1, ...; those up to ``resume_after`` are skipped.

    The simulation is deterministic, so a resumed stream re-runs it and skips what the client
    has (stateless: any worker or replica can resume a stream). A planning error ends the
    stream with an ``error`` event; the client going away cancels the flight's deadline. The
    flight holds its stream's place for as long as it runs; each step takes a planning thread
    (:meth:`~service.app.work.WorkGate.run_step`). A shutdown ends it with ``shutting_down``.
    """
    try:
        async with aclosing(_events(runtime, flight, resume_after)) as events:
            async for event in events:
                yield event
    finally:
        flight.problem.deadline.cancel()  # stops a pull still running on its thread
        flight.zone_maps.release()


def _delay(runtime: Runtime, flight: Flight, data: BaseModel, start: list[float]) -> float:
    """How long to hold the event back: its pace on the runtime's clock, if realtime, else 0."""
    if not flight.realtime:
        return 0.0
    return _pace(replan_events.time_of(data), start, runtime.clock.monotonic_s())


def _problem_of(flight: Flight, error: PlanningError | ServiceError) -> Problem:
    """The problem of an error that ends the flight, its places said in the request's frame."""
    if isinstance(error, PlanningError):
        return problem_for(restate(flight.entry, error, *flight.endpoints))
    return problem_for(error)


async def _events(
    runtime: Runtime, flight: Flight, resume_after: int | None
) -> AsyncGenerator[ServerSentEvent]:
    clock = runtime.clock
    start: list[float] = []  # the pace's (monotonic, simulation) seconds at the first event
    outcome = "disconnected"
    sequence = 0
    last_sent = resume_after  # what a client resumes after
    item = flight.first
    try:
        while True:
            if isinstance(item, PlanningError | ServiceError):
                outcome = "error"
                problem = _problem_of(flight, item)
                runtime.metrics.replan_events.labels(event="error").inc()
                yield ServerSentEvent(event="error", id=str(sequence), data=problem)
                return
            if item is _END:
                outcome = "done"
                return
            assert isinstance(item, tuple)
            name, data = item
            if resume_after is None or sequence > resume_after:
                delay_s = _delay(runtime, flight, data, start)
                paced = await unless_stopping(runtime, clock.sleep, delay_s) if delay_s else None
                if paced is STOPPED:
                    break
                yield ServerSentEvent(event=name, id=str(sequence), data=data)
                last_sent = sequence
            sequence += 1
            item = await unless_stopping(runtime, _step, runtime, flight)
            cut = isinstance(item, PlanningCancelledError) and runtime.work.stopping
            if item is STOPPED or cut:
                break
        outcome = "shutting_down"
        runtime.metrics.replan_events.labels(event="error").inc()
        yield shutting_down_event(last_sent)
    finally:
        runtime.metrics.replan_streams.labels(outcome=outcome).inc()


async def _step(runtime: Runtime, flight: Flight) -> object:
    """The flight's next event (or ``_END``, or the error), on a planning thread.

    The error is the planner's, :class:`OverloadedError` when no thread came free in time, or
    ``map_memory_full`` when a published zone's map finds no room in the map cache.
    """
    try:  # each step on a planning thread, shared with every other planning request
        return await runtime.work.run_step(
            flight.problem.deadline, _pull, runtime, flight, flight.events
        )
    except (PlanningError, ServiceError) as error:
        return error
