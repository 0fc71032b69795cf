"""The closed loop across a city: every plan of a stream or session made by ``plan_city``.

Where one fine window round the flight's coarse route holds it, a stream or a session plans on
that window as on a map of its own (:func:`planner.city.plan.window_for`). Farther, the loop
(:func:`planner.replan.loop.simulate`, :class:`planner.replan.session.ReplanSession`) keeps
deciding when to replan, and :class:`CityReplanner` makes each plan: :func:`plan_city` from
where the vehicle is, at the time it is there, to the goal, among the predicted tracks moved
onto that clock (each window's leg time-aware from when the flight reaches it:
:mod:`planner.city.timed_legs`). Why not a loop on the window of the stretch ahead, moved on as
the vehicle flies: a plan made in one window cannot see a mover in the next, and the flight
would need a hand-over of plans and events at every window's edge; ``plan_city`` already makes
a time-aware plan across windows, its tiles leased one at a time from the city's cache (so
within its budget) and built by the request's deadline. The cost: a replan is a fresh city
plan (no APF detour, no local replan), ``method`` ``replan``.

:func:`city_flight_problem` is the loop's problem: the endpoints checked exactly on the city,
its map a few cells round the start (only its vehicle, tuning, deadline and endpoints are read;
every plan comes from the city).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from planner.city.citymap import CityMap
from planner.city.plan import inside_city, plan_city
from planner.city.windows import window_around
from planner.city.zone_sets import left_out
from planner.core.config import PlannerConfig
from planner.core.deadline import Deadline
from planner.core.types import PlanResult
from planner.core.vehicle import UAVConfig
from planner.core.zones import ZoneTerms
from planner.geometry.world import polyline_of
from planner.problem.endpoints import check_endpoint
from planner.problem.maps import PlanningMap
from planner.problem.problem import PlanningProblem
from planner.replan.step import Conflict, ReplanReason, Situation, reason_for, rebased

__all__ = ["CityReplanner", "city_flight_problem", "kept_distance_m"]


@dataclass(frozen=True)
class CityReplanner:
    """The closed loop's plans across ``city`` (a :class:`~planner.replan.replanner.Replanner`).

    ``zones`` are the flight's zone terms (:func:`plan_city`'s): the zones that cannot meet it
    are left out of its plans and of its measured clearance.
    """

    city: CityMap
    zones: ZoneTerms | None = None

    def fix(
        self,
        problem: PlanningProblem,
        plan: PlanResult | None,
        conflict: Conflict | None,
        situation: Situation,
    ) -> tuple[PlanResult, ReplanReason]:
        """A fresh city plan from the situation's position and time to the goal.

        ``plan`` (the current one) is not reused: no detour or local replan is tried here.
        Raises the planner's errors (``NoSafePlanError``, ``GoalUnreachableError``).
        """
        started = time.perf_counter()
        now_s, here = situation.now_s, situation.position
        fresh = plan_city(
            self.city,
            (float(here[0]), float(here[1])),
            problem.goal,
            uav=problem.uav,
            config=problem.config,
            deadline=problem.deadline,
            zones=self.zones,
            moving_obstacles=situation.movers.shifted(-now_s).tracks,
        )
        took_ms = (time.perf_counter() - started) * 1e3
        return rebased(fresh, now_s), reason_for(conflict, "replan", took_ms)

    def flown_clearance_m(self, problem: PlanningProblem, points: np.ndarray) -> float:
        """The exact least distance from the polyline to the city's obstacles that hold for it."""
        left = left_out(self.city, self.zones, problem.config.time_aware.horizon_s)
        return kept_distance_m(self.city, polyline_of(points), left)


def kept_distance_m(city: CityMap, line: shapely.Geometry, left: frozenset[int]) -> float:
    """The exact least distance from ``line`` to the city's obstacles but ``left`` (inf: none).

    The nearest obstacle, unless it is left out; then those within a distance doubled until
    one kept is among them.
    """
    nearest, found = city.tree.query_nearest(line, return_distance=True, all_matches=False)
    if not len(found) or int(nearest[0]) not in left:
        return float(found[0]) if len(found) else math.inf
    reach_m = max(float(found[0]), city.resolution_m)
    widest_m = math.hypot(city.bounds.width_m, city.bounds.height_m)
    while reach_m <= 2 * widest_m:
        hits = city.tree.query(line, predicate="dwithin", distance=reach_m)
        kept = [city.obstacles[i].geometry for i in hits if int(i) not in left]
        if kept:
            return float(shapely.distance(line, kept).min())
        reach_m *= 2
    return math.inf


def city_flight_problem(
    city: CityMap,
    ends: tuple[Sequence[float], Sequence[float]],
    uav: UAVConfig,
    config: PlannerConfig,
    deadline: Deadline,
    zones: ZoneTerms | None = None,
) -> PlanningProblem:
    """The closed loop's problem of a flight from ``ends[0]`` to ``ends[1]`` across ``city``.

    Each endpoint is checked as :meth:`PlanningProblem.checked` checks it (start first), on
    the few cells round it; the problem's map is the start's.
    """
    left = left_out(city, zones, config.time_aware.horizon_s)
    start_map, start = _checked_end(city, ends[0], "start", uav, (deadline, left))
    _, goal = _checked_end(city, ends[1], "goal", uav, (deadline, left))
    return PlanningProblem(start_map, start, goal, uav, config, deadline)


def _checked_end(
    city: CityMap,
    point: Sequence[float],
    which: str,
    uav: UAVConfig,
    build: tuple[Deadline, frozenset[int]],
) -> tuple[PlanningMap, tuple[float, float]]:
    """The map of the cells round ``point`` (within its clearance) and the checked point."""
    x, y = inside_city(city, point, which)
    required_m = uav.required_clearance_m
    box = window_around(
        np.array([[x, y]]),
        city.bounds,
        band_m=required_m + city.resolution_m,
        tile_m=city.resolution_m,
    )
    near = city.submap(box, *build)
    return near, check_endpoint(near, (x, y), which, required_m)
