"""The baselines beside ``astar_apf``: plain grid A*, A* with shortcuts, and pure APF."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from planner.core.types import PlanStatus
from planner.problem.problem import PlanningProblem
from planner.problem.route import RawPlan, grid_route, without_collinear
from planner.static.apf import Descent, apf_descend
from planner.static.smoothing import ShortcutRules, SmoothingResult, shortcut
from planner.static.taut.weighed import tauten_weighed

__all__ = ["plan_apf", "plan_astar", "plan_astar_smooth", "shortcuts", "smoothed"]


def shortcuts(
    problem: PlanningProblem, points: np.ndarray, *, margin_keep: float = 0.0
) -> SmoothingResult:
    """The grid path ``points`` with the problem's clearance-keeping shortcuts, and the floors.

    ``margin_keep`` is the share of each stretch's exact margin kept (``astar_apf``'s
    ``config.margin_keep``; 0, the field's cautious value, for the baselines).
    """
    config = problem.config
    rules = ShortcutRules(
        problem.required_clearance_m,
        config.shortcut_keeps_at_most_m,
        keep=config.shortcut_keeps,
        slack_m=config.shortcut_slack_cells * problem.city.grid.resolution_m,
        margin_keep=margin_keep,
    )
    return shortcut(problem.city, without_collinear(points), rules, problem.deadline)


def smoothed(problem: PlanningProblem, raw: RawPlan, *, margin_keep: float = 0.0) -> RawPlan:
    """The plan with its clearance-keeping shortcuts taken (see :mod:`planner.static.smoothing`).

    With ``config.tautening`` the shortcuts' vertices then leave the cell centres
    (:mod:`planner.static.taut.tautening`), each segment keeping what its shortcut had to keep,
    and no stretch's weighted length raised where the map has soft zones
    (:mod:`planner.static.taut.weighed`).
    """
    config = problem.config
    cut = shortcuts(problem, raw.points, margin_keep=margin_keep)
    points = cut.points
    if config.tautening:
        city, deadline = problem.city, problem.deadline
        points = tauten_weighed(city, points, cut.floors_m, config.taut, deadline)
    return replace(raw, points=without_collinear(points))


def plan_astar(problem: PlanningProblem) -> RawPlan:
    """Plain 8-connected A* through cell centres (straight runs merged), no smoothing.

    An end's join centre that the path goes back through is left out where the straight leg
    past it keeps the clearance exactly: the start's centre may lie behind the start.
    """
    raw = _grid_plan(problem)
    return replace(raw, points=without_collinear(_without_end_reversals(problem, raw.points)))


def plan_astar_smooth(problem: PlanningProblem) -> RawPlan:
    """Plain A* (no potential, no detours) with the same clearance-keeping shortcuts."""
    return smoothed(problem, _grid_plan(problem))


def _grid_plan(problem: PlanningProblem) -> RawPlan:
    """The grid route through cell centres, joined to the exact endpoints."""
    points, expanded = grid_route(problem, 0.0)  # plain length
    return RawPlan(without_collinear(points), PlanStatus.REACHED, expanded)


def _without_end_reversals(problem: PlanningProblem, points: np.ndarray) -> np.ndarray:
    """``points`` without the second and last-but-one point where the path turns back there."""
    if _reverses_at(points, 1) and _leg_keeps(problem, points[0], points[2]):
        points = points[[0, *range(2, len(points))]]
    last = len(points) - 2
    if _reverses_at(points, last) and _leg_keeps(problem, points[last - 1], points[-1]):
        points = points[[*range(last), len(points) - 1]]
    return points


def _reverses_at(points: np.ndarray, index: int) -> bool:
    """Whether the path turns by more than 90 degrees at interior point ``index``."""
    if not 0 < index < len(points) - 1:
        return False
    before, after = points[index] - points[index - 1], points[index + 1] - points[index]
    return float(np.dot(before, after)) < 0.0


def _leg_keeps(problem: PlanningProblem, a: np.ndarray, b: np.ndarray) -> bool:
    """Whether the straight leg a-b keeps the required clearance (checked exactly)."""
    distance = problem.city.world.edges.polyline_distance(np.array([a, b]))
    return bool(distance >= problem.required_clearance_m)


def plan_apf(problem: PlanningProblem) -> RawPlan:
    """Pure potential-field descent from start to goal; it may stop in a local minimum."""
    descent = Descent(problem.config.apf, problem.required_clearance_m, deadline=problem.deadline)
    run = apf_descend(problem.city, problem.start, problem.goal, descent)
    return RawPlan(run.points, run.status, run.iterations)
