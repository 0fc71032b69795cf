"""The baselines beside ``astar_apf``: plain grid A*, A* with shortcuts, and pure APF."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from planner.core.types import PlanStatus
from planner.problem.problem import PlanningProblem
from planner.problem.route import RawPlan, grid_route, without_collinear
from planner.static.apf import Descent, apf_descend
from planner.static.smoothing import ShortcutRules, SmoothingResult, shortcut
from planner.static.taut.tautening import tauten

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
    (:mod:`planner.static.taut.tautening`), each segment keeping what its shortcut had to keep.
    """
    config = problem.config
    cut = shortcuts(problem, raw.points, margin_keep=margin_keep)
    points = cut.points
    if config.tautening:
        points = tauten(
            problem.city.world.edges, points, cut.floors_m, config.taut, deadline=problem.deadline
        ).points
    return replace(raw, points=without_collinear(points))


def plan_astar(problem: PlanningProblem) -> RawPlan:
    """Plain 8-connected A* through cell centres (straight runs merged), no smoothing."""
    points, expanded = grid_route(problem, 0.0)
    return RawPlan(without_collinear(points), PlanStatus.REACHED, expanded)


def plan_astar_smooth(problem: PlanningProblem) -> RawPlan:
    """Plain A* (no potential, no detours) with the same clearance-keeping shortcuts."""
    return smoothed(problem, plan_astar(problem))


def plan_apf(problem: PlanningProblem) -> RawPlan:
    """Pure potential-field descent from start to goal; it may stop in a local minimum."""
    descent = Descent(problem.config.apf, problem.required_clearance_m, deadline=problem.deadline)
    run = apf_descend(problem.city, problem.start, problem.goal, descent)
    return RawPlan(run.points, run.status, run.iterations)
