"""Soft zones in the time-aware planner: priced by SIPP, kept by the timed shortcuts, measured.

A 20 m x 14 m soft zone across the corridor of a 60 m x 30 m map and one mover parked in a
corner, 11 m or more from every plan: the plans are time-aware (the mover's cells are marked,
so SIPP runs, not the static search it falls back on where nothing moves) but nothing makes
them turn except the zone. Every oracle is independent of the planner: lengths inside the zone
by shapely, the crossing's weighted length computed in the test.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from planner import Track, UAVConfig, build_map, plan
from planner.core.config import Algorithm, PlannerConfig
from planner.core.timed_path import TimedPath
from planner.core.types import Obstacle, ObstacleKind
from planner.problem.problem import PlanningProblem
from planner.timed.intervals import safe_intervals
from planner.timed.smoothing import timed_shortcut

BOUNDS = (0.0, 0.0, 60.0, 30.0)
START, GOAL = (3.0, 15.0), (57.0, 15.0)
ZONE = shapely.box(20.0, 8.0, 40.0, 22.0)
WEIGHT = 3.0
PARKED = Track.constant_velocity("parked", 1.0, 0.0, (55.0, 2.0), (0.0, 0.0))
ALGORITHMS = ("astar_apf", "astar_smooth", "astar")


def _city(weight: float | None):
    """The map with the zone at ``weight`` (None: no zone at all)."""
    zones = [] if weight is None else [Obstacle("park", ZONE, ObstacleKind.SOFT, weight=weight)]
    return build_map(zones, bounds=BOUNDS)


def _inside_m(points: np.ndarray) -> float:
    return float(shapely.LineString(points).intersection(ZONE).length)


def _weighted_m(points: np.ndarray) -> float:
    """The weighted length of a path at the zone's weight, measured exactly on the polygon."""
    return float(shapely.LineString(points).length) + WEIGHT * _inside_m(points)


def test_the_parked_mover_makes_the_search_time_aware():
    # the premise: its cells are marked, so the search is SIPP's (not the static fallback)
    problem = PlanningProblem(_city(WEIGHT), START, GOAL, moving_obstacles=(PARKED,))
    danger_m = problem.config.time_aware.danger_distance_m
    origin = (*START, problem.uav.speed_mps)
    marked = safe_intervals(problem.packed_movers(), problem.city.grid, 0.0, danger_m, origin)
    assert marked.blocks.any()


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_among_a_mover_a_costly_soft_zone_in_the_way_is_gone_round(algorithm):
    result = plan(_city(WEIGHT), START, GOAL, algorithm=algorithm, moving_obstacles=[PARKED])
    metrics = result.metrics
    assert metrics.separations and metrics.min_separation_m > 10.0  # it never comes near
    inside = _inside_m(result.waypoints)
    assert inside < 1e-6  # round the zone, not through it
    assert metrics.soft_zone_length_m == pytest.approx(inside, abs=1e-9)
    assert metrics.weighted_length_m == pytest.approx(_weighted_m(result.waypoints))
    # the path through it, planned as if the zone cost nothing, measured at its weight
    through = plan(_city(0.0), START, GOAL, algorithm=algorithm, moving_obstacles=[PARKED])
    assert _inside_m(through.waypoints) > 19.0
    assert metrics.weighted_length_m < _weighted_m(through.waypoints) - 40.0
    # and as the static plan goes round: no longer than it by more than the grid's cells
    static = plan(_city(WEIGHT), START, GOAL, algorithm=algorithm)
    assert _inside_m(static.waypoints) < 1e-6
    assert metrics.weighted_length_m <= static.metrics.weighted_length_m + 2.5


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_a_weight_0_zone_changes_nothing_among_movers(algorithm):
    bare = plan(_city(None), START, GOAL, algorithm=algorithm, moving_obstacles=[PARKED])
    free = plan(_city(0.0), START, GOAL, algorithm=algorithm, moving_obstacles=[PARKED])
    assert free.waypoints.tolist() == bare.waypoints.tolist()
    assert free.times_s.tolist() == bare.times_s.tolist()
    assert free.metrics.weighted_length_m == free.metrics.length_m


@pytest.mark.parametrize(("weight", "straight"), [(WEIGHT, False), (0.0, True)])
def test_the_timed_shortcut_does_not_raise_the_weighted_length(weight, straight):
    # a path under the zone, touching its lower corners: the shortcut straight through the
    # zone is 8.6 m shorter but 60 m dearer at weight 3; at weight 0 it is taken
    corners = np.array([START, (20.0, 7.0), (40.0, 7.0), GOAL])
    uav = UAVConfig()
    path = TimedPath.flown(corners, uav.speed_mps)
    config = PlannerConfig(algorithm=Algorithm.ASTAR_SMOOTH)
    problem = PlanningProblem(_city(weight), START, GOAL, uav, config, moving_obstacles=(PARKED,))
    smooth = timed_shortcut(problem, problem.packed_movers(), path)
    if straight:
        assert smooth.points.tolist() == [list(START), list(GOAL)]
    else:
        assert _inside_m(smooth.points) < 1e-6
        assert _weighted_m(smooth.points) <= _weighted_m(corners) + 1e-9
