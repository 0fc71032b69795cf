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
level fails, the preferred level's error is raised.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import shapely

from planner.core.config import AltitudeConfig, PlannerConfig, UAVConfig
from planner.core.deadline import Deadline
from planner.core.errors import PlanningCancelledError, PlanningError, PlanningTimeoutError
from planner.core.types import Obstacle, PlanResult
from planner.geometry.world import World
from planner.problem.levels import Endpoint3, leg_check, level_map, read_endpoint
from planner.problem.maps import PlanningMap
from planner.problem.problem import PlanningProblem
from planner.problem.subsets import subset_key
from planner.static.profile import LevelEnds, at_level, vertical_cost

__all__ = ["LevelRequest", "plan_at_levels"]

PlanOne = Callable[[PlanningProblem], PlanResult]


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
    """A set of obstacles planned: its mask, its horizontal plan (None: failed), cheapest climb."""

    mask: np.ndarray
    result: PlanResult | None
    vertical_s: float


@dataclass
class _Search:
    """What the choice has seen: plans by set of obstacles, the best plan, the first error."""

    request: LevelRequest
    plan_one: PlanOne
    ends: tuple[Endpoint3, Endpoint3]
    altitude: AltitudeConfig
    plans: dict[bytes, _Planned] = field(default_factory=dict)
    best: tuple[float, PlanResult] | None = None
    fallback: PlanResult | None = None
    first_error: PlanningError | None = None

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
            planned.result is not None
            and planned.result.reached
            and planned.vertical_s <= vertical_s
            and not np.any(planned.mask & ~mask)
            for planned in self.plans.values()
        )


def plan_at_levels(request: LevelRequest, plan_one: PlanOne) -> PlanResult:
    """The least costly plan over a handful of levels (module docstring), with its height profile.

    ``plan_one`` plans and measures one checked problem (a level's map and the endpoints).
    """
    altitude = request.uav.altitude or AltitudeConfig()
    ends = (
        read_endpoint(request.start, "start", altitude),
        read_endpoint(request.goal, "goal", altitude),
    )
    search = _Search(request, plan_one, ends, altitude)
    preferred = altitude.preferred_cruise_m
    queue: list[tuple[float, float]] = [(-math.inf, preferred)]  # the preferred level first
    seen = {preferred}
    while queue and len(search.plans) < request.config.levels.max_levels:
        request.deadline.check("levels")
        _, cruise = heapq.heappop(queue)
        horizontal = _try_level(search, cruise)
        if horizontal is not None:
            path = horizontal.path.points
        else:  # left out or failed: the levels that change near the straight line
            path = np.array([end.xy for end in search.ends])
        for level in _levels_near(search, path, cruise) - seen:
            seen.add(level)
            heapq.heappush(queue, (search.weighed_vertical_s(level), level))
    return _chosen(search)


def _chosen(search: _Search) -> PlanResult:
    if search.best is not None:
        return search.best[1]
    if search.fallback is not None:
        return search.fallback
    assert search.first_error is not None  # the preferred level was tried and failed
    raise search.first_error


def _try_level(search: _Search, cruise: float) -> PlanResult | None:
    """The horizontal plan at ``cruise`` (planned, or reused), noted; None if left out or failed."""
    request, clearance = search.request, search.altitude.vertical_clearance_m
    vertical_s = search.weighed_vertical_s(cruise)
    if search.best is not None and search.straight_s + vertical_s >= search.best[0]:
        return None
    city, mask = level_map(request.city, cruise, clearance, request.deadline, request.holding)
    key = subset_key(mask)
    if key not in search.plans and search.dominated(mask, vertical_s):
        return None
    try:
        for end in search.ends:
            leg_check(
                request.city.world,
                end,
                cruise,
                clearance,
                request.uav.required_clearance_m,
                holding=request.holding,
            )
        horizontal = _horizontal(search, city, mask, key, vertical_s)
    except (PlanningTimeoutError, PlanningCancelledError):
        raise
    except PlanningError as error:
        search.first_error = search.first_error or error
        return None
    if horizontal is None:
        return None
    flown = at_level(horizontal, search.level_ends, cruise)
    cost = horizontal.metrics.weighted_length_m / search.request.uav.speed_mps + vertical_s
    if not flown.reached:
        search.fallback = search.fallback or flown
    elif search.best is None or cost < search.best[0]:
        search.best = (cost, flown)
    return horizontal


def _horizontal(
    search: _Search, city: PlanningMap, mask: np.ndarray, key: bytes, vertical_s: float
) -> PlanResult | None:
    """The level's horizontal plan: the one of its set of obstacles if planned, else planned."""
    planned = search.plans.get(key)
    if planned is not None:
        planned.vertical_s = min(planned.vertical_s, vertical_s)
        return planned.result
    request = search.request
    search.plans[key] = _Planned(mask, None, vertical_s)  # a failure below stays None
    start, goal = search.ends
    problem = PlanningProblem.checked(
        city, start.xy, goal.xy, request.uav, request.config, request.deadline
    )
    result = search.plan_one(problem)
    search.plans[key].result = result
    return result


def _levels_near(search: _Search, path: np.ndarray, cruise: float) -> set[float]:
    """The levels where the obstacles near a path (N x 2) change, within the band."""
    world, altitude = search.request.city.world, search.altitude
    near = _near(world, path, search.request.config.levels.near_m)
    if search.request.holding is not None:  # the zones that do not hold change no level
        near = near[search.request.holding[near]]
    clearance = altitude.vertical_clearance_m
    soft = _soft_near(world, path, search.request.config.levels.near_m, search.request.holding)
    tops = np.concatenate([world.tops_m[near], [zone.top_m for zone in soft]])
    bases = np.concatenate([world.bases_m[near], [zone.base_m for zone in soft]])
    over = tops + clearance
    under = np.array([_just_under(float(base), clearance) for base in bases])
    found = np.concatenate([over, under, [altitude.min_m]])
    inside = np.isfinite(found) & (found >= altitude.min_m) & (found <= altitude.max_m)
    return {float(level) for level in found[inside] if level != cruise}


def _near(world: World, points: np.ndarray, near_m: float) -> np.ndarray:
    """The obstacles within ``near_m`` of a path (indices into the world's)."""
    if not world.obstacles or len(points) == 0:
        return np.zeros(0, dtype=int)
    line = shapely.LineString(points) if len(points) > 1 else shapely.Point(points[0])
    return np.asarray(world.tree.query(line, predicate="dwithin", distance=near_m), dtype=int)


def _soft_near(
    world: World, points: np.ndarray, near_m: float, holding: np.ndarray | None
) -> list[Obstacle]:
    """The soft zones of some weight within ``near_m`` of a path that hold for the flight.

    Their floors and ceilings are levels too: just under or over one, a flight pays nothing.
    """
    if not world.soft_zones or len(points) == 0:
        return []
    line = shapely.LineString(points) if len(points) > 1 else shapely.Point(points[0])
    first = len(world.obstacles)  # a mask over the members: the obstacles, then the soft zones
    return [
        zone
        for k, zone in enumerate(world.soft_zones)
        if zone.weight > 0
        and (holding is None or holding[first + k])
        and shapely.distance(line, zone.geometry) <= near_m
    ]


def _just_under(base_m: float, clearance_m: float) -> float:
    """The highest level that flies under an underside: ``level + clearance <= base``."""
    level = base_m - clearance_m
    while level + clearance_m > base_m:
        level = float(np.nextafter(level, -math.inf))
    return level
