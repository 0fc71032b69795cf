"""The planning problem: one object that carries map, endpoints, vehicle, tuning and deadline."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

from planner.core.config import PlannerConfig
from planner.core.deadline import Deadline
from planner.core.vehicle import UAVConfig
from planner.moving.bands import tracks_met
from planner.moving.movers import MoverPack
from planner.moving.tracks import Track
from planner.problem.endpoints import check_endpoint
from planner.problem.maps import PlanningMap
from planner.problem.zone_windows import TimedZone

__all__ = ["PlanningProblem", "Point"]

Point = tuple[float, float]


@dataclass(frozen=True)
class PlanningProblem:
    """What one plan needs, passed down every stage instead of long argument lists.

    ``city`` is the built map (a :class:`planner.PlanningMap` is called ``city`` everywhere);
    ``start`` and ``goal`` are checked world points (metres): :meth:`checked` checks them;
    ``deadline`` bounds the whole call. ``moving_obstacles`` are the tracks a time-aware plan
    keeps its separation from (the plan departs at t = 0 on their clock); ``timed_zones`` the
    zones with periods a time-aware plan keeps out of only in their windows (same clock).
    """

    city: PlanningMap
    start: Point
    goal: Point
    uav: UAVConfig = UAVConfig()
    config: PlannerConfig = PlannerConfig()
    deadline: Deadline = field(default_factory=Deadline.never)
    moving_obstacles: tuple[Track, ...] = ()
    timed_zones: tuple[TimedZone, ...] = ()

    @classmethod
    def checked(
        cls,
        city: PlanningMap,
        start: Sequence[float],
        goal: Sequence[float],
        uav: UAVConfig | None = None,
        config: PlannerConfig | None = None,
        deadline: Deadline | None = None,
        moving_obstacles: Sequence[Track] = (),
    ) -> PlanningProblem:
        """The problem once start and goal are checked (start first), else their typed error.

        Each endpoint must be two finite numbers inside the map bounds that keep the UAV's
        required clearance from every obstacle, exactly
        (:func:`planner.problem.endpoints.check_endpoint`). ``uav`` and ``config`` default to
        their defaults, ``deadline`` to never.

        >>> from planner.problem.map_build import build_map
        >>> city = build_map([[(4, 0), (6, 0), (6, 10), (4, 10)]], bounds=(0, 0, 10, 10))
        >>> PlanningProblem.checked(city, (1, 5), [9, 5]).goal
        (9.0, 5.0)
        >>> PlanningProblem.checked(city, (5, 5), (12, 5))
        Traceback (most recent call last):
        ...
        planner.core.errors.PointInObstacleError: start (5, 5) is inside obstacle '0'
        """
        uav = uav or UAVConfig()
        required = uav.required_clearance_m
        return cls(
            city,
            check_endpoint(city, start, "start", required),
            check_endpoint(city, goal, "goal", required),
            uav,
            config or PlannerConfig(),
            Deadline.never() if deadline is None else deadline,
            tuple(moving_obstacles),
        )

    @property
    def required_clearance_m(self) -> float:
        """Smallest allowed distance from the UAV's centre to a static obstacle."""
        return self.uav.required_clearance_m

    def packed_movers(self) -> MoverPack:
        """The moving obstacles it can meet, packed for the kernels, with their separations.

        At a level only the tracks whose band reaches the flight's heights
        (:func:`planner.moving.bands.tracks_met`); the time-aware plans and their separation
        checks read the movers from this pack. Packing copies every sample: a plan packs once
        and passes the pack down.
        """
        met = tracks_met(self.moving_obstacles, self.uav.altitude)
        return MoverPack.of(met, self.required_clearance_m)

    def between(self, start: Point, goal: Point) -> PlanningProblem:
        """The same problem between other endpoints (a local detour, a replan)."""
        return replace(self, start=start, goal=goal)

    @property
    def time_aware(self) -> bool:
        """Whether the time-aware planner plans it: it has moving obstacles or timed zones."""
        return bool(self.moving_obstacles or self.timed_zones)

    def with_config(self, config: PlannerConfig) -> PlanningProblem:
        """The same problem with other tuning (a fallback pass)."""
        return replace(self, config=config)
