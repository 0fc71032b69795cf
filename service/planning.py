"""The work behind the routes, run on worker threads: resolve maps, plan within the deadline.

A request's deadline covers its main plan and its baselines; each batch pair has its own.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from planner import PlanningError, PlanningTimeoutError, PlanResult, Track, plan
from service import convert
from service.cache import MapEntry
from service.maps import resolve_map
from service.runtime import Runtime
from service.schemas import (
    AlgorithmName,
    BatchPair,
    BatchRequest,
    PlannerSettings,
    PlanRequest,
    UAVSettings,
)
from service.tracks import tracks_in

__all__ = ["PlanOutcome", "plan_pair", "run_plan"]


@dataclass(frozen=True)
class PlanOutcome:
    """A main plan on its map, and each baseline's plan or error."""

    entry: MapEntry
    result: PlanResult
    baselines: dict[str, PlanResult | PlanningError]
    plan_call_ms: float  # the main plan's planner call, measuring included


def _plan_once(
    runtime: Runtime,
    entry: MapEntry,
    start: tuple[float, float],
    goal: tuple[float, float],
    uav: UAVSettings,
    settings: PlannerSettings,
    algorithm: AlgorithmName,
    deadline_at: float,
    tracks: tuple[Track, ...],
) -> PlanResult:
    budget_s = runtime.settings.planning_deadline_s
    remaining = deadline_at - time.monotonic()
    try:
        if remaining <= 0:
            raise PlanningTimeoutError(budget_s)
        result = plan(
            entry.city,
            convert.to_local(entry, start),
            convert.to_local(entry, goal),
            algorithm=algorithm,
            uav=convert.uav_config(uav),
            config=convert.planner_config(settings, remaining),
            moving_obstacles=tracks,
        )
    except PlanningTimeoutError:
        runtime.metrics.plans.labels(algorithm=algorithm, outcome="planning_timeout").inc()
        raise PlanningTimeoutError(budget_s) from None
    except PlanningError as error:
        runtime.metrics.plans.labels(algorithm=algorithm, outcome=error.code).inc()
        raise
    runtime.metrics.plans.labels(algorithm=algorithm, outcome=result.status.value).inc()
    runtime.metrics.plan_time.labels(algorithm=algorithm).observe(result.metrics.planning_ms / 1e3)
    return result


def run_plan(runtime: Runtime, request: PlanRequest) -> PlanOutcome:
    """Plan the request's main algorithm, then each baseline, all within one deadline."""
    deadline_at = time.monotonic() + runtime.settings.planning_deadline_s
    entry = resolve_map(runtime, request.map, request.map_id)
    if request.format in ("qgc_plan", "wpl"):
        convert.require_georeference(entry)
    tracks = tracks_in(entry, request.moving_obstacles, runtime.settings)
    main = request.planner.algorithm
    started = time.perf_counter()
    result = _plan_once(
        runtime,
        entry,
        request.start,
        request.goal,
        request.uav,
        request.planner,
        main,
        deadline_at,
        tracks,
    )
    plan_call_ms = (time.perf_counter() - started) * 1e3
    baselines: dict[str, PlanResult | PlanningError] = {}
    for algorithm in dict.fromkeys(request.compare):
        try:
            baselines[algorithm] = _plan_once(
                runtime,
                entry,
                request.start,
                request.goal,
                request.uav,
                request.planner,
                algorithm,
                deadline_at,
                tracks,
            )
        except PlanningError as error:  # a failed baseline is part of the comparison
            baselines[algorithm] = error
    return PlanOutcome(entry, result, baselines, plan_call_ms)


def plan_pair(
    runtime: Runtime,
    entry: MapEntry,
    pair: BatchPair,
    request: BatchRequest,
    tracks: tuple[Track, ...] = (),
) -> PlanResult | PlanningError:
    """One batch pair, with its own deadline; its planning error is its answer.

    ``tracks`` are the batch's moving obstacles, converted once for all pairs.
    """
    deadline_at = time.monotonic() + runtime.settings.planning_deadline_s
    try:
        return _plan_once(
            runtime,
            entry,
            pair.start,
            pair.goal,
            request.uav,
            request.planner,
            request.planner.algorithm,
            deadline_at,
            tracks,
        )
    except PlanningError as error:  # one bad pair never fails the rest
        return error
