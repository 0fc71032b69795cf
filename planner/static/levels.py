"""The choice of a plan's level: a handful of levels planned, the least costly in time kept.

A plan at a level flies its horizontal path on the obstacles that reach the level
(:mod:`planner.problem.levels`) and climbs and descends at its ends
(:mod:`planner.static.profile`). Which level: the preferred cruise first; then the levels where
the obstacles near the plans made so far change (just over a roof, just under a zone's floor;
soft zones of some weight too, just under or over them) and the band's bottom, cheapest climb
first. A level is left out when its climb and descent with the straight line between the ends
already cost more than the best plan so far, when its obstacles are those of a level already
planned with more besides and no cheaper climb, or when at most ``LevelConfig.max_levels``
levels have been planned; a level of the same obstacles as one planned reuses that level's path.
The cost of a plan is its horizontal flight time (its weighted length, soft zones priced, over
the speed) plus its climbing time weighed by ``climb_weight`` plus its descending time. A level
whose plan fails (its vertical leg passes too close, or no path) is passed over; where every
level fails, the preferred level's error is raised. Where some level meets what a lower one
does not, a plan that changes level within the flight may cost less
(:mod:`planner.static.level_changes`): the cheaper is kept.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from planner.core.config import PlannerConfig
from planner.core.deadline import Deadline
from planner.core.errors import PlanningCancelledError, PlanningError, PlanningTimeoutError
from planner.core.types import PlanResult, PlanStatus
from planner.core.vehicle import AltitudeConfig, UAVConfig
from planner.geometry.metrics import path_lengths
from planner.geometry.profile3d import measured_in_3d
from planner.problem.levels import Endpoint3, leg_check, leg_neighbours, level_map, read_endpoint
from planner.problem.maps import PlanningMap
from planner.problem.problem import PlanningProblem
from planner.problem.route import RawPlan
from planner.problem.subsets import subset_key
from planner.static.level_changes import ChangeRequest, changing_plan
from planner.static.near_levels import levels_near
from planner.static.profile import LevelEnds, at_level, vertical_cost

__all__ = ["LevelPlanner", "LevelRequest", "plan_at_levels"]


@dataclass(frozen=True)
class LevelPlanner:
    """How a level is planned: its polyline (``route``), and the kept plan's metrics (``measured``).

    Only the plan kept is measured: the choice needs a polyline's weighted length alone.
    """

    route: Callable[[PlanningProblem], RawPlan]
    measured: Callable[[PlanningProblem, RawPlan], PlanResult]


@dataclass(frozen=True)
class LevelRequest:
    """One plan at a level: the map, the endpoints (``(x, y)`` or ``(x, y, z)``), the rest.

    ``holding`` (a mask over the map's obstacles, default all) keeps only the zones that hold
    for the flight (:mod:`planner.problem.zones`).
    """

    city: PlanningMap
    start: Sequence[float]
    goal: Sequence[float]
    uav: UAVConfig
    config: PlannerConfig
    deadline: Deadline
    holding: np.ndarray | None = None


@dataclass
class _Planned:
    """A set of obstacles planned: its mask, cheapest climb, problem and polyline (None: failed).

    ``weighted_m`` is the polyline's weighted length; ``near`` the levels near it, once asked.
    """

    mask: np.ndarray
    vertical_s: float
    problem: PlanningProblem | None = None
    raw: RawPlan | None = None
    weighted_m: float = math.inf
    near: set[float] | None = None


@dataclass(frozen=True)
class _Kept:
    """A plan kept so far: its cost, its set of obstacles planned and its level."""

    cost: float
    planned: _Planned
    cruise_m: float


@dataclass
class _Search:
    """What the choice has seen: plans by set of obstacles, the best plan, the first error."""

    request: LevelRequest
    planner: LevelPlanner
    ends: tuple[Endpoint3, Endpoint3]
    altitude: AltitudeConfig
    plans: dict[bytes, _Planned] = field(default_factory=dict)
    best: _Kept | None = None
    fallback: _Kept | None = None
    first_error: PlanningError | None = None
    straight_near: set[float] | None = None
    leg_near: tuple[np.ndarray, ...] | None = None
    tried: dict[float, np.ndarray] = field(default_factory=dict)

    @property
    def level_ends(self) -> LevelEnds:
        """The heights of the ends, with the envelope."""
        return LevelEnds(self.ends[0].z_m, self.ends[1].z_m, self.altitude)

    def weighed_vertical_s(self, cruise_m: float) -> float:
        """The vertical legs' cost at a level, climbing weighed."""
        climb_weight = self.request.config.levels.climb_weight
        return vertical_cost(self.level_ends, cruise_m, climb_weight).weighed_s

    @property
    def straight_s(self) -> float:
        """The least horizontal flight time: the straight line between the ends."""
        start, goal = self.ends
        return math.hypot(goal.x - start.x, goal.y - start.y) / self.request.uav.speed_mps

    def dominated(self, mask: np.ndarray, vertical_s: float) -> bool:
        """Whether a level planned had some of these obstacles only, at no dearer climb."""
        return any(
            planned.raw is not None
            and planned.raw.status is PlanStatus.REACHED
            and planned.vertical_s <= vertical_s
            and not np.any(planned.mask & ~mask)
            for planned in self.plans.values()
        )

    def levels_near(self, planned: _Planned | None) -> set[float]:
        """The levels near a plan's path (the straight line's if none), found once per path."""
        if planned is None or planned.raw is None:
            if self.straight_near is None:
                straight = np.array([end.xy for end in self.ends])
                self.straight_near = self._levels_near(straight)
            return self.straight_near
        if planned.near is None:
            planned.near = self._levels_near(planned.raw.points)
        return planned.near

    def _levels_near(self, path: np.ndarray) -> set[float]:
        request = self.request
        return levels_near(
            request.city.world, path, self.altitude, request.config.levels.near_m, request.holding
        )

    def check_legs(self, cruise_m: float) -> None:
        """Raise unless both vertical legs to ``cruise_m`` keep the clearance."""
        request, required = self.request, self.request.uav.required_clearance_m
        if self.leg_near is None:
            self.leg_near = tuple(
                leg_neighbours(request.city.world, end, required) for end in self.ends
            )
        for end, near in zip(self.ends, self.leg_near, strict=True):
            leg_check(
                request.city.world,
                end,
                cruise_m,
                self.altitude.vertical_clearance_m,
                required,
                holding=request.holding,
                near=near,
            )


def plan_at_levels(request: LevelRequest, planner: LevelPlanner) -> PlanResult:
    """The least costly plan over a handful of levels (module docstring), with its height profile.

    ``planner`` plans one checked problem (a level's map and the endpoints) and measures it.
    """
    altitude = request.uav.altitude or AltitudeConfig()
    ends = (
        read_endpoint(request.start, "start", altitude),
        read_endpoint(request.goal, "goal", altitude),
    )
    search = _Search(request, planner, ends, altitude)
    preferred = altitude.preferred_cruise_m
    queue: list[tuple[float, float]] = [(-math.inf, preferred)]  # the preferred level first
    seen = {preferred}
    while queue and len(search.plans) < request.config.levels.max_levels:
        request.deadline.check("levels")
        _, cruise = heapq.heappop(queue)
        planned = _try_level(search, cruise)  # None: left out or failed, the straight line's
        for level in search.levels_near(planned) - seen:
            seen.add(level)
            heapq.heappush(queue, (search.weighed_vertical_s(level), level))
    return in_3d(_chosen(search), request)


def in_3d(result: PlanResult, request: LevelRequest) -> PlanResult:
    """The plan with its clearance figures in 3D, to the map's extruded obstacles that hold."""
    danger_m = request.config.apf.danger_distance_m
    return measured_in_3d(result, request.city.world, danger_m, request.holding)


def _chosen(search: _Search) -> PlanResult:
    """The best plan (else the first that stopped short), measured and flown at its level.

    A plan that changes level is kept instead where it costs less than the best.
    """
    kept = search.best or search.fallback
    change = ChangeRequest(
        search.request, search.planner, search.ends, search.level_ends, search.tried
    )
    changing = changing_plan(change, search.best.cost if search.best else math.inf)
    if changing is not None:
        return changing
    if kept is None:
        assert search.first_error is not None  # the preferred level was tried and failed
        raise search.first_error
    problem, raw = kept.planned.problem, kept.planned.raw
    assert problem is not None and raw is not None  # only plans made are kept
    return at_level(search.planner.measured(problem, raw), search.level_ends, kept.cruise_m)


def _try_level(search: _Search, cruise: float) -> _Planned | None:
    """The horizontal plan at ``cruise`` (planned, or reused), noted; None if left out or failed."""
    request = search.request
    vertical_s = search.weighed_vertical_s(cruise)
    if search.best is not None and search.straight_s + vertical_s >= search.best.cost:
        return None
    clearance = search.altitude.vertical_clearance_m
    city, mask = level_map(request.city, cruise, clearance, request.deadline, request.holding)
    search.tried[cruise] = mask
    key = subset_key(mask)
    if key not in search.plans and search.dominated(mask, vertical_s):
        return None
    try:
        search.check_legs(cruise)
        planned = _horizontal(search, city, mask, key, vertical_s)
    except (PlanningTimeoutError, PlanningCancelledError):
        raise
    except PlanningError as error:
        search.first_error = search.first_error or error
        return None
    if planned.raw is None:
        return None
    kept = _Kept(planned.weighted_m / request.uav.speed_mps + vertical_s, planned, cruise)
    if planned.raw.status is not PlanStatus.REACHED:
        search.fallback = search.fallback or kept
    elif search.best is None or kept.cost < search.best.cost:
        search.best = kept
    return planned


def _horizontal(
    search: _Search, city: PlanningMap, mask: np.ndarray, key: bytes, vertical_s: float
) -> _Planned:
    """The level's horizontal plan: the one of its set of obstacles if planned, else planned."""
    planned = search.plans.get(key)
    if planned is not None:
        planned.vertical_s = min(planned.vertical_s, vertical_s)
        return planned
    request = search.request
    planned = search.plans[key] = _Planned(mask, vertical_s)  # a failure below leaves no raw
    start, goal = search.ends
    problem = PlanningProblem.checked(
        city, start.xy, goal.xy, request.uav, request.config, request.deadline
    )
    raw = search.planner.route(problem)
    planned.problem, planned.raw = problem, raw
    planned.weighted_m = path_lengths(city.world, raw.points).weighted_m
    return planned
