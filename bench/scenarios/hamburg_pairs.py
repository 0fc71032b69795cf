"""Seeded start-goal pairs on a built map, and every planner run on them, measured exactly.

Pairs are drawn from the free cells of the largest connected part of the free space (at the
UAV's required clearance), so that every pair is joined by some path: anywhere in it, or in the
open (clearance >= the 6 m danger distance). Each path that reaches the goal is measured: length,
minimum clearance (the planner's, and shapely's independently), mean clearance, share within the
danger distance, times.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from bench.common.timing import timed
from planner import Algorithm, PlannerConfig, PlanningError, PlanningMap, UAVConfig, plan

__all__ = [
    "ALGORITHMS",
    "BASELINE",
    "OPEN_SPACE_M",
    "PairOutcome",
    "largest_region",
    "plan_pairs",
    "sample_pairs",
]

Point = tuple[float, float]

ALGORITHMS = (Algorithm.ASTAR, Algorithm.APF, Algorithm.ASTAR_SMOOTH, Algorithm.ASTAR_APF)


BASELINE = Algorithm.ASTAR_SMOOTH.value


OPEN_SPACE_M = 6.0  # the paper's danger distance


@dataclass(frozen=True, eq=False)
class PairOutcome:
    """One planner on one pair: its status and exact figures, and the reference length."""

    sampling: str
    pair: int
    algorithm: str
    start: Point
    goal: Point
    status: str
    length_m: float = math.nan
    min_clearance_m: float = math.nan
    planning_ms: float = math.nan
    call_ms: float = math.nan
    mean_clearance_m: float = math.nan
    danger_share: float = math.nan
    shapely_clearance_m: float = math.nan
    expanded_nodes: int = 0
    endpoint_clearance_m: float = math.nan
    shortest_m: float = math.nan
    profile_shortest_m: float = math.nan
    waypoints: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)), repr=False)

    @property
    def reached(self) -> bool:
        """Whether the planner reached the goal."""
        return self.status == "reached"

    @property
    def gap(self) -> float:
        """Length over the shortest length at the same clearance, less one (NaN if none)."""
        if not (math.isfinite(self.shortest_m) and self.shortest_m > 0):
            return math.nan
        return self.length_m / self.shortest_m - 1.0

    @property
    def profile_gap(self) -> float:
        """Length over the shortest length at the same clearance profile, less one (NaN if none).

        The reference keeps from each piece of wall what this path kept from it, capped at the
        danger distance (:func:`bench.references.visibility.profile_obstacles`).
        """
        if not (math.isfinite(self.profile_shortest_m) and self.profile_shortest_m > 0):
            return math.nan
        return self.length_m / self.profile_shortest_m - 1.0


def largest_region(city: PlanningMap, required_m: float, connectivity: int) -> int:
    structure = ndimage.generate_binary_structure(2, 1 if connectivity == 4 else 2)
    labels, _ = ndimage.label(city.free_mask(required_m), structure=structure)
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    return int(sizes.max())


def sample_pairs(
    city: PlanningMap, count: int, seed: int, *, required_m: float, open_space: bool
) -> list[tuple[Point, Point]]:
    """Seeded start-goal pairs at cell centres of the largest connected free region.

    Connectivity is 4-neighbour: A* never cuts a corner, so two cells that touch only at a
    corner are not joined by a step; 4-connected regions are exactly those A* can cross.
    ``open_space`` keeps only cells whose clearance is at least the 6 m danger distance.
    """
    free = city.free_mask(required_m)
    labels, _ = ndimage.label(free)  # the default structure is 4-connectivity
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    pool = labels == int(sizes.argmax())
    if open_space:
        pool &= city.clearance_m >= OPEN_SPACE_M
    cells = np.argwhere(pool)
    rng = np.random.default_rng(seed)
    pairs = []
    for _ in range(count):
        picked = rng.choice(len(cells), size=2, replace=False)
        start, goal = city.grid.centers_of(cells[picked])
        pairs.append(((float(start[0]), float(start[1])), (float(goal[0]), float(goal[1]))))
    return pairs


def plan_pairs(
    city: PlanningMap,
    pairs: Sequence[tuple[Point, Point]],
    sampling: str,
    *,
    uav: UAVConfig | None = None,
    algorithms: Sequence[Algorithm] = ALGORITHMS,
    config: PlannerConfig | None = None,
) -> list[PairOutcome]:
    """Run every planner on every pair, interleaved pair by pair so that load hits them alike.

    ``config`` (else the defaults) is every planner's tuning.
    """
    outcomes = []
    for index, (start, goal) in enumerate(pairs):
        endpoints = float(city.world.distances(np.array([start, goal])).min())
        for algorithm in algorithms:
            try:
                result, call_ms = timed(
                    plan, city, start, goal, algorithm=algorithm, uav=uav, config=config
                )
            except PlanningError as error:
                outcomes.append(
                    PairOutcome(sampling, index, algorithm.value, start, goal, error.code)
                )
                continue
            metrics = result.metrics
            outcomes.append(
                PairOutcome(
                    sampling,
                    index,
                    algorithm.value,
                    start,
                    goal,
                    result.status.value,
                    length_m=metrics.length_m,
                    min_clearance_m=metrics.min_clearance_m,
                    planning_ms=metrics.planning_ms,
                    call_ms=call_ms,
                    mean_clearance_m=metrics.mean_clearance_m,
                    danger_share=metrics.danger_share,
                    shapely_clearance_m=city.world.polyline_clearance(result.waypoints),
                    expanded_nodes=metrics.expanded_nodes,
                    endpoint_clearance_m=endpoints,
                    waypoints=result.waypoints,
                )
            )
    return outcomes
