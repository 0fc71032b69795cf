"""The grid route between a problem's endpoints, and the raw polyline type every planner returns."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.astar import astar_search
from planner.endpoints import join_cell
from planner.problem import PlanningProblem
from planner.types import LengthRule, PlanStatus

__all__ = ["RawPlan", "grid_route", "without_collinear"]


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
    steps = np.diff(points, axis=0)
    cross = steps[:-1, 0] * steps[1:, 1] - steps[:-1, 1] * steps[1:, 0]
    dot = (steps[:-1] * steps[1:]).sum(axis=1)
    turning = (np.abs(cross) > 1e-9) | (dot <= 0)
    keep = np.concatenate([[True], turning, [True]])
    return points[keep]


def grid_route(problem: PlanningProblem, potential_weight: float) -> tuple[np.ndarray, int]:
    """A* between the cells start and goal join; the polyline runs from start to goal exactly.

    Each endpoint joins the grid at its own cell, or where that is not free by a straight leg
    that keeps the required clearance (:func:`planner.endpoints.join_cell`).

    The search runs over cell centres that keep the required clearance and the steps between
    them that keep it (:meth:`planner.PlanningMap.move_grid`); every cell centre is a point
    (the detours mark entry and exit nodes on them). A
    ``potential_weight`` of 0 is plain A* on the octile length; above 0 each step is weighted by
    ``1 + weight * potential`` of its two cells.
    """
    city, config = problem.city, problem.config
    required = problem.required_clearance_m
    cost = None
    if potential_weight > 0:
        cost = (config.apf.danger_distance_m, max(required, 0.1), potential_weight)
    free, radius = city.node_mask(required), config.join_radius_cells
    path = astar_search(
        city.move_grid(required, cost),
        join_cell(city, problem.start, "start", free, required, radius),
        join_cell(city, problem.goal, "goal", free, required, radius),
        deadline=problem.deadline,
    )
    centres = city.grid.centers_of(path.cells)
    points = np.vstack([problem.start, centres, problem.goal])
    return points, path.expanded_nodes
