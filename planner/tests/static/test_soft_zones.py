"""Soft zones in the static planners: priced in the search, kept by the later passes, measured.

Every oracle is independent of the planner: lengths by shapely on the zone and the path, the
detour round a zone and the crossing through it computed in the test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from planner import AltitudeConfig, UAVConfig, build_map, plan
from planner.core.errors import InvalidMapError
from planner.core.types import Obstacle, ObstacleKind
from planner.problem.map_build import build_map as build
from planner.static.smoothing import ShortcutRules, shortcut

BOUNDS = (0.0, 0.0, 60.0, 30.0)
START, GOAL = (3.0, 15.0), (57.0, 15.0)
ZONE = shapely.box(20.0, 8.0, 40.0, 22.0)  # across the corridor, free space round it


def _soft(weight: float, **heights: float) -> Obstacle:
    return Obstacle("park", ZONE, ObstacleKind.SOFT, weight=weight, **heights)


def _inside_m(points: np.ndarray) -> float:
    return float(shapely.LineString(points).intersection(ZONE).length)


def test_weight_zero_crosses_as_without_the_zone() -> None:
    without = plan(build_map([], bounds=BOUNDS), START, GOAL)
    crossing = plan(build_map([_soft(0.0)], bounds=BOUNDS), START, GOAL)
    assert abs(crossing.metrics.length_m - without.metrics.length_m) < 1e-3
    assert crossing.metrics.soft_zone_length_m == pytest.approx(_inside_m(crossing.waypoints))
    assert crossing.metrics.soft_zone_length_m > 19.0  # it flies straight through the zone


def test_high_weight_goes_round_where_the_detour_is_cheaper() -> None:
    weight = 3.0
    straight = shapely.LineString([START, GOAL])
    crossing_cost = straight.length + weight * straight.intersection(ZONE).length
    corner_a, corner_b = (20.0, 8.0), (40.0, 8.0)  # round below, touching the corners
    detour = shapely.LineString([START, corner_a, corner_b, GOAL]).length
    assert detour < crossing_cost  # the test's premise, computed without the planner
    result = plan(build_map([_soft(weight)], bounds=BOUNDS), START, GOAL)
    inside = _inside_m(result.waypoints)
    assert result.metrics.soft_zone_length_m == pytest.approx(inside, abs=1e-9)
    assert inside < 1.0  # it went round
    assert result.metrics.weighted_length_m < crossing_cost
    assert result.metrics.weighted_length_m == pytest.approx(
        result.metrics.length_m + weight * inside
    )


def test_low_weight_crosses_where_the_detour_is_dearer() -> None:
    weight = 0.05  # 1 m extra over a 20 m crossing: cheaper than any detour round a 14 m zone
    result = plan(build_map([_soft(weight)], bounds=BOUNDS), START, GOAL)
    assert _inside_m(result.waypoints) > 19.0
    assert result.metrics.weighted_length_m == pytest.approx(
        result.metrics.length_m + weight * _inside_m(result.waypoints)
    )


def test_every_algorithm_keeps_out_of_a_dear_zone() -> None:
    city = build_map([_soft(5.0)], bounds=BOUNDS)
    for algorithm in ("astar", "astar_smooth", "astar_apf"):
        result = plan(city, START, GOAL, algorithm=algorithm)
        assert _inside_m(result.waypoints) < 1.0, algorithm


def test_a_shortcut_that_cuts_into_a_soft_zone_is_not_taken() -> None:
    city = build([_soft(5.0)], bounds=BOUNDS)
    round_below = np.array([[3.5, 15.5], [19.5, 7.5], [40.5, 7.5], [56.5, 15.5]])
    cut = shortcut(city, round_below, ShortcutRules(1.1))
    assert _inside_m(cut.points) == pytest.approx(0.0, abs=1e-9)
    free = shortcut(build([], bounds=BOUNDS), round_below, ShortcutRules(1.1))
    assert len(free.points) == 2  # without the zone the same shortcut is taken


def test_a_soft_zone_above_the_flights_band_costs_nothing() -> None:
    uav = UAVConfig(altitude=AltitudeConfig(min_m=20.0, max_m=40.0, cruise_m=30.0))
    above = build_map([_soft(5.0, base_m=60.0)], bounds=BOUNDS)
    result = plan(above, START, GOAL, uav=uav)
    assert result.level is not None and result.level.cruise_m <= 40.0
    assert result.metrics.soft_zone_length_m == 0.0
    assert _inside_m(result.waypoints) > 19.0  # straight under it
    at_level = build_map([_soft(5.0, base_m=0.0, top_m=100.0)], bounds=BOUNDS)
    assert _inside_m(plan(at_level, START, GOAL, uav=uav).waypoints) < 1.0


def test_a_soft_zone_is_no_obstacle_for_clearance() -> None:
    city = build_map([_soft(1.0)], bounds=BOUNDS)
    assert math.isinf(plan(city, START, GOAL).metrics.min_clearance_m)
    assert plan(city, (30.0, 15.0), GOAL).reached  # a start inside a soft zone is fine


@pytest.mark.parametrize("weight", [-1.0, math.nan, math.inf])
def test_a_weight_that_is_no_finite_number_from_zero_is_refused(weight: float) -> None:
    with pytest.raises(InvalidMapError, match="weight"):
        build_map([_soft(weight)], bounds=BOUNDS)


@pytest.mark.parametrize("algorithm", ["astar_apf", "astar_smooth"])
def test_a_plan_never_costs_more_in_a_zone_than_flying_straight_through_it(algorithm):
    # a thin strip across an open map at a slant: the straight line crosses it obliquely. The
    # search prices the zone cell by cell and the shortcuts may not raise a stretch's weighted
    # length, so on their own they keep a path that costs more than the straight line
    strip = shapely.affinity.rotate(
        shapely.box(47.0, -60.0, 53.0, 160.0), 0.3, use_radians=True, origin=(50.0, 50.0)
    ).intersection(shapely.box(0.0, 0.0, 100.0, 100.0))
    zone = Obstacle("strip", strip, ObstacleKind.SOFT, weight=0.5)
    start, goal = (3.0, 80.0), (97.0, 25.0)
    result = plan(build_map([zone], bounds=(0, 0, 100, 100)), start, goal, algorithm=algorithm)
    line = shapely.LineString(result.waypoints)
    weighted = line.length + 0.5 * line.intersection(strip).length
    straight = shapely.LineString([start, goal])
    assert weighted <= straight.length + 0.5 * straight.intersection(strip).length + 1e-6
    assert result.metrics.weighted_length_m == pytest.approx(weighted, abs=1e-6)
