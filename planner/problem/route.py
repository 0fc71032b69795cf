"""The grid route between a problem's endpoints, and the raw polyline type every planner returns."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np

from planner.core.config import GridSearch, PlannerConfig
from planner.core.errors import GoalUnreachableError, PointNotJoinedError
from planner.core.jit import KERNEL
from planner.core.types import LengthRule, PlanStatus
from planner.geometry.fields import PotentialCost
from planner.problem.endpoints import join_cell
from planner.problem.problem import PlanningProblem
from planner.search.astar import GridPath, SearchGrid, astar_search
from planner.search.corridor import BlockGrid, corridor_search

__all__ = ["RawPlan", "grid_route", "potential_cost", "without_collinear"]


@dataclass(frozen=True)
class RawPlan:
    """A planner's polyline before metrics, how it ended, the work it took, the rule's action."""

    points: np.ndarray
    status: PlanStatus
    expanded_nodes: int = 0
    detours_tried: int = 0
    detours_kept: int = 0
    length_rule: LengthRule = LengthRule.OFF


def without_collinear(points: np.ndarray) -> np.ndarray:
    """Drop interior points where the path goes straight on (the grid's repeated steps).

    >>> without_collinear(np.array([[0, 0], [1, 0], [2, 0], [2, 1]])).tolist()
    [[0, 0], [2, 0], [2, 1]]
    """
    if len(points) < 3:
        return points
    return points[_turning(points)]


@numba.njit(**KERNEL)
def _turning(points):
    """Per point, whether it is kept: the ends, and where the path turns or goes back."""
    n = points.shape[0]
    keep = np.ones(n, dtype=np.bool_)
    for i in range(1, n - 1):
        ax, ay = points[i, 0] - points[i - 1, 0], points[i, 1] - points[i - 1, 1]
        bx, by = points[i + 1, 0] - points[i, 0], points[i + 1, 1] - points[i, 1]
        cross = ax * by - ay * bx
        keep[i] = abs(cross) > 1e-9 or ax * bx + ay * by <= 0
    return keep


def potential_cost(
    config: PlannerConfig, required_m: float, scale: float = 1.0
) -> PotentialCost | None:
    """The search's potential cost: ``scale`` times the configured weights, or None without one.

    ``config.potential_weight`` weighs the APF repulsion and ``config.danger_band_weight``
    every cell within the danger distance (:class:`planner.geometry.fields.PotentialCost`).

    >>> potential_cost(PlannerConfig(potential_weight=40, danger_band_weight=0.1), 1.1, 0.25)
    PotentialCost(danger_m=6.0, floor_m=1.1, weight=10.0, band_weight=0.025)
    >>> potential_cost(PlannerConfig(), 1.1, 0.0) is None
    True
    """
    weight, band = config.potential_weight * scale, config.danger_band_weight * scale
    if weight <= 0 and band <= 0:
        return None
    return PotentialCost(config.apf.danger_distance_m, max(required_m, 0.1), weight, band)


def grid_route(problem: PlanningProblem, scale: float) -> tuple[np.ndarray, int]:
    """A* between the cells start and goal join; the polyline runs from start to goal exactly.

    The search runs first over the cells whose whole square keeps the required clearance
    (:meth:`planner.PlanningMap.search_grid`: the margin of half a cell diagonal that it
    keeps is why it comes first), and where that grid has no path, or cannot join an endpoint,
    over the finer move grid (:meth:`planner.PlanningMap.move_grid`: cell centres and steps
    that provably keep the clearance), which joins every pair free space joins at the required
    clearance plus 0.82 of a cell. Each endpoint joins a grid by a straight leg checked
    exactly (:func:`planner.problem.endpoints.join_cell`). Every cell centre is a point (the detours
    mark entry and exit nodes on them). A ``scale`` of 0 is plain A* on the octile length;
    above 0 each step is weighted by the mean factor of its two cells, of ``scale`` times the
    configured potential (:func:`potential_cost`). On each grid the search is
    ``config.grid_search``: a corridor search (:mod:`planner.search.corridor`, the default) or
    A* over the whole grid. The expansions returned are those of the search that found the
    path (its block search included).
    """
    city, config = problem.city, problem.config
    required = problem.required_clearance_m
    cost = potential_cost(config, required, scale)
    try:
        path = _search(
            problem,
            city.free_mask(required),
            city.search_grid(required, cost),
            lambda block_cells: city.search_blocks(required, cost, block_cells),
        )
    except _NO_ROUTE:
        path = _search(
            problem,
            city.node_mask(required),
            city.move_grid(required, cost),
            lambda block_cells: city.move_blocks(required, cost, block_cells),
        )
    centres = city.grid.centers_of(path.cells)
    points = np.vstack([problem.start, centres, problem.goal])
    return points, path.expanded_nodes


_NO_ROUTE = (GoalUnreachableError, PointNotJoinedError)


def _search(
    problem: PlanningProblem,
    nodes: np.ndarray,
    grid: SearchGrid,
    blocks: Callable[[int], BlockGrid],
) -> GridPath:
    """Join both endpoints to ``nodes`` and search ``grid`` (``blocks``: its block grids)."""
    city, required, config = problem.city, problem.required_clearance_m, problem.config
    radius = config.join_radius_cells
    start = join_cell(city, problem.start, "start", nodes, required, radius)
    goal = join_cell(city, problem.goal, "goal", nodes, required, radius)
    if config.grid_search is GridSearch.FULL:
        return astar_search(grid, start, goal, deadline=problem.deadline)
    corridor = config.corridor
    return corridor_search(
        grid, blocks(corridor.block_cells), start, goal, corridor.band_blocks, problem.deadline
    ).path
