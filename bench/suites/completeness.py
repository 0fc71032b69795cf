"""Completeness against exact free space: of the pairs joined at a clearance, which each solves.

For seeded pairs of points that keep the required clearance (drawn uniformly in the map bounds,
not on the grid), shapely decides whether start and goal are joined in the free space at a
clearance ``c``: the bounds minus the buildings grown by ``c``, cut into its connected parts;
a pair is joined when one part covers both points. That is decided at ``c`` = the required
clearance (1.1 m) and at the required clearance plus one grid cell (2.1 m on the 1 m grid),
where a planner on that grid has no excuse. Then each planner plans the pair; it solves it when
it reaches the goal with a path that keeps the required clearance (exact: the planner's metric
and shapely's distance both).

The free space and the bottleneck clearance of a pair are :mod:`bench.references.free_space`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from bench.common.datasets import HAMBURG_DATASETS, load_footprints
from bench.references.free_space import Bottlenecks, FreeSpace, free_space
from bench.suites.endpoint_rule import EndpointRow, endpoint_row
from planner import (
    Algorithm,
    PlanningError,
    PlanningMap,
    UAVConfig,
    build_map,
    plan,
    warm_up,
)

__all__ = [
    "ALGORITHMS",
    "BELOW",
    "GRID_ALGORITHMS",
    "CompletenessResults",
    "CompletenessRow",
    "EndpointRow",
    "Miss",
    "PairCase",
    "endpoint_row",
    "run",
    "sample_points",
    "solve_pairs",
    "summarise",
]

ALGORITHMS = (Algorithm.ASTAR_APF, Algorithm.ASTAR_SMOOTH, Algorithm.ASTAR, Algorithm.APF)
GRID_ALGORITHMS = tuple(a.value for a in ALGORITHMS if a is not Algorithm.APF)
BELOW = "below_required_clearance"  # a reached path that does not keep the required clearance
Point = tuple[float, float]
Log = Callable[[str], None]


def sample_points(city: PlanningMap, count: int, seed: int, required_m: float) -> list[Point]:
    """Seeded points uniform in the bounds that keep the required clearance (exact distance)."""
    rng = np.random.default_rng(seed)
    bounds = city.world.bounds
    low, high = (bounds.min_x, bounds.min_y), (bounds.max_x, bounds.max_y)
    found: list[Point] = []
    for _ in range(100):  # bounded: each round draws 4x what is still missing
        if len(found) >= count:
            break
        draws = rng.uniform(low, high, size=(4 * (count - len(found)), 2))
        keep = draws[city.world.distances(draws) >= required_m]
        found += [(float(x), float(y)) for x, y in keep]
    return found[:count]


@dataclass(frozen=True)
class PairCase:
    """One pair: whether it is joined at each clearance, and each planner's outcome."""

    dataset: str
    pair: int
    start: Point
    goal: Point
    joined_required: bool
    joined_cell: bool
    outcomes: dict[str, str]  # algorithm -> "solved" or the status / error code

    def solved(self, algorithm: str) -> bool:
        """Whether that planner reached the goal with the required clearance kept."""
        return self.outcomes.get(algorithm) == "solved"


def _outcome(
    city: PlanningMap, start: Point, goal: Point, algorithm: Algorithm, uav: UAVConfig
) -> str:
    try:
        result = plan(city, start, goal, algorithm=algorithm, uav=uav)
    except PlanningError as error:
        return error.code
    if not result.reached:
        return result.status.value
    checked = min(result.metrics.min_clearance_m, city.world.polyline_clearance(result.waypoints))
    if checked < uav.required_clearance_m - 1e-9:
        return BELOW
    return "solved"


def solve_pairs(
    city: PlanningMap,
    pairs: Sequence[tuple[Point, Point]],
    spaces: tuple[FreeSpace, FreeSpace],
    *,
    dataset: str,
    uav: UAVConfig,
    algorithms: Sequence[Algorithm] = ALGORITHMS,
) -> list[PairCase]:
    """Decide each pair exactly at both clearances, then plan it with every planner."""
    cases = []
    for index, (start, goal) in enumerate(pairs):
        outcomes = {a.value: _outcome(city, start, goal, a, uav) for a in algorithms}
        cases.append(
            PairCase(
                dataset,
                index,
                start,
                goal,
                spaces[0].joined(start, goal),
                spaces[1].joined(start, goal),
                outcomes,
            )
        )
    return cases


@dataclass(frozen=True)
class Miss:
    """A pair joined at the required clearance plus one cell that a planner did not solve."""

    dataset: str
    algorithm: str
    start: Point
    goal: Point
    outcome: str
    endpoint_clearance_m: float = math.nan  # the smaller exact clearance of start and goal
    bottleneck_m: float = math.nan  # the largest clearance (0.05 m steps) that still joins them


@dataclass(frozen=True)
class CompletenessRow:
    """One planner on one map: the joined pairs at each clearance and how many it solved."""

    dataset: str
    algorithm: str
    pairs: int
    joined_required: int
    solved_required: int
    joined_cell: int
    solved_cell: int
    solved_not_joined: int
    failures: dict[str, int]  # outcome -> count, over the pairs joined at the required clearance

    @property
    def share_required(self) -> float:
        """Share of the pairs joined at the required clearance that it solved."""
        return self.solved_required / self.joined_required if self.joined_required else math.nan

    @property
    def share_cell(self) -> float:
        """Share of the pairs joined at the required clearance plus one cell that it solved."""
        return self.solved_cell / self.joined_cell if self.joined_cell else math.nan


def summarise(cases: Sequence[PairCase]) -> tuple[list[CompletenessRow], list[Miss]]:
    """One row per (map, planner), and every pair joined at required + one cell left unsolved."""
    rows, misses = [], []
    for dataset in dict.fromkeys(c.dataset for c in cases):
        mine = [c for c in cases if c.dataset == dataset]
        for algorithm in dict.fromkeys(a for c in mine for a in c.outcomes):
            at_required = [c for c in mine if c.joined_required]
            at_cell = [c for c in mine if c.joined_cell]
            failures: dict[str, int] = {}
            for c in at_required:
                if not c.solved(algorithm):
                    failures[c.outcomes[algorithm]] = failures.get(c.outcomes[algorithm], 0) + 1
            rows.append(
                CompletenessRow(
                    dataset=dataset,
                    algorithm=algorithm,
                    pairs=len(mine),
                    joined_required=len(at_required),
                    solved_required=sum(c.solved(algorithm) for c in at_required),
                    joined_cell=len(at_cell),
                    solved_cell=sum(c.solved(algorithm) for c in at_cell),
                    solved_not_joined=sum(
                        c.solved(algorithm) for c in mine if not c.joined_required
                    ),
                    failures=failures,
                )
            )
            misses += [
                Miss(dataset, algorithm, c.start, c.goal, c.outcomes[algorithm])
                for c in at_cell
                if not c.solved(algorithm) and algorithm != Algorithm.APF.value
            ]
    return rows, misses


@dataclass(frozen=True)
class CompletenessResults:
    """The rows, the misses, the endpoint counts, and how the run was made."""

    rows: list[CompletenessRow]
    misses: list[Miss]
    pairs_per_map: int
    required_clearance_m: float
    cell_m: float
    datasets: list[str]
    endpoints: list[EndpointRow]


def run(
    root: Path,
    *,
    quick: bool = False,
    seed: int = 11,
    pairs: int = 100,
    datasets: Sequence[str] = tuple(HAMBURG_DATASETS),
    log: Log = lambda message: None,
) -> CompletenessResults:
    """The suite on every map; ``quick`` takes 4 pairs on the 1 km2 map only."""
    if quick:
        pairs, datasets = 4, ("hamburg_1km2",)
    uav = UAVConfig()
    required, cell_m = uav.required_clearance_m, 1.0
    warm_up()
    cases: list[PairCase] = []
    endpoints: list[EndpointRow] = []
    found: dict[tuple[str, Point, Point], tuple[float, float]] = {}
    for dataset in datasets:
        footprints = load_footprints(root, dataset)
        city = build_map(footprints.obstacles, bounds=footprints.bounds, resolution=cell_m)
        spaces = (free_space(footprints, required), free_space(footprints, required + cell_m))
        points = sample_points(city, 2 * pairs, seed, required)
        chosen = list(zip(points[::2], points[1::2], strict=True))
        endpoints.append(endpoint_row(dataset, city, points, required))
        mine = solve_pairs(city, chosen, spaces, dataset=dataset, uav=uav)
        cases += mine
        log(f"completeness {dataset}: {len(chosen)} pairs decided and planned")
        missed = [
            c for c in mine if c.joined_cell and not all(c.solved(a) for a in GRID_ALGORITHMS)
        ]
        if missed:
            finder = Bottlenecks(footprints, required + cell_m, required + 3 * cell_m)
            for case in missed:
                found[(dataset, case.start, case.goal)] = (
                    float(city.world.distances(np.array([case.start, case.goal])).min()),
                    finder.of(case.start, case.goal),
                )
            log(f"completeness {dataset}: {len(missed)} misses diagnosed")
    rows, misses = summarise(cases)
    misses = [
        replace(m, endpoint_clearance_m=found[key][0], bottleneck_m=found[key][1])
        if (key := (m.dataset, m.start, m.goal)) in found
        else m
        for m in misses
    ]
    return CompletenessResults(rows, misses, pairs, required, cell_m, list(datasets), endpoints)
