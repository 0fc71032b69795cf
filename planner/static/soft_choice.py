"""On a map with soft zones: the plan that priced them, or the one that ignored them if cheaper.

The search prices a soft zone on its cells (a cell inside or out) and the shortcuts may not
raise a stretch's weighted length, so a path that crosses a zone at a slant can cost less,
weighed exactly, than the path planned round it (BENCHMARKS.md §13: 5 of 37 Hamburg flights at
weight 1). So where the map has soft zones of some weight, the same planner also plans on the
map without them, and the plan is the path of the lower exact weighted length (length plus each
zone's weight times the length inside it); on a tie, the one that priced the zones. Where
either does not reach the goal, the one that priced them stands.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from planner.core.types import PlanStatus
from planner.geometry.metrics import path_length
from planner.geometry.soft_zones import soft_lengths
from planner.problem.problem import PlanningProblem
from planner.problem.route import RawPlan
from planner.problem.subsets import subset_map

__all__ = ["cheaper_of_soft"]

_TIE_M = 1e-6  # weighted lengths this close are a tie


def cheaper_of_soft(
    problem: PlanningProblem, planner: Callable[[PlanningProblem], RawPlan]
) -> RawPlan:
    """``planner``'s plan on the problem, or on its map without soft zones if that costs less.

    The work of both counts in ``expanded_nodes``.
    """
    priced = planner(problem)
    world = problem.city.world
    zones = tuple(zone for zone in world.soft_zones if zone.weight > 0)
    if not zones or priced.status is not PlanStatus.REACHED:
        return priced
    without = np.arange(len(world.members)) < len(world.obstacles)
    plain = planner(replace(problem, city=subset_map(problem.city, without, problem.deadline)))
    expanded = priced.expanded_nodes + plain.expanded_nodes
    if plain.status is PlanStatus.REACHED and (
        _weighted(zones, plain.points) < _weighted(zones, priced.points) - _TIE_M
    ):
        return replace(plain, expanded_nodes=expanded)
    return replace(priced, expanded_nodes=expanded)


def _weighted(zones: tuple, points: np.ndarray) -> float:
    """The path's length plus each zone's weight times its length inside it, exactly."""
    return path_length(points) + soft_lengths(zones, points)[1]
