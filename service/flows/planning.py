"""The work behind the routes, run on worker threads: resolve maps, plan within the deadline.

One :class:`~planner.Deadline` per request, made at its arrival, covers everything here: the
map build, the main plan, every baseline, and every pair of a batch. Past it the planner stops
at its next check (``planning_timeout``); a cancelled deadline (the client went away, the
service is stopping) stops it the same way (``cancelled``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

from planner import (
    Algorithm,
    CityMap,
    Deadline,
    PlanningCancelledError,
    PlanningError,
    PlanResult,
    Track,
    ZoneTerms,
    plan,
    plan_city,
)
from service.app.registry import resolve_map
from service.app.runtime import Runtime
from service.flows import airspace_reads, convert
from service.flows.tracks import tracks_in
from service.maps.cache import MapEntry
from service.problems.callers_terms import restate
from service.problems.errors import NotOnCityMapError
from service.schemas import (
    AlgorithmName,
    BatchPair,
    BatchRequest,
    Endpoint,
    PlannerSettings,
    PlanRequest,
    UAVSettings,
)

__all__ = ["PlanOutcome", "plan_pair", "run_plan"]


@dataclass(frozen=True)
class PlanOutcome:
    """A main plan on its map, and each baseline's plan or error."""

    entry: MapEntry
    result: PlanResult
    baselines: dict[str, PlanResult | PlanningError]
    plan_call_ms: float  # the main plan's planner call, measuring included
    zones: ZoneTerms = ZoneTerms()  # the flight's terms: which zones held for it (a geofence's)


@dataclass(frozen=True)
class _Job:
    """What every plan of one request shares: map, vehicle, tuning, movers and the deadline."""

    runtime: Runtime
    entry: MapEntry
    uav: UAVSettings
    settings: PlannerSettings
    deadline: Deadline
    tracks: tuple[Track, ...] = ()
    zones: ZoneTerms | None = None

    def plan(self, start: Endpoint, goal: Endpoint, algorithm: AlgorithmName) -> PlanResult:
        """One planner call, counted in the metrics by outcome."""
        metrics = self.runtime.metrics
        try:
            result = self._call(start, goal, algorithm)
        except PlanningError as error:
            metrics.plans.labels(algorithm=algorithm, outcome=error.code).inc()
            restated = restate(self.entry, error, start, goal)
            if restated is error:
                raise
            raise restated from None
        metrics.plans.labels(algorithm=algorithm, outcome=result.status.value).inc()
        metrics.plan_time.labels(algorithm=algorithm).observe(result.metrics.planning_ms / 1e3)
        return result

    def _call(self, start: Endpoint, goal: Endpoint, algorithm: AlgorithmName) -> PlanResult:
        """The planner's call: on a city map the windowed plan (static only), else ``plan``.

        At a level (:func:`convert.altitude_config`) where the request gives ``uav.altitude``,
        the map has heights or an endpoint is in the air.
        """
        local_start, local_goal = (
            convert.endpoint_to_local(self.entry, start),
            convert.endpoint_to_local(self.entry, goal),
        )
        config = convert.planner_config(self.settings, self.deadline.budget_s or 0.0)
        in_air = len(start) == 3 or len(goal) == 3
        altitude = convert.altitude_config(self.uav, self.entry.has_heights or in_air)
        if isinstance(self.entry.city, CityMap) and altitude is not None:
            raise NotOnCityMapError("plans at a level (uav.altitude, a start or goal with z)")
        uav = convert.uav_config(self.uav, altitude)
        if isinstance(self.entry.city, CityMap) and not self.tracks:  # windows along the route
            config = replace(config, algorithm=Algorithm(algorithm))
            return plan_city(
                self.entry.city,
                local_start,
                local_goal,
                uav=uav,
                config=config,
                deadline=self.deadline,
            )
        # a grid map, or on a city the one window round the route (moving obstacles, intents)
        feature = "plans with moving obstacles or intents"
        grid = self.entry.grid_map(feature, [(local_start, local_goal)], self.deadline)
        return plan(
            grid,
            local_start,
            local_goal,
            algorithm=algorithm,
            uav=uav,
            config=config,
            deadline=self.deadline,
            moving_obstacles=self.tracks,
            zones=self.zones,
        )


def run_plan(
    runtime: Runtime, request: PlanRequest, deadline: Deadline, tenant: str
) -> PlanOutcome:
    """Build or find the map, plan the main algorithm, then each baseline, all by ``deadline``.

    With ``deconflict`` the map's intents are moving obstacles, as ``tenant`` sees them. The
    zones that hold are those of the request's departure (default now) and authorisations.
    """
    entry = resolve_map(runtime, request.map, request.map_id, tenant, deadline)
    if request.format in ("geojson", "qgc_plan", "wpl"):  # all in lon/lat, refused before work
        convert.require_georeference(entry, request.format)
    tracks = tracks_in(entry, request.moving_obstacles, runtime.settings, deadline)
    if request.deconflict:
        safety_m = request.uav.safety_distance_m
        horizon_s = convert.planner_config(request.planner, 0.0).time_aware.horizon_s
        tracks += airspace_reads.intent_tracks(
            runtime, entry, tenant, request.departure_at, safety_m, horizon_s
        )
    departure = request.departure_at
    zones = ZoneTerms(
        departure if departure is not None else runtime.clock.unix_s(),
        frozenset(request.authorizations),
    )
    job = _Job(runtime, entry, request.uav, request.planner, deadline, tracks, zones)
    started = time.perf_counter()
    result = job.plan(request.start, request.goal, request.planner.algorithm)
    plan_call_ms = (time.perf_counter() - started) * 1e3
    baselines: dict[str, PlanResult | PlanningError] = {}
    for algorithm in dict.fromkeys(request.compare):
        try:
            baselines[algorithm] = job.plan(request.start, request.goal, algorithm)
        except PlanningCancelledError:
            raise
        except PlanningError as error:  # a failed baseline is part of the comparison
            baselines[algorithm] = error
    return PlanOutcome(entry, result, baselines, plan_call_ms, zones)


def plan_pair(
    runtime: Runtime,
    entry: MapEntry,
    pair: BatchPair,
    request: BatchRequest,
    deadline: Deadline,
    tracks: tuple[Track, ...] = (),
) -> PlanResult | PlanningError:
    """One batch pair within the batch's deadline; its planning error is its answer.

    ``tracks`` are the batch's moving obstacles, converted once for all pairs.
    """
    job = _Job(runtime, entry, request.uav, request.planner, deadline, tracks)
    try:
        return job.plan(pair.start, pair.goal, request.planner.algorithm)
    except PlanningCancelledError:
        raise
    except PlanningError as error:  # one bad pair never fails the rest
        return error
