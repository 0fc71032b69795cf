"""Plans that change level within a flight: under a zone's floor, then over a wall of towers."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from bench.suites.heights import BAND, close_stretches, raised_obstacles
from bench.suites.heights import LEVEL_UAV as UAV  # band 20-60 m, the default vehicle
from bench.suites.heights_changes import rooftop_deliveries
from planner import (
    Obstacle,
    ObstacleKind,
    PlannerConfig,
    PlanningError,
    PlanResult,
    build_map,
    plan,
)
from planner.core.config import LevelConfig
from planner.static import level_changes

BOUNDS = (0, 0, 200, 300)
START, GOAL = (10.0, 50.0), (190.0, 50.0)
REQUIRED_M = UAV.required_clearance_m
# a row of 8-storey buildings (24 m) across the way, open only at its far end (y > 290)
WALL = Obstacle("wall", shapely.box(95, 0, 105, 290), top_m=24.0)
# a no-fly zone from 30 m up over the start: the start's leg climbs to 25 m at most
ZONE = Obstacle("zone", shapely.box(0, 0, 60, 300), kind=ObstacleKind.NO_FLY, base_m=30.0)
ONE_LEVEL = PlannerConfig(levels=LevelConfig(change_levels=0))


def _too_close(obstacles: list[Obstacle], result: PlanResult) -> int:
    """The stretches closer than required to what reaches their heights (the bench's check)."""
    return close_stretches(obstacles, result)[0]


def test_the_plan_flies_under_the_zone_then_climbs_over_the_wall():
    city = build_map([WALL, ZONE], bounds=BOUNDS)
    result = plan(city, START, GOAL, uav=UAV)
    level = result.level
    assert level.changes == 1
    assert level.heights_m.tolist() == [0.0, 20.0, 20.0, 29.0, 29.0, 0.0]  # 29: 24 m + 5 m
    assert (level.cruise_m, level.climb_m, level.descent_m) == (29.0, 29.0, 29.0)
    points = result.waypoints
    assert points[:2].tolist() == [list(START)] * 2 and points[-2:].tolist() == [list(GOAL)] * 2
    switch = points[2]
    assert np.array_equal(points[3], switch)  # the climb is straight up
    assert 60 + REQUIRED_M <= switch[0] <= 95 - REQUIRED_M  # past the zone, before the wall
    length = math.dist(START, switch) + math.dist(switch, GOAL)
    assert result.metrics.length_m == pytest.approx(length)
    assert length < 180.01  # as good as straight: the switch is on a cell centre by the line
    expected = 20 / 3 + math.dist(START, switch) / 4 + 9 / 3 + math.dist(switch, GOAL) / 4
    assert result.metrics.flight_time_s == pytest.approx(expected + 29 / 1.5)
    assert result.times_s[-1] == pytest.approx(result.metrics.flight_time_s)
    assert result.metrics.waypoint_count == 6
    assert _too_close([WALL, ZONE], result) == 0


def test_without_changes_the_same_flight_goes_far_round_the_wall_at_the_low_level():
    city = build_map([WALL, ZONE], bounds=BOUNDS)
    changing = plan(city, START, GOAL, uav=UAV)
    one = plan(city, START, GOAL, uav=UAV, config=ONE_LEVEL)
    assert one.level.changes == 0 and one.level.cruise_m in (20.0, 25.0)
    assert one.metrics.length_m > 500  # round the wall's far end
    assert changing.metrics.flight_time_s < 0.6 * one.metrics.flight_time_s


def test_a_map_too_large_for_the_layered_search_keeps_to_one_level():
    city = build_map([WALL, ZONE], bounds=BOUNDS)  # 60,000 cells
    cells = city.grid.rows * city.grid.cols
    for nodes, changes in ((2 * cells, 1), (2 * cells - 1, 0)):  # room for two levels, or not
        config = PlannerConfig(levels=LevelConfig(max_change_nodes=nodes))
        assert plan(city, START, GOAL, uav=UAV, config=config).level.changes == changes


def test_a_start_that_allows_only_the_low_level_and_a_goal_that_needs_a_higher_one():
    # the goal in a yard closed by 24 m buildings: 20 m cannot reach it, 29 m cannot leave
    # the start (the zone over it); only a change of level joins them
    yard = shapely.box(150, 20, 190, 80).difference(shapely.box(160, 30, 180, 70))
    ring = Obstacle("yard", yard, top_m=24.0)
    city = build_map([ring, ZONE], bounds=BOUNDS)
    goal = (170.0, 50.0)
    with pytest.raises(PlanningError):  # the preferred level's: the start's leg meets the zone
        plan(city, START, goal, uav=UAV, config=ONE_LEVEL)
    result = plan(city, START, goal, uav=UAV)
    assert result.reached and result.level.changes == 1
    assert result.level.heights_m.tolist() == [0.0, 20.0, 20.0, 29.0, 29.0, 0.0]
    assert _too_close([ring, ZONE], result) == 0


@pytest.mark.parametrize(
    "obstacles",
    [[WALL], [WALL, Obstacle("shed", shapely.box(30, 40, 40, 60), top_m=9.0)]],
    ids=["wall", "wall and shed"],
)
def test_where_higher_levels_meet_less_the_plan_is_that_of_one_level(obstacles):
    # buildings from the ground only: a higher level meets some of what a lower one does, so
    # one level serves the whole flight as well as any change (no search is made)
    city = build_map(obstacles, bounds=BOUNDS)
    result = plan(city, START, GOAL, uav=UAV)
    one = plan(city, START, GOAL, uav=UAV, config=ONE_LEVEL)
    assert result.level.changes == 0
    assert np.array_equal(result.waypoints, one.waypoints)
    assert np.array_equal(result.level.heights_m, one.level.heights_m)
    assert result.metrics.flight_time_s == one.metrics.flight_time_s


@pytest.mark.shared_data
def test_deliveries_from_under_a_zone_to_tall_roofs_on_hamburg_change_level_safely(bench_data):
    # hamburg_1km2 (3 m a level, else 12 m), a no-fly zone from 30 m over its west: from the
    # ground in the west (no level above 25 m) to over a roof of 21 m or more in the east
    # (no level below 26 m): only a plan that changes level joins them
    obstacles, footprints = raised_obstacles(bench_data, 12.0, zone=True)
    walls = build_map(footprints.obstacles, bounds=footprints.bounds)
    city = build_map(obstacles, bounds=footprints.bounds)
    deliveries = rooftop_deliveries(obstacles, walls, 6)
    assert len(deliveries) == 6
    for delivery in deliveries:
        result = plan(city, delivery.start, delivery.goal, uav=UAV)
        level = result.level
        assert result.reached and level.changes >= 1
        assert result.waypoints[-1].tolist() == list(delivery.goal[:2])
        assert level.heights_m[0] == 0.0 and level.heights_m[-1] == delivery.goal[2]
        inner = level.heights_m[1:-1]
        assert np.all((inner >= BAND.min_m) & (inner <= BAND.max_m))
        rises = np.flatnonzero(np.diff(level.heights_m) != 0)
        assert np.all(np.diff(result.waypoints, axis=0)[rises] == 0)  # straight up or down
        assert _too_close(obstacles, result) == 0
        with pytest.raises(PlanningError):
            plan(city, delivery.start, delivery.goal, uav=UAV, config=ONE_LEVEL)


def test_no_search_is_made_where_no_change_can_pay(monkeypatch):
    # a wall open at y > 92: round it at 20 m is about 205 m (71.4 s); climbing to 29 m anywhere
    # costs 29 s of legs with the 45 s of the straight line (74 s): no change can pay
    short = Obstacle("wall", shapely.box(95, 0, 105, 92), top_m=24.0)
    city = build_map([short, ZONE], bounds=(0, 0, 200, 100))

    def refused(*args, **kwargs):
        raise AssertionError("the layered search ran")

    monkeypatch.setattr(level_changes, "layered_search", refused)
    result = plan(city, START, GOAL, uav=UAV)
    one = plan(city, START, GOAL, uav=UAV, config=ONE_LEVEL)
    assert result.level.changes == 0 and result.level.cruise_m == 20.0
    assert np.array_equal(result.waypoints, one.waypoints)
    assert result.metrics.flight_time_s == pytest.approx(71.4, abs=0.1)


def test_a_level_passed_through_in_one_climb_is_no_stretch():
    # over the 30 m roof at its goal (in the air at 35 m) from under the zone: the levels 20,
    # 30 (the roof reaches it) and 35 m; the plan climbs from 20 to 35 m in one leg
    roof = Obstacle("roof", shapely.box(150, 30, 190, 70), top_m=30.0)
    zone = Obstacle("zone", shapely.box(0, 0, 60, 100), kind=ObstacleKind.NO_FLY, base_m=30.0)
    city = build_map([zone, roof], bounds=(0, 0, 200, 100))
    result = plan(city, START, (170.0, 50.0, 35.0), uav=UAV)
    assert result.level.changes == 1
    assert result.level.heights_m.tolist() == [0.0, 20.0, 20.0, 35.0, 35.0]
    switch = result.waypoints[2]
    assert np.array_equal(result.waypoints[3], switch) and 60 + REQUIRED_M <= switch[0] < 150
    climb_s = 15 / 3
    assert result.times_s[3] - result.times_s[2] == pytest.approx(climb_s)
    assert _too_close([zone, roof], result) == 0
