"""One request's planner call: its map, vehicle, tuning, movers, zone terms and deadline.

A :class:`Job` holds what every plan of one request shares, and makes each plan: on a city map
:func:`planner.plan_city` (or at a level), else :func:`planner.plan`, counted in the metrics by
outcome and its errors put in the caller's terms. One :class:`~planner.Deadline` per request,
made at its arrival, covers every plan of it: past it the planner stops at its next check
(``planning_timeout``); a cancelled deadline (the client went away, the service is stopping)
stops it the same way (``cancelled``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

from planner import (
    Algorithm,
    CityMap,
    Deadline,
    PlannerConfig,
    PlanningError,
    PlanResult,
    Track,
    UAVConfig,
    ZoneTerms,
    plan,
    plan_city,
    plan_city_at_level,
)
from service.app.allocator import give_back_freed_memory
from service.app.runtime import Runtime
from service.flows import convert
from service.maps.cache import MapEntry
from service.problems.callers_terms import restate
from service.schemas import AlgorithmName, Endpoint, PlannerSettings, UAVSettings

__all__ = ["Job"]


@dataclass(frozen=True)
class Job:
    """What every plan of one request shares: map, vehicle, tuning, movers, zone terms, deadline.

    ``zones`` None: every zone holds at every time.
    """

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

    def _on_city(
        self,
        city: CityMap,
        ends: tuple[Sequence[float], Sequence[float]],
        uav: UAVConfig,
        config: PlannerConfig,
    ) -> PlanResult:
        """The city's plan: at a level without movers (round what reaches it), else flat."""
        start, goal = ends
        if uav.altitude is not None and not self.tracks:
            return plan_city_at_level(
                city, start, goal, uav=uav, config=config, deadline=self.deadline, zones=self.zones
            )
        return plan_city(
            city,
            start,
            goal,
            uav=uav,
            config=config,
            deadline=self.deadline,
            zones=self.zones,
            moving_obstacles=self.tracks,
        )

    def _call(self, start: Endpoint, goal: Endpoint, algorithm: AlgorithmName) -> PlanResult:
        """The planner's call: on a city map :func:`plan_city`, else ``plan``.

        On a city the plan runs in windows along the route; with moving obstacles (the
        request's, or intents') in the one window round the route where it holds the flight,
        else window by window in time. At a level (:func:`convert.altitude_config`) where the
        request gives ``uav.altitude``, the map has heights or an endpoint is in the air (on a
        city :func:`planner.plan_city_at_level`, round what reaches the level, one level).
        """
        local_start, local_goal = (
            convert.endpoint_to_local(self.entry, start),
            convert.endpoint_to_local(self.entry, goal),
        )
        config = convert.planner_config(self.settings, self.deadline.budget_s or 0.0)
        in_air = len(start) == 3 or len(goal) == 3
        altitude = convert.altitude_config(self.uav, self.entry.has_heights or in_air)
        uav = convert.uav_config(self.uav, altitude)
        if isinstance(self.entry.city, CityMap):
            config = replace(config, algorithm=Algorithm(algorithm))
            try:
                return self._on_city(self.entry.city, (local_start, local_goal), uav, config)
            finally:
                give_back_freed_memory()  # the windows' arrays it freed (service.app.allocator)
        return plan(
            self.entry.city,
            local_start,
            local_goal,
            algorithm=algorithm,
            uav=uav,
            config=config,
            deadline=self.deadline,
            moving_obstacles=self.tracks,
            zones=self.zones,
        )
