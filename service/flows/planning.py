"""The work behind ``POST /v1/plan``, run on a worker thread, and missions among the intents.

:func:`run_plan` resolves the map and plans the main algorithm and every baseline, each a
:class:`~service.flows.plan_job.Job`'s call, all within the request's one deadline (the map
build, the main plan, every baseline); with ``deconflict`` among the airspace's intents, read
by the mission's window (:func:`service.flows.reach.window_of`). :class:`Departing` is a
mission among a view's intents as they are for a given departure: what a ``deconflict`` plan,
a refusal's suggestion and a reserved fleet's missions are cleared with.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, replace
from functools import cached_property

from planner import (
    Deadline,
    PlanningCancelledError,
    PlanningError,
    PlanResult,
    ZoneTerms,
    cruise_band,
)
from service.app.registry import resolve_map
from service.app.runtime import Runtime
from service.flows import clearing, convert
from service.flows.airspace_reads import TenantView, airspace_view
from service.flows.intent_obstacles import IntentObstacles
from service.flows.plan_job import Job
from service.flows.reach import mission_horizon_s, window_of
from service.flows.tracks import tracks_in
from service.flows.utm_wire import volume_settings
from service.maps.cache import MapEntry
from service.schemas import Endpoint, PlannerSettings, PlanRequest, UAVSettings

__all__ = ["Departing", "PlanOutcome", "departing", "flat_band", "run_plan"]


@dataclass(frozen=True)
class PlanOutcome:
    """A main plan on its map, and each baseline's plan or error."""

    entry: MapEntry
    result: PlanResult
    baselines: dict[str, PlanResult | PlanningError]
    plan_call_ms: float  # the main plan's planner call, measuring included
    zones: ZoneTerms = ZoneTerms()  # the flight's terms: which zones held for it (a geofence's)
    cleared: clearing.ClearedPlan | None = None  # a deconflicted plan's departure and volumes


@dataclass(frozen=True)
class Departing:
    """A mission planned among the airspace's intents as they are for a given departure.

    ``job`` holds the request's own movers on the clock of ``departure_at`` (UNIX); a plan
    departing later sees them that much earlier, and the intents of ``view`` where they are
    then (:class:`service.flows.intent_obstacles.IntentObstacles`, within ``horizon_s``; only
    those with a volume in ``band_m``, the heights of a flat flight's volumes, when given), and
    the zones that hold then.
    """

    job: Job
    view: TenantView
    departure_at: float
    horizon_s: float
    start: Endpoint
    goal: Endpoint
    band_m: tuple[float, float] | None = None

    def job_at(
        self, departure_at: float, as_volumes: Mapping[str, frozenset[int]] | None = None
    ) -> Job:
        """The job of a plan departing at ``departure_at``.

        ``as_volumes`` names the volumes (by intent id) it sees as discs too.
        """
        job = self.job
        moved = tuple(t.shifted(self.departure_at - departure_at) for t in job.tracks)
        intents = self._intents.at(departure_at, self.horizon_s, as_volumes)
        zones = job.zones if job.zones is not None else ZoneTerms()
        return replace(
            job, tracks=moved + intents, zones=replace(zones, departure_unix_s=departure_at)
        )

    @cached_property
    def _intents(self) -> IntentObstacles:
        """The view's intents as obstacles, made once for every departure tried."""
        job = self.job
        return IntentObstacles(
            self.view,
            job.entry.bounds,
            self.departure_at,
            job.uav.safety_distance_m,
            volume_settings(job.runtime.settings),
            self.band_m,
        )

    def plan(
        self, departure_at: float, as_volumes: Mapping[str, frozenset[int]], deadline: Deadline
    ) -> PlanResult:
        """The main algorithm's plan departing at ``departure_at``, among ``as_volumes`` too.

        Within ``deadline`` (the job's own is the request's).
        """
        job = replace(self.job_at(departure_at, as_volumes), deadline=deadline)
        return job.plan(self.start, self.goal, self.job.settings.algorithm)

    def clearing(self, priority: int, plan_budget_s: float | None = None) -> clearing.Clearing:
        """What :func:`service.flows.clearing.clear_plan` needs to clear it at ``priority``.

        Its first plan gets ``plan_budget_s``, and its replans as much together (None: the
        deadline given to it; :class:`service.flows.clearing.ClearingLimits`).
        """
        job = self.job
        intents = (*self.view.own, *self.view.others)
        return clearing.Clearing(
            runtime=job.runtime,
            entry=job.entry,
            uav=job.uav,
            plan_departing=self.plan,
            refusers=clearing.refusers_of(intents, priority),
            max_delay_s=self.horizon_s,
            only_intents=not job.tracks,
            limits=clearing.ClearingLimits(plan_budget_s=plan_budget_s),
        )


def departing(
    runtime: Runtime,
    entry: MapEntry,
    view: TenantView,
    uav: UAVSettings,
    ends: tuple[Endpoint, Endpoint],
    deadline: Deadline,
) -> Departing:
    """A mission from ``ends[0]`` to ``ends[1]`` with the default tuning and no other movers.

    A flat one (a map without heights) is kept off only the intents in its volumes' band.
    """
    settings = PlannerSettings()
    horizon_s = mission_horizon_s()
    job = Job(runtime, entry, uav, settings, deadline)
    band = None if entry.has_heights else flat_band(runtime, uav)
    return Departing(job, view, runtime.clock.unix_s(), horizon_s, *ends, band)


def flat_band(runtime: Runtime, uav: UAVSettings) -> tuple[float, float]:
    """The heights a flat plan's volumes take: its cruise height, widened (floored at 0)."""
    return cruise_band(convert.flat_cruise_m(uav), runtime.settings.intent_vertical_uncertainty_m)


def _deconflicted(job: Job, request: PlanRequest, tenant: str) -> tuple[clearing.ClearedPlan, Job]:
    """The request's plan departing when its volumes clear every intent (priority 0), its job."""
    runtime = job.runtime
    departure = request.departure_at
    departure = departure if departure is not None else runtime.clock.unix_s()
    horizon_s = convert.planner_config(request.planner, 0.0).time_aware.horizon_s
    window = window_of(runtime.settings, departure, 2 * horizon_s)  # may depart a horizon later
    view = airspace_view(runtime, job.entry, tenant, window)
    departing = Departing(job, view, departure, horizon_s, request.start, request.goal)
    cleared = clearing.clear_plan(departing.clearing(0), departure, job.deadline)
    return cleared, departing.job_at(cleared.departure_at, cleared.as_volumes)


def run_plan(
    runtime: Runtime, request: PlanRequest, deadline: Deadline, tenant: str
) -> PlanOutcome:
    """Build or find the map, plan the main algorithm, then each baseline, all by ``deadline``.

    With ``deconflict`` the map's intents are moving obstacles, as ``tenant`` sees them, and
    the plan departs when its volumes clear them (:mod:`service.flows.clearing`); the
    baselines are planned for that departure too. The zones that hold are those of the
    plan's departure (default now) and the request's authorisations.
    """
    entry = resolve_map(runtime, request.map, request.map_id, tenant, deadline)
    if request.format in ("geojson", "qgc_plan", "wpl"):  # all in lon/lat, refused before work
        convert.require_georeference(entry, request.format)
    tracks = tracks_in(entry, request.moving_obstacles, runtime.settings, deadline)
    now_s = runtime.clock.unix_s()
    zones = convert.zone_terms(request.departure_at, request.authorizations, now_s)
    job = Job(runtime, entry, request.uav, request.planner, deadline, tracks, zones)
    started = time.perf_counter()
    cleared = None
    if request.deconflict:
        cleared, job = _deconflicted(job, request, tenant)
        result = cleared.result
    else:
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
    return PlanOutcome(entry, result, baselines, plan_call_ms, job.zones or zones, cleared)
