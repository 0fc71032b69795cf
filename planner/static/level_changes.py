"""Plans that change level within a flight: a search over (cell, level), then each stretch.

The levels are those the choice of one level tried (:mod:`planner.static.levels`), one per
set of obstacles (the lowest), at most ``LevelConfig.change_levels`` (the first tried). A
level the choice left out because its climb and descent with the straight line already cost
more than the best plan is no loss here: a plan that visits a level, changing or not, climbs
and descends at least as much as the plan at that level alone; for the same reason a level
whose vertical legs with the straight line cost as much as the best plan at one level is
left out here too. A change can only pay
where a higher level meets something a lower one does not (a zone with a floor, an
underside): where the obstacles of every higher level are some of those of every lower one,
one level over the whole flight is as cheap as any change (it flies the same path with no
more climbing), and no search is made. Else a layered A* (:mod:`planner.search.layered`)
moves within each level on its grid and changes between neighbouring levels straight up or
down at a cell free of everything that reaches the heights between them, at its climbing
time weighed by ``climb_weight`` (descending: its time); it starts and ends at every level
whose vertical leg at the endpoint keeps the clearance. Each stretch of its path at one level
is then planned by the algorithm between the points where it changes level (on that
level's map, so smoothing, detours and the taut pass act on what reaches the level), every
change's vertical leg is checked exactly, and the plan costs its stretches' weighted flight
time plus its vertical legs. It is kept where it costs less than the best plan at one level.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from planner.core.errors import (
    GoalUnreachableError,
    PlanningCancelledError,
    PlanningError,
    PlanningTimeoutError,
)
from planner.core.types import PlanStatus
from planner.geometry.metrics import path_lengths
from planner.problem.endpoints import check_endpoint, join_cell
from planner.problem.levels import Endpoint3, leg_check, reaching
from planner.problem.maps import PlanningMap
from planner.problem.problem import PlanningProblem
from planner.problem.route import potential_cost
from planner.problem.subsets import subset_map
from planner.search.layered import LayeredPath, LayerEnds, layered_search
from planner.static.level_stretches import Stretch, joined
from planner.static.profile import LevelEnds

if TYPE_CHECKING:
    from planner.core.types import PlanResult
    from planner.static.levels import LevelPlanner, LevelRequest

__all__ = ["ChangeRequest", "changing_plan"]

_CHANGE_TIE_CELLS = 1e-6  # of two equal paths, the one with fewer changes


@dataclass(frozen=True)
class ChangeRequest:
    """What a changing plan needs: the request, its planner, its ends, the levels tried.

    ``tried`` maps each level tried to the mask of the obstacles that reach it.
    """

    request: LevelRequest
    planner: LevelPlanner
    ends: tuple[Endpoint3, Endpoint3]
    level_ends: LevelEnds
    tried: dict[float, np.ndarray]


@dataclass(frozen=True)
class _Layer:
    """One level of the search: its height, its map."""

    level_m: float
    city: PlanningMap


def changing_plan(change: ChangeRequest, bound_s: float) -> PlanResult | None:
    """The plan that changes level (module docstring) if it costs less than ``bound_s``.

    None where no change can pay, where the search finds no path that changes level, or
    where a stretch or a change fails its exact checks.
    """
    levels = _levels(change, bound_s)
    if len(levels) < 2:
        return None
    request = change.request
    layers = [
        _Layer(level, subset_map(request.city, change.tried[level], request.deadline))
        for level in levels
    ]
    try:
        path = _search(change, layers)
        stretches, cost_s = _stretches(change, layers, path)
    except (PlanningTimeoutError, PlanningCancelledError):
        raise
    except PlanningError:
        return None
    if len(stretches) < 2 or cost_s >= bound_s:
        return None
    result = joined(stretches, change.level_ends)
    expanded = result.metrics.expanded_nodes + path.expanded_nodes  # the layered search's too
    return replace(result, metrics=replace(result.metrics, expanded_nodes=expanded))


def _levels(change: ChangeRequest, bound_s: float) -> list[float]:
    """The levels of the search, low to high; none where no change can pay.

    A level whose vertical legs with the straight line cost ``bound_s`` or more is left out:
    a plan that visits it, changing or not, costs as much.
    """
    start, goal = change.ends
    straight_s = math.dist(start.xy, goal.xy) / change.request.uav.speed_mps
    lowest: dict[bytes, float] = {}
    for level in sorted(change.tried):
        legs_s = _weighed_s(change, start.z_m, level) + _weighed_s(change, level, goal.z_m)
        if straight_s + legs_s < bound_s:
            lowest.setdefault(change.tried[level].tobytes(), level)
    settings = change.request.config.levels
    cells = change.request.city.grid.rows * change.request.city.grid.cols
    limit = min(settings.change_levels, settings.max_change_nodes // max(cells, 1))
    levels = sorted(sorted(lowest.values(), key=list(change.tried).index)[:limit])
    masks = [change.tried[level] for level in levels]
    pairs = [(i, j) for i in range(len(masks)) for j in range(i + 1, len(masks))]
    nested = all(not np.any(masks[j] & ~masks[i]) for i, j in pairs)  # higher: fewer
    return [] if nested else levels


def _search(change: ChangeRequest, layers: list[_Layer]) -> LayeredPath:
    """The layered A* over ``layers`` between the ends (module docstring)."""
    request = change.request
    required, config = request.uav.required_clearance_m, request.config
    cost = potential_cost(config, required)
    grids = [layer.city.search_grid(required, cost) for layer in layers]
    pairs = zip(layers[:-1], layers[1:], strict=True)
    switch = np.stack([_band(change, low, high) for low, high in pairs])
    per_cell = request.uav.speed_mps / request.city.grid.resolution_m  # seconds to cells
    rises = np.diff([layer.level_m for layer in layers])
    altitude, weight = change.level_ends.altitude, config.levels.climb_weight
    up = per_cell * weight * rises / altitude.climb_mps + _CHANGE_TIE_CELLS
    down = per_cell * rises / altitude.descent_mps + _CHANGE_TIE_CELLS
    start, goal = change.ends
    ends = LayerEnds(
        [_joined(change, layer, start) for layer in layers],
        [_joined(change, layer, goal) for layer in layers],
        [per_cell * _weighed_s(change, start.z_m, layer.level_m) for layer in layers],
        [per_cell * _weighed_s(change, layer.level_m, goal.z_m) for layer in layers],
    )
    return layered_search(grids, switch, (up, down), ends, request.deadline)


def _band(change: ChangeRequest, low: _Layer, high: _Layer) -> np.ndarray:
    """The cells whose whole square keeps the clearance from what reaches ``low`` to ``high``."""
    request = change.request
    clearance = change.level_ends.altitude.vertical_clearance_m
    mask = reaching(request.city.world, low.level_m, high.level_m, clearance)
    if request.holding is not None:
        mask &= request.holding
    band = subset_map(request.city, mask, request.deadline)
    return band.free_mask(request.uav.required_clearance_m)


def _weighed_s(change: ChangeRequest, from_m: float, to_m: float) -> float:
    """Seconds from one height to another, climbing weighed."""
    seconds = change.level_ends.altitude.vertical_s(from_m, to_m)
    return seconds * change.request.config.levels.climb_weight if to_m > from_m else seconds


def _joined(change: ChangeRequest, layer: _Layer, end: Endpoint3) -> tuple[int, int] | None:
    """The cell an endpoint joins at a layer, None where its vertical leg or its join fails."""
    request = change.request
    required = request.uav.required_clearance_m
    clearance = change.level_ends.altitude.vertical_clearance_m
    try:
        leg_check(
            request.city.world, end, layer.level_m, clearance, required, holding=request.holding
        )
        check_endpoint(layer.city, end.xy, end.which, required)
        nodes = layer.city.free_mask(required)
        return join_cell(
            layer.city, end.xy, end.which, nodes, required, request.config.join_radius_cells
        )
    except (PlanningTimeoutError, PlanningCancelledError):
        raise
    except PlanningError:
        return None


def _stretches(
    change: ChangeRequest, layers: Sequence[_Layer], path: LayeredPath
) -> tuple[list[Stretch], float]:
    """Each run of the path at one level planned and measured, and the plan's cost (s).

    A run of one cell between two changes (a level passed through in one climb) is none.
    """
    request = change.request
    start, goal = change.ends
    changes = [i for i in range(1, len(path.layers)) if path.layers[i] != path.layers[i - 1]]
    bounds = [0, *changes, len(path.layers)]
    firsts = [
        bounds[k]
        for k in range(len(bounds) - 1)
        if not (0 < k < len(bounds) - 2 and bounds[k + 1] - bounds[k] == 1)
    ]
    centres = request.city.grid.centers_of(path.cells[firsts[1:]])
    points = [start.xy, *(tuple(centre) for centre in centres), goal.xy]
    runs = [int(path.layers[i]) for i in firsts]
    stretches, cost_s = [], 0.0
    height = start.z_m
    for k, index in enumerate(runs):
        layer = layers[index]
        if k > 0:
            _check_change(change, points[k], height, layer.level_m)
        cost_s += _weighed_s(change, height, layer.level_m)
        result, weighted_m = _planned(change, layer, points[k], points[k + 1])
        cost_s += weighted_m / request.uav.speed_mps
        stretches.append(Stretch(layer.level_m, result))
        height = layer.level_m
    cost_s += _weighed_s(change, height, goal.z_m)
    return stretches, cost_s


def _check_change(change: ChangeRequest, point, from_m: float, to_m: float) -> None:
    """Raise unless the vertical leg at ``point`` between two levels keeps the clearance."""
    request = change.request
    leg_check(
        request.city.world,
        Endpoint3(float(point[0]), float(point[1]), from_m, "level change"),
        to_m,
        change.level_ends.altitude.vertical_clearance_m,
        request.uav.required_clearance_m,
        holding=request.holding,
    )


def _planned(change: ChangeRequest, layer: _Layer, start, goal) -> tuple[PlanResult, float]:
    """A stretch planned by the algorithm on its level's map, measured; its weighted length."""
    request = change.request
    problem = PlanningProblem.checked(
        layer.city, start, goal, request.uav, request.config, request.deadline
    )
    raw = change.planner.route(problem)
    if raw.status is not PlanStatus.REACHED:
        raise GoalUnreachableError(f"the stretch at {layer.level_m:g} m stops short")
    weighted = path_lengths(layer.city.world, raw.points).weighted_m
    if not math.isfinite(weighted):
        raise GoalUnreachableError(f"the stretch at {layer.level_m:g} m has no finite length")
    return change.planner.measured(problem, raw), weighted
