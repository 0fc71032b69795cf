"""A fleet on a city map: each mission alone, and among the others, across the windows.

The fleet planner (:func:`planner.fleet.prioritized.plan_fleet`) asks a
:class:`~planner.fleet.maps.FleetMap`; on a city it is :class:`CityFleetMap`. A mission's solo
plan is :func:`planner.city.plan.plan_city` (windows along its coarse route, exact metrics: the
plan ``POST /v1/plan`` gives on the city); its time-aware plan around the others is
:func:`plan_city` among them as moving obstacles: in the window round its own coarse route
where one holds it, else window by window in time. The zones with periods a delayed plan
crosses are checked on the city's own obstacles.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

from planner.city.citymap import CityMap
from planner.city.plan import plan_city
from planner.core.types import PlanResult
from planner.core.zones import ZoneTerms
from planner.fleet.maps import MissionRequest
from planner.moving.tracks import Track
from planner.problem.zone_times import ZoneClearance, zones_crossed

__all__ = ["CityFleetMap"]


@dataclass(frozen=True)
class CityFleetMap:
    """A city map as a fleet plans on it (a :class:`~planner.fleet.maps.FleetMap`)."""

    city: CityMap

    def plan_alone(self, request: MissionRequest) -> PlanResult:
        """The mission planned across the city's windows (:func:`plan_city`)."""
        return self._plan(request, ())

    def plan_among(self, request: MissionRequest, tracks: Sequence[Track]) -> PlanResult | None:
        """The time-aware plan among ``tracks`` (:func:`plan_city` with moving obstacles).

        In the one window round the mission's coarse route where that holds it, else window by
        window in time (each leg among the tracks from when the mission reaches it).
        """
        return self._plan(request, tracks)

    def _plan(self, request: MissionRequest, tracks: Sequence[Track]) -> PlanResult:
        return plan_city(
            self.city,
            request.start,
            request.goal,
            uav=request.uav,
            config=replace(request.config, algorithm=request.algorithm),
            deadline=request.deadline,
            zones=request.zones,
            moving_obstacles=tracks,
        )

    def crossed(self, result: PlanResult, terms: ZoneTerms, clearance: ZoneClearance) -> bool:
        """Whether the plan crosses one of the city's zones with periods while it holds."""
        city = self.city
        return bool(zones_crossed(city.obstacles, city.ruled, result, terms, clearance))
