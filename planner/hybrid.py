"""The three planners: plain grid A*, pure APF, and the ``astar_apf`` pipeline.

``astar_apf``: A* over a cost weighted by the repulsive potential, APF detours where the path
comes within the danger distance (kept only when valid and clearer), then any-angle
shortcutting that never lowers the path's smallest guaranteed clearance.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from planner.apf import apf_descend
from planner.astar import astar_search
from planner.config import PlannerConfig
from planner.maps import PlanningMap
from planner.metrics import path_length
from planner.sampling import segment_clearance
from planner.smoothing import shortcut
from planner.types import PlanStatus

__all__ = ["RawPlan", "plan_apf", "plan_astar", "plan_astar_apf", "plan_astar_smooth"]

_WEIGHT_HALVINGS = 7  # fallback weights w, w/2, ..., w/64, then 0


@dataclass(frozen=True)
class RawPlan:
    """A planner's polyline before metrics, how it ended and the work it took."""

    points: np.ndarray
    status: PlanStatus
    expanded_nodes: int = 0
    detours_tried: int = 0
    detours_kept: int = 0


Point = tuple[float, float]


def _without_collinear(points: np.ndarray) -> np.ndarray:
    """Drop interior points where the path goes straight on (the grid's repeated steps)."""
    if len(points) < 3:
        return points
    steps = np.diff(points, axis=0)
    cross = steps[:-1, 0] * steps[1:, 1] - steps[:-1, 1] * steps[1:, 0]
    dot = (steps[:-1] * steps[1:]).sum(axis=1)
    turning = (np.abs(cross) > 1e-9) | (dot <= 0)
    keep = np.concatenate([[True], turning, [True]])
    return points[keep]


def _grid_route(
    city: PlanningMap,
    start: Point,
    goal: Point,
    config: PlannerConfig,
    required_m: float,
    potential_weight: float,
    deadline_s: float,
) -> tuple[np.ndarray, int]:
    """A* between the cells of start and goal; the polyline runs from start to goal exactly.

    A ``potential_weight`` of 0 is plain A* on the octile length.
    """
    cost = None
    if potential_weight > 0:
        cost = city.cost_multiplier(
            config.apf.danger_distance_m, max(required_m, 0.1), potential_weight
        )
    path = astar_search(
        city.free_mask(required_m),
        city.grid.cell_of(*start),
        city.grid.cell_of(*goal),
        cost_multiplier=cost,
        deadline_s=deadline_s,
    )
    centres = city.grid.centers_of(path.cells)
    return np.vstack([start, centres, goal]), path.expanded_nodes


def _clearance_along(city: PlanningMap, points: np.ndarray) -> np.ndarray:
    """Guaranteed clearance of each segment of a polyline (one value per segment)."""
    grid = city.grid
    return np.array(
        [
            segment_clearance(
                city.clearance_m,
                grid.min_x,
                grid.min_y,
                grid.resolution_m,
                a[0],
                a[1],
                b[0],
                b[1],
                -np.inf,
            )  # fmt: skip
            for a, b in zip(points[:-1], points[1:], strict=True)
        ]
    )


def _danger_runs(clearance: np.ndarray, danger_m: float) -> list[tuple[int, int]]:
    """``(entry, exit)`` point indices around each run of segments closer than ``danger_m``."""
    inside = np.concatenate([[False], clearance < danger_m, [False]])
    edges = np.flatnonzero(np.diff(inside.astype(np.int8)))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def _local_detours(
    city: PlanningMap, points: np.ndarray, config: PlannerConfig, required_m: float
) -> tuple[np.ndarray, int, int]:
    """Replace danger-zone stretches by APF detours that are valid, clearer and not much longer."""
    clearance = _clearance_along(city, points)
    pieces: list[np.ndarray] = []
    done = 0
    tried = kept = 0
    for entry, exit_ in _danger_runs(clearance, config.apf.danger_distance_m):
        original = points[entry : exit_ + 1]
        original_length = path_length(original)
        budget = int(config.detour_max_stretch * original_length / config.apf.step_m) + 10
        tried += 1
        run = apf_descend(
            city, tuple(original[0]), tuple(original[-1]), config.apf, required_m, budget
        )
        if run.status is not PlanStatus.REACHED:
            continue
        detour_clearance = _clearance_along(city, run.points).min()
        if detour_clearance < required_m:
            continue
        if detour_clearance < clearance[entry:exit_].min() + config.detour_min_gain_m:
            continue
        if path_length(run.points) > config.detour_max_stretch * original_length:
            continue
        pieces += [points[done:entry], run.points]
        done = exit_ + 1
        kept += 1
    pieces.append(points[done:])
    return np.vstack(pieces), tried, kept


def plan_astar(
    city: PlanningMap, start: Point, goal: Point, config: PlannerConfig, required_m: float,
    deadline_s: float,
) -> RawPlan:  # fmt: skip
    """Plain 8-connected A* through cell centres (straight runs merged), no smoothing."""
    points, expanded = _grid_route(city, start, goal, config, required_m, 0.0, deadline_s)
    return RawPlan(_without_collinear(points), PlanStatus.REACHED, expanded)


def plan_apf(
    city: PlanningMap, start: Point, goal: Point, config: PlannerConfig, required_m: float,
    deadline_s: float,
) -> RawPlan:  # fmt: skip
    """Pure potential-field descent from start to goal; it may stop in a local minimum."""
    run = apf_descend(city, start, goal, config.apf, required_m)
    return RawPlan(run.points, run.status, run.iterations)


def _hybrid_once(
    city: PlanningMap, start: Point, goal: Point, config: PlannerConfig, required_m: float,
    potential_weight: float, deadline_s: float,
) -> RawPlan:  # fmt: skip
    """One pass of the pipeline with the given potential weight."""
    points, expanded = _grid_route(
        city, start, goal, config, required_m, potential_weight, deadline_s
    )
    tried = kept = 0
    if config.local_detours:
        points, tried, kept = _local_detours(city, points, config, required_m)
    if config.smoothing:
        bottleneck = _clearance_along(city, points).min()
        slack = config.shortcut_slack_cells * city.grid.resolution_m
        threshold = max(required_m, min(bottleneck, config.apf.danger_distance_m) - slack)
        points = shortcut(city, points, threshold).points
    return RawPlan(_without_collinear(points), PlanStatus.REACHED, expanded, tried, kept)


def plan_astar_smooth(
    city: PlanningMap, start: Point, goal: Point, config: PlannerConfig, required_m: float,
    deadline_s: float,
) -> RawPlan:  # fmt: skip
    """Plain A* (no potential, no detours) with the same clearance-keeping shortcuts."""
    plain = replace(config, local_detours=False)
    return _hybrid_once(city, start, goal, plain, required_m, 0.0, deadline_s)


def _fallbacks(config: PlannerConfig) -> list[tuple[PlannerConfig, float]]:
    """Ever shorter variants of the pipeline: no detours, then the potential halved, then none."""
    plain = replace(config, local_detours=False)
    weights = [config.potential_weight / 2**k for k in range(_WEIGHT_HALVINGS)] + [0.0]
    return [(plain, weight) for weight in weights]


def plan_astar_apf(
    city: PlanningMap, start: Point, goal: Point, config: PlannerConfig, required_m: float,
    deadline_s: float,
) -> RawPlan:  # fmt: skip
    """The hybrid: potential-weighted A*, APF local detours, clearance-keeping shortcuts.

    Shortcuts keep the path's own bottleneck clearance (capped at the danger distance). With
    ``config.no_longer_than_astar`` the path must also be no longer than plain A*'s: while it
    is longer, clearance is traded for length, first by leaving out the APF detours, then by
    halving the potential weight, at last by setting it to 0 (shortcutting the plain A* path
    can only shorten it).
    """
    result = _hybrid_once(
        city, start, goal, config, required_m, config.potential_weight, deadline_s
    )
    if not (config.no_longer_than_astar and config.smoothing):
        return result
    plain = plan_astar(city, start, goal, config, required_m, deadline_s)
    budget = path_length(plain.points) + 1e-9
    expanded = result.expanded_nodes + plain.expanded_nodes
    for variant, weight in _fallbacks(config):
        if path_length(result.points) <= budget:
            break
        result = _hybrid_once(city, start, goal, variant, required_m, weight, deadline_s)
        expanded += result.expanded_nodes
    return replace(result, expanded_nodes=expanded)
