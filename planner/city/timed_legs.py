"""Time-aware city plans: each window planned among the movers from when the flight gets there.

A city plan with moving obstacles chains the windows as the static one does
(:func:`planner.city.plan.plan_city`). A leg leaves its start when the part kept before it
arrives there (``Leg.depart_s``, seconds from the flight's departure): its problem sees the
tracks moved that much earlier (the time-aware planner plans from t = 0 on its movers' clock)
with the horizon that is left, and its plan (or its ``no_safe_plan`` error) is moved back onto
the flight's clock. The cut keeps the times of the part kept (a wait at the cut vertex
included), so the next leg departs when and where the kept part ends; the join lays the parts
end to end, and the separations are measured exactly on the joined path against every track
(the cut parts carry none).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from planner.city.stitching import Leg, Request, cut_index, joined, kept_metrics
from planner.core.errors import BeyondHorizonError, NoSafePlanError
from planner.core.timed_path import TimedPath
from planner.core.types import Bounds, PlanResult
from planner.moving.bands import tracks_met
from planner.moving.movers import MoverPack
from planner.moving.separation import min_separation
from planner.planning import plan_problem
from planner.problem.maps import PlanningMap
from planner.problem.problem import PlanningProblem
from planner.replan.step import rebased

__all__ = ["leg_problem", "plan_leg", "timed_cut", "timed_joined"]


def leg_problem(
    submap: PlanningMap, leg: Leg, goal: tuple[float, float], request: Request
) -> PlanningProblem:
    """The leg's problem on ``submap``: the tracks on the leg's clock, the horizon left to it.

    Without tracks the static problem (``depart_s`` is then 0 and nothing moves).
    """
    config = request.config
    if request.tracks:
        timing = config.time_aware
        left_s = timing.horizon_s - leg.depart_s
        config = replace(config, time_aware=replace(timing, horizon_s=left_s))
    tracks = tuple(track.shifted(-leg.depart_s) for track in request.tracks)
    return PlanningProblem.checked(
        submap, leg.start, goal, request.uav, config, request.deadline, tracks
    )


def plan_leg(problem: PlanningProblem, leg: Leg) -> PlanResult:
    """The leg's plan on the flight's clock: made from t = 0, its times ``leg.depart_s`` later.

    A :class:`NoSafePlanError` is raised on the flight's clock too (its time, or the arrival
    and the horizon of a :class:`BeyondHorizonError`, ``leg.depart_s`` later).
    """
    if not leg.depart_s:
        return plan_problem(problem)
    try:
        return rebased(plan_problem(problem), leg.depart_s)
    except NoSafePlanError as error:
        raise _error_on_flight_clock(error, leg, problem.uav.speed_mps) from error


def _error_on_flight_clock(error: NoSafePlanError, leg: Leg, speed_mps: float) -> NoSafePlanError:
    """The leg's error with its times from the flight's departure."""
    depart_s = leg.depart_s
    if isinstance(error, BeyondHorizonError):
        return BeyondHorizonError(error.arrival_s + depart_s, error.horizon_s + depart_s, speed_mps)
    where = f"({leg.start[0]:g}, {leg.start[1]:g})"
    return NoSafePlanError(
        f"{error} [planned in a city window from {where}, reached at t = {depart_s:.1f} s: the "
        "times in this message count from then]",
        obstacle_id=error.obstacle_id,
        time_s=None if error.time_s is None else error.time_s + depart_s,
    )


def timed_cut(
    result: PlanResult,
    point: np.ndarray,
    submap: PlanningMap,
    next_window: Bounds,
    request: Request,
) -> PlanResult:
    """The timed plan up to the vertex :func:`cut_index` picks, with its times.

    A wait the plan makes at that vertex is kept: the next leg departs once it is over, from
    the point the plan had reached. Without a vertex in the next window the whole plan is kept.
    """
    path = result.path
    index = cut_index(path.points, point, submap, next_window)
    if index is None:
        return result
    index = _end_of_wait(path.points, index)
    kept = TimedPath(path.points[: index + 1], path.times_s[: index + 1])
    metrics = replace(
        kept_metrics(result, kept.points, submap, request),
        wait_s=kept.wait_s,
        arrival_s=kept.end_s,
    )
    return replace(result, path=kept, metrics=metrics)


def _end_of_wait(points: np.ndarray, index: int) -> int:
    """The last index of the run of points at ``points[index]``'s position (a wait there)."""
    while index + 1 < len(points) and np.array_equal(points[index + 1], points[index]):
        index += 1
    return index


def timed_joined(results: list[PlanResult], request: Request, planning_ms: float) -> PlanResult:
    """One timed plan from the legs' plans (on the flight's clock), its metrics combined.

    The static figures as :func:`planner.city.stitching.joined` combines them; the times are
    the legs' own (each leg starts where and when the one before ends), and the separations,
    waits and arrival are measured on the joined path.
    """
    static = joined(results, request.uav, planning_ms)
    first = results[0].path
    points = np.vstack([first.points] + [r.path.points[1:] for r in results[1:]])
    times = np.concatenate([first.times_s] + [r.path.times_s[1:] for r in results[1:]])
    path = TimedPath(points, times)
    uav = request.uav
    movers = MoverPack.of(tracks_met(request.tracks, uav.altitude), uav.required_clearance_m)
    found = movers.separations(path)
    metrics = replace(
        static.metrics,
        min_separation_m=min_separation(found),
        separations=found,
        wait_s=path.wait_s,
        arrival_s=path.end_s,
    )
    return replace(static, path=path, metrics=metrics)
