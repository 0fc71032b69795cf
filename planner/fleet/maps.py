"""What a fleet plans on: a mission's plan alone, its plan among movers, the zones it crosses.

:class:`FleetMap` is the one object the fleet planner asks (:mod:`planner.fleet.prioritized`):
a flat grid map answers on itself (:class:`GridFleetMap`, the plans :func:`planner.plan`
makes); a city map (:mod:`planner.city.fleet_map`, the layer above) plans a mission alone
across its windows, and among movers only where one window holds the mission's route. The
conflicts between motions are checked exactly on the motions, whatever the map.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

from planner.core.config import Algorithm, PlannerConfig
from planner.core.deadline import Deadline
from planner.core.types import PlanResult
from planner.core.vehicle import UAVConfig
from planner.core.zones import ZoneTerms
from planner.moving.tracks import Track
from planner.planning import plan
from planner.problem.maps import PlanningMap
from planner.problem.zone_times import ZoneClearance, zones_crossed

__all__ = ["FleetMap", "GridFleetMap", "MissionRequest"]


@dataclass(frozen=True)
class MissionRequest:
    """One plan of a mission as the fleet asks it: flat ``uav``, by ``deadline``, in ``zones``."""

    start: tuple[float, float]
    goal: tuple[float, float]
    algorithm: Algorithm
    uav: UAVConfig
    config: PlannerConfig
    deadline: Deadline
    zones: ZoneTerms | None


class FleetMap(Protocol):
    """The map a fleet plans on, as the fleet planner uses it."""

    def plan_alone(self, request: MissionRequest) -> PlanResult:
        """The mission's plan with no other UAV about (its *solo* plan)."""
        ...

    def plan_among(self, request: MissionRequest, tracks: Sequence[Track]) -> PlanResult | None:
        """Its time-aware plan around ``tracks``; None where this map has no one map for it."""
        ...

    def crossed(self, result: PlanResult, terms: ZoneTerms, clearance: ZoneClearance) -> bool:
        """Whether the plan crosses a zone with periods while it holds for ``terms``."""
        ...


@dataclass(frozen=True)
class GridFleetMap:
    """A grid map: every plan of a fleet on it, alone or among movers, is :func:`plan`'s."""

    city: PlanningMap

    def plan_alone(self, request: MissionRequest) -> PlanResult:
        """:func:`plan` of the mission, without movers."""
        return self._plan(request, ())

    def plan_among(self, request: MissionRequest, tracks: Sequence[Track]) -> PlanResult | None:
        """:func:`plan` of the mission among ``tracks`` (time-aware), on this map."""
        return self._plan(request, tracks)

    def _plan(self, request: MissionRequest, tracks: Sequence[Track]) -> PlanResult:
        return plan(
            self.city,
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
        """Whether the plan crosses one of the map's zones with periods while it holds."""
        world = self.city.world
        return bool(zones_crossed(world.members, world.ruled, result, terms, clearance))
