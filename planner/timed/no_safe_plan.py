"""Why a time-aware search found no plan: the mover that blocks the static route first, and when.

:func:`no_safe_plan_error` flies the static A* route (no movers) at cruise speed from ``t0_s``
and names the first track that comes closer than its separation along it; where no static route
exists at all the movers are not the cause and the error is the grid's own.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from planner.core.errors import GoalUnreachableError, NoSafePlanError, PlanningError
from planner.moving.separation import first_loss
from planner.moving.tracks import Track
from planner.problem.maps import PlanningMap
from planner.search.astar import astar_search

__all__ = ["no_safe_plan_error"]

Point = tuple[float, float]


def no_safe_plan_error(
    city: PlanningMap, start: Point, goal: Point, tracks: Sequence[Track], required_m: float,
    speed_mps: float, t0_s: float,
) -> PlanningError:  # fmt: skip
    """The error that names the mover blocking the static route first (and when).

    Where no static route exists at all, the movers are not the cause: the goal is
    unreachable (:class:`GoalUnreachableError`), whatever moves.
    """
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
    steps = np.hypot(*np.diff(points, axis=0).T)
    times = t0_s + np.concatenate([[0.0], np.cumsum(steps)]) / speed_mps
    conflicts = []
    for track in tracks:
        when = first_loss(times, points, track, required_m + track.radius_m)
        if when is not None:
            conflicts.append((when, track.id))
    when, obstacle = min(conflicts) if conflicts else (math.nan, None)
    where = f" ({obstacle!r} at t = {when:.1f} s on the direct route)" if obstacle else ""
    return NoSafePlanError(
        f"no plan keeps the separation from the moving obstacles{where}",
        obstacle_id=obstacle,
        time_s=None if obstacle is None else float(when),
    )
