"""The planning problem: one object that carries map, endpoints, vehicle, tuning and deadline."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from planner.core.config import PlannerConfig, UAVConfig
from planner.core.deadline import Deadline
from planner.moving.tracks import Track
from planner.problem.maps import PlanningMap

__all__ = ["PlanningProblem", "Point"]

Point = tuple[float, float]


@dataclass(frozen=True)
class PlanningProblem:
    """What one plan needs, passed down every stage instead of long argument lists.

    ``city`` is the built map (a :class:`planner.PlanningMap` is called ``city`` everywhere);
    ``start`` and ``goal`` are checked world points (metres); ``deadline`` bounds the whole call.
    ``moving_obstacles`` are the tracks a time-aware plan keeps its separation from (the plan
    departs at t = 0 on their clock).
    """

    city: PlanningMap
    start: Point
    goal: Point
    uav: UAVConfig = UAVConfig()
    config: PlannerConfig = PlannerConfig()
    deadline: Deadline = field(default_factory=Deadline.never)
    moving_obstacles: tuple[Track, ...] = ()

    @property
    def required_clearance_m(self) -> float:
        """Smallest allowed distance from the UAV's centre to a static obstacle."""
        return self.uav.required_clearance_m

    def between(self, start: Point, goal: Point) -> PlanningProblem:
        """The same problem between other endpoints (a local detour, a replan)."""
        return replace(self, start=start, goal=goal)

    def with_config(self, config: PlannerConfig) -> PlanningProblem:
        """The same problem with other tuning (a fallback pass)."""
        return replace(self, config=config)
