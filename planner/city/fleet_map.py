"""A fleet on a city map: each mission alone across the windows, among movers in one window.

The fleet planner (:func:`planner.fleet.prioritized.plan_fleet`) asks a
:class:`~planner.fleet.maps.FleetMap`; on a city it is :class:`CityFleetMap`. A mission's solo
plan is :func:`planner.city.plan.plan_city` (windows along its coarse route, exact metrics: the
plan ``POST /v1/plan`` gives on the city). Its time-aware plan around the others needs one map:
the window round its own coarse route (:func:`planner.city.plan.window_for`) where that fits in
``max_window_cells``; a longer mission has none, skips that step and takes its ground delay (a
mission's ``method`` says which step it took). The zones with periods a delayed plan crosses
are checked on the city's own obstacles.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

from planner.city.citymap import CityMap
from planner.city.plan import plan_city, window_for
from planner.core.types import PlanResult
from planner.core.zones import ZoneTerms
from planner.fleet.maps import MissionRequest
from planner.moving.tracks import Track
from planner.planning import plan
from planner.problem.zone_times import ZoneClearance, zones_crossed

__all__ = ["CityFleetMap"]


@dataclass(frozen=True)
class CityFleetMap:
    """A city map as a fleet plans on it (a :class:`~planner.fleet.maps.FleetMap`)."""

    city: CityMap

    def plan_alone(self, request: MissionRequest) -> PlanResult:
        """The mission planned across the city's windows (:func:`plan_city`)."""
        return plan_city(
            self.city,
            request.start,
            request.goal,
            uav=request.uav,
            config=replace(request.config, algorithm=request.algorithm),
            deadline=request.deadline,
            zones=request.zones,
        )

    def plan_among(self, request: MissionRequest, tracks: Sequence[Track]) -> PlanResult | None:
        """The time-aware plan in the one window round the mission's coarse route, if it fits.

        The window is built by the request's deadline; None when the route reaches farther
        than one window holds.
        """
        window = window_for(self.city, [(request.start, request.goal)], request.deadline)
        if window is None:
            return None
        return plan(
            window,
            request.start,
            request.goal,
            algorithm=request.algorithm,
            uav=request.uav,
            config=request.config,
            deadline=request.deadline,
            moving_obstacles=tracks,
            zones=request.zones,
        )

    def crossed(self, result: PlanResult, terms: ZoneTerms, clearance: ZoneClearance) -> bool:
        """Whether the plan crosses one of the city's zones with periods while it holds."""
        city = self.city
        return bool(zones_crossed(city.obstacles, city.ruled, result, terms, clearance))
