"""APF local detours: where a path comes within the danger distance, try a potential-field detour.

Entry and exit nodes bound each run of segments closer than the danger distance; an APF descent
from entry to exit replaces the run when it is valid (keeps the required clearance), clearer
(by ``detour_min_gain_m``) and at most ``detour_max_stretch`` times as long.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.apf import apf_descend
from planner.maps import PlanningMap
from planner.metrics import path_length
from planner.problem import PlanningProblem
from planner.sampling import guaranteed_clearance
from planner.smoothing import segment_clearances
from planner.types import PlanStatus

__all__ = ["DetourOutcome", "danger_runs", "local_detours"]


@dataclass(frozen=True)
class DetourOutcome:
    """The path with its kept detours, and how many were tried and kept."""

    points: np.ndarray
    tried: int
    kept: int


def danger_runs(clearance: np.ndarray, danger_m: float) -> list[tuple[int, int]]:
    """``(entry, exit)`` point indices around each run of segments closer than ``danger_m``.

    >>> danger_runs(np.array([9.0, 2.0, 3.0, 9.0, 1.0]), 6.0)
    [(1, 3), (4, 5)]
    """
    inside = np.concatenate([[False], clearance < danger_m, [False]])
    edges = np.flatnonzero(np.diff(inside.astype(np.int8)))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def _cannot_gain(city: PlanningMap, original: np.ndarray, needed_m: float) -> bool:
    """Whether the run's entry or exit is already closer than ``needed_m``.

    Every detour starts at the entry and ends at the exit, so its clearance is at most theirs.
    """
    grid = city.grid
    return any(
        guaranteed_clearance(city.clearance_m, grid.min_x, grid.min_y, grid.resolution_m,
                             float(x), float(y)) < needed_m
        for x, y in (original[0], original[-1])
    )  # fmt: skip


def _detour(problem: PlanningProblem, original: np.ndarray, clearance: float) -> np.ndarray | None:
    """An APF detour for one danger run, or None when it is not worth keeping.

    A detour is kept only if it keeps ``needed`` (the run's clearance plus the gain), so every
    point of it must: the descent stops as soon as a point comes closer (its own margin is half
    a step), and it is not tried where the run's entry or exit is closer already.
    """
    config, city = problem.config, problem.city
    required = problem.required_clearance_m
    needed = max(required, clearance + config.detour_min_gain_m)
    if _cannot_gain(city, original, needed):
        return None
    length = path_length(original)
    budget = int(config.detour_max_stretch * length / config.apf.step_m) + 10
    stop_below = max(required, needed - 0.5 * config.apf.step_m)
    run = apf_descend(
        city, tuple(original[0]), tuple(original[-1]), config.apf, stop_below, budget,
        deadline=problem.deadline,
    )  # fmt: skip
    if run.status is not PlanStatus.REACHED:
        return None
    if path_length(run.points) > config.detour_max_stretch * length:
        return None
    if segment_clearances(city, run.points).min() < needed:
        return None
    return run.points


def local_detours(problem: PlanningProblem, points: np.ndarray) -> DetourOutcome:
    """Replace danger-zone stretches by APF detours that are valid, clearer and not much longer."""
    clearance = segment_clearances(problem.city, points)
    pieces: list[np.ndarray] = []
    done = tried = kept = 0
    for entry, exit_ in danger_runs(clearance, problem.config.apf.danger_distance_m):
        tried += 1
        detour = _detour(problem, points[entry : exit_ + 1], clearance[entry:exit_].min())
        if detour is None:
            continue
        pieces += [points[done:entry], detour]
        done = exit_ + 1
        kept += 1
    pieces.append(points[done:])
    return DetourOutcome(np.vstack(pieces), tried, kept)
