"""Plans at a level: over what the level clears, round what reaches it, the least time kept."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from planner import (
    AltitudeConfig,
    Obstacle,
    ObstacleKind,
    PlannerConfig,
    PointInMarginError,
    PointInObstacleError,
    UAVConfig,
    build_map,
    plan,
)
from planner.core.config import LevelConfig

BOUNDS = (0, 0, 100, 100)
START, GOAL = (10.0, 50.0), (90.0, 50.0)
BLOCK = shapely.box(40, 20, 60, 80)  # across the straight line, passable round either end
REQUIRED_M = UAVConfig().required_clearance_m


def _at(altitude: AltitudeConfig, **uav) -> UAVConfig:
    return UAVConfig(altitude=altitude, **uav)


def _crosses(points: np.ndarray, footprint: shapely.Geometry) -> bool:
    return shapely.LineString(points).intersects(footprint)


def test_a_shed_lower_than_the_band_is_flown_over_in_a_straight_line():
    city = build_map([Obstacle("shed", BLOCK, top_m=8.0)], bounds=BOUNDS)
    flat = plan(city, START, GOAL)
    result = plan(city, START, GOAL, uav=_at(AltitudeConfig()))
    assert flat.metrics.length_m > 100  # round the block, a wall at every height
    assert result.metrics.length_m == pytest.approx(80.0)  # the straight line
    assert _crosses(result.waypoints, BLOCK)
    # the cheapest level is the band's bottom (20 m): 8 m + 5 m of clearance is below it
    assert result.level.cruise_m == 20.0
    assert result.level.heights_m.tolist() == [0.0, 20.0, 20.0, 0.0]
    climb_s, cruise_s, descent_s = 20 / 3.0, 80 / 4.0, 20 / 1.5
    expected = [0.0, climb_s, climb_s + cruise_s, climb_s + cruise_s + descent_s]
    assert result.times_s.tolist() == pytest.approx(expected)
    assert result.metrics.flight_time_s == pytest.approx(expected[-1])
    assert (result.level.climb_m, result.level.descent_m) == (20.0, 20.0)


def test_a_tower_above_the_band_is_flown_around_as_on_a_flat_map():
    city = build_map([Obstacle("tower", BLOCK, top_m=200.0)], bounds=BOUNDS)
    flat = plan(city, START, GOAL)
    result = plan(city, START, GOAL, uav=_at(AltitudeConfig()))
    horizontal = result.waypoints[1:-1]  # without the vertical legs' ends
    assert np.array_equal(horizontal, flat.waypoints)
    assert shapely.LineString(horizontal).distance(BLOCK) >= REQUIRED_M
    assert result.metrics.min_clearance_m == pytest.approx(flat.metrics.min_clearance_m)


def test_a_zone_with_a_floor_of_60_m_is_flown_under_at_40_m_and_around_at_80_m():
    zone = Obstacle("zone", BLOCK, ObstacleKind.NO_FLY, base_m=60.0)
    city = build_map([zone], bounds=BOUNDS)
    under = plan(city, START, GOAL, uav=_at(AltitudeConfig(min_m=40, max_m=40)))
    around = plan(city, START, GOAL, uav=_at(AltitudeConfig(min_m=80, max_m=80)))
    assert under.metrics.length_m == pytest.approx(80.0) and _crosses(under.waypoints, BLOCK)
    assert under.level.heights_m.max() == 40.0
    assert not _crosses(around.waypoints, BLOCK)
    assert shapely.LineString(around.waypoints).distance(BLOCK) >= REQUIRED_M
    assert around.metrics.length_m > 100


def test_a_preferred_level_in_a_zone_descends_under_it_where_that_is_quicker():
    zone = Obstacle("zone", BLOCK, ObstacleKind.NO_FLY, base_m=60.0)
    city = build_map([zone], bounds=BOUNDS)
    result = plan(city, START, GOAL, uav=_at(AltitudeConfig(min_m=50, cruise_m=80)))
    assert result.level.cruise_m == 50.0  # the band's bottom, under the floor
    assert result.metrics.length_m == pytest.approx(80.0)
    wall = Obstacle("wall", shapely.box(25, 0, 30, 100), top_m=50.0)  # across the whole map
    squeezed = build_map([zone, wall], bounds=BOUNDS)
    result = plan(squeezed, START, GOAL, uav=_at(AltitudeConfig(min_m=50, cruise_m=80)))
    assert result.level.cruise_m == 55.0  # over the wall's top and under the zone's floor
    assert result.metrics.length_m == pytest.approx(80.0)


def test_the_level_with_the_least_weighed_time_is_kept():
    wall = Obstacle("wall", shapely.box(45, 5, 55, 95), top_m=40.0)  # a long detour round it
    city = build_map([wall], bounds=BOUNDS)
    quick = AltitudeConfig(climb_mps=10.0, descent_mps=10.0)
    over = plan(city, START, GOAL, uav=_at(quick))
    assert over.level.cruise_m == 45.0  # its top plus the vertical clearance
    assert over.metrics.flight_time_s == pytest.approx(80 / 4.0 + 2 * 45 / 10.0)
    heavy = PlannerConfig(levels=LevelConfig(climb_weight=10.0))  # climbing ten times dearer
    around = plan(city, START, GOAL, uav=_at(quick), config=heavy)
    assert around.level.cruise_m == 20.0  # the band's bottom: the same wall as at 30 m
    assert shapely.LineString(around.waypoints).distance(wall.geometry) >= REQUIRED_M


def test_a_map_without_heights_plans_the_flat_path_at_the_preferred_level():
    city = build_map([BLOCK], bounds=BOUNDS)
    flat = plan(city, START, GOAL)
    result = plan(city, START, GOAL, uav=_at(AltitudeConfig(min_m=30)))
    assert np.array_equal(result.waypoints[1:-1], flat.waypoints)
    assert result.level.cruise_m == 30.0
    assert result.times_s[1:-1] - result.times_s[1] == pytest.approx(flat.times_s)


def test_without_altitude_heights_are_walls_and_the_plan_is_flat():
    raised = build_map([Obstacle("shed", BLOCK, top_m=8.0)], bounds=BOUNDS)
    walls = build_map([BLOCK], bounds=BOUNDS)
    result = plan(raised, START, GOAL)
    assert result.level is None
    assert np.array_equal(result.waypoints, plan(walls, START, GOAL).waypoints)


def test_an_endpoint_over_a_roof_is_in_the_air_and_one_on_the_ground_there_is_refused():
    city = build_map([Obstacle("shed", BLOCK, top_m=8.0)], bounds=BOUNDS)
    uav = _at(AltitudeConfig())
    roof = plan(city, START, (50.0, 50.0, 15.0), uav=uav)  # 8 m + 5 m below 15 m
    assert roof.waypoints[-1].tolist() == [50.0, 50.0] and roof.level.heights_m[-1] == 15.0
    with pytest.raises(PointInObstacleError, match="'shed'"):
        plan(city, START, (50.0, 50.0), uav=uav)
    with pytest.raises(PointInObstacleError, match="'shed'"):
        plan(city, START, (50.0, 50.0, 10.0), uav=uav)  # within the vertical clearance


def test_a_take_off_beside_a_shed_keeps_the_clearance_from_it_on_the_way_up():
    city = build_map([Obstacle("shed", BLOCK, top_m=8.0)], bounds=BOUNDS)
    with pytest.raises(PointInMarginError, match="vertical leg"):
        plan(city, (39.5, 50.0), GOAL, uav=_at(AltitudeConfig()))
    result = plan(city, (39.5, 50.0, 14.0), GOAL, uav=_at(AltitudeConfig()))  # in the air over it
    assert result.level.heights_m[0] == 14.0


def test_level_maps_are_built_once_per_set_of_obstacles_and_kept_within_a_bound():
    sheds = [
        Obstacle(f"shed{i}", shapely.box(10 * i, 5, 10 * i + 4, 9), top_m=5.0 * i + 1)
        for i in range(1, 9)
    ]
    city = build_map(sheds, bounds=BOUNDS)
    for cruise in (15.0, 20.0, 20.0, 30.0, 40.0, 50.0):
        plan(city, START, GOAL, uav=_at(AltitudeConfig(min_m=cruise, max_m=cruise)))
    assert len(city._sub_maps.keys()) == 4  # five sets of obstacles, four kept
    assert city.nbytes <= city.max_nbytes
    kept = city._sub_maps.keys()
    again = plan(city, START, GOAL, uav=_at(AltitudeConfig(min_m=60, max_m=60)))  # as at 50 m
    assert again.level.cruise_m == 60.0 and sorted(city._sub_maps.keys()) == sorted(kept)
    flat = build_map([BLOCK], bounds=BOUNDS)  # every obstacle reaches every level
    plan(flat, START, GOAL, uav=_at(AltitudeConfig()))
    assert flat._sub_maps.keys() == []
    assert flat.max_nbytes == flat._fixed_nbytes + flat.derived_budget_bytes  # no levels charged


def test_no_more_levels_are_planned_than_the_config_allows():
    sheds = [
        Obstacle(f"shed{i}", shapely.box(10 * i, 45, 10 * i + 4, 55), top_m=3.0 * i + 20)
        for i in range(2, 9)
    ]
    city = build_map(sheds, bounds=BOUNDS)
    one = PlannerConfig(levels=LevelConfig(max_levels=1))
    uav = _at(AltitudeConfig(cruise_m=30))
    result = plan(city, START, GOAL, uav=uav, config=one)
    assert result.level.cruise_m == 30.0 and city._sub_maps.keys() == []  # every shed reaches
    chosen = plan(city, START, GOAL, uav=uav)  # more levels: over some sheds, or lower
    assert chosen.level.cruise_m != 30.0
    assert chosen.metrics.flight_time_s < result.metrics.flight_time_s


def test_a_costly_soft_zone_below_the_band_top_is_flown_just_over():
    # a CONDITIONAL zone up to 40 m across the whole map, dear to fly through: at the preferred
    # 30 m (or the band's bottom, 20 m) the flight pays 50 x 20 m; just over its ceiling (40 m
    # + the 5 m vertical clearance) it flies straight for nothing, a longer climb
    zone = Obstacle("park", shapely.box(40, 0, 60, 100), ObstacleKind.SOFT, top_m=40.0, weight=50.0)
    city = build_map([zone], bounds=BOUNDS)
    result = plan(city, START, GOAL, uav=_at(AltitudeConfig(min_m=20, max_m=80, cruise_m=30)))
    assert result.level.cruise_m == 45.0
    assert result.metrics.length_m == pytest.approx(80.0)
    assert result.metrics.soft_zone_length_m == 0.0
