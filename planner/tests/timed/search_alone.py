"""What the time-aware tests share: the vehicle, a corridor, and the time-aware search alone."""

from __future__ import annotations

from planner import PlannerConfig, UAVConfig
from planner.core.config import Algorithm, CorridorConfig, GridSearch
from planner.problem.problem import PlanningProblem
from planner.timed.search import timed_search

UAV = UAVConfig()
REQUIRED = UAV.required_clearance_m
CORRIDOR = [[(0, 0), (40, 0), (40, 2), (0, 2)], [(0, 9), (40, 9), (40, 11), (0, 11)]]


def search_alone(city, start, goal, tracks, weight=None, corridor=None):
    """The search alone; ``weight`` the potential's (``astar_apf``), else none (``astar``)."""
    config = PlannerConfig(
        algorithm=Algorithm.ASTAR if weight is None else Algorithm.ASTAR_APF,
        potential_weight=weight or 0.0,
        grid_search=GridSearch.FULL if corridor is None else GridSearch.CORRIDOR,
        corridor=corridor or CorridorConfig(),
    )
    problem = PlanningProblem(city, start, goal, UAV, config, moving_obstacles=tuple(tracks))
    return timed_search(problem, problem.packed_movers())
