"""Why a time-aware search found no plan: the mover that blocks the static route first, and when.

:func:`no_safe_plan_error` flies the static A* route (no movers) at cruise speed from t = 0 (the
problem's departure) and names the first track that comes closer than its separation along it;
where no static route exists at all the movers are not the cause and the error is the grid's own,
and where that route arrives after the horizon the horizon is the cause
(:class:`~planner.core.errors.BeyondHorizonError`).
"""

from __future__ import annotations

import math

import numpy as np

from planner.core.errors import (
    BeyondHorizonError,
    GoalUnreachableError,
    NoSafePlanError,
    PlanningError,
)
from planner.core.timed_path import TimedPath
from planner.moving.movers import MoverPack
from planner.moving.separation import first_loss
from planner.problem.problem import PlanningProblem
from planner.search.astar import astar_search

__all__ = ["no_safe_plan_error"]


def no_safe_plan_error(problem: PlanningProblem, movers: MoverPack) -> PlanningError:
    """The error that names the mover blocking the static route first (and when).

    Where no static route exists at all, the movers are not the cause: the goal is
    unreachable (:class:`GoalUnreachableError`), whatever moves; where the static route
    arrives after the horizon, the horizon is (:class:`BeyondHorizonError`).
    """
    city, start, goal = problem.city, problem.start, problem.goal
    required_m = problem.required_clearance_m
    free = city.free_mask(required_m)
    try:
        route = astar_search(free, city.grid.cell_of(*start), city.grid.cell_of(*goal))
    except GoalUnreachableError as error:
        return error
    except PlanningError:  # the start is off the free grid (a replan mid-path): no route
        return NoSafePlanError(
            "no plan keeps the separation from the moving obstacles", obstacle_id=None, time_s=None
        )
    points = np.vstack([start, city.grid.centers_of(route.cells), goal])
    flown = TimedPath.flown(points, problem.uav.speed_mps)
    horizon_s = problem.config.time_aware.horizon_s
    if flown.end_s > horizon_s:
        return BeyondHorizonError(flown.end_s, horizon_s, problem.uav.speed_mps)
    conflicts = []
    for track in movers.tracks:
        when = first_loss(flown, track, required_m + track.radius_m)
        if when is not None:
            conflicts.append((when, track.id))
    when, obstacle = min(conflicts) if conflicts else (math.nan, None)
    where = f" ({obstacle!r} at t = {when:.1f} s on the direct route)" if obstacle else ""
    return NoSafePlanError(
        f"no plan keeps the separation from the moving obstacles{where}",
        obstacle_id=obstacle,
        time_s=None if obstacle is None else float(when),
    )
