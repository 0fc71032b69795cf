"""Zones that hold at times or without an authorisation: which hold, their maps, met in time."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import shapely

from planner import (
    ActivePeriod,
    AltitudeConfig,
    Obstacle,
    ObstacleKind,
    PlannerConfig,
    Track,
    UAVConfig,
    ZoneTerms,
    build_map,
    plan,
)
from planner.core.config import TimeAwareConfig
from planner.core.timed_path import TimedPath
from planner.core.types import Metrics, PlanResult, PlanStatus
from planner.problem.subsets import subset_key
from planner.problem.zone_times import ZoneClearance, zones_met

BOUNDS = (0, 0, 100, 100)
START, GOAL = (10.0, 50.0), (90.0, 50.0)
BLOCK = shapely.box(40, 20, 60, 80)  # across the straight line, passable round either end
REQUIRED_M = UAVConfig().required_clearance_m
NOW = 1_800_000_000.0  # a departure, UNIX seconds


def _zone(*periods: ActivePeriod, geometry=BLOCK, **fields) -> Obstacle:
    return Obstacle("zone", geometry, ObstacleKind.NO_FLY, active=periods, **fields)


def _straight(result) -> bool:
    return result.metrics.length_m == pytest.approx(80.0)


def _around(result) -> bool:
    line = shapely.LineString(result.waypoints)
    return not line.intersects(BLOCK) and line.distance(BLOCK) >= REQUIRED_M


def test_a_zone_active_only_after_the_horizon_is_left_out_and_one_within_it_holds():
    later = ActivePeriod(NOW + 7200.0, NOW + 9000.0)  # two hours on; the horizon is one
    city = build_map([_zone(later)], bounds=BOUNDS)
    assert _straight(plan(city, START, GOAL, zones=ZoneTerms(NOW)))
    assert city._sub_maps.keys() == [subset_key(np.array([False]))]  # left out: its map
    assert _around(plan(city, START, GOAL))  # no terms: every zone holds at every time
    # within the horizon it holds, and the flight meets it while it does (t = 7 to 13 s)
    assert _around(plan(city, START, GOAL, zones=ZoneTerms(NOW + 7195.0)))
    long_horizon = PlannerConfig(time_aware=TimeAwareConfig(horizon_s=8000.0))
    assert _straight(plan(city, START, GOAL, zones=ZoneTerms(NOW), config=long_horizon))


def test_a_zone_that_holds_while_the_flight_is_there_is_avoided():
    always = ActivePeriod(0.0, 3600.0, after_departure=True)
    city = build_map([_zone(always)], bounds=BOUNDS)
    result = plan(city, START, GOAL, zones=ZoneTerms(NOW))
    assert _around(result) and result.metrics.length_m > 100


def test_a_zone_is_crossed_before_it_opens_and_avoided_while_it_holds():
    # At 4 m/s from x = 10 the UAV is within 1.1 m of the zone from t = 7.2 s to t = 12.8 s.
    for opens_s, crossed in ((30.0, True), (12.0, False), (13.0, True), (5.0, False)):
        period = ActivePeriod(opens_s, 90.0, after_departure=True)
        city = build_map([_zone(period)], bounds=BOUNDS)
        result = plan(city, START, GOAL, zones=ZoneTerms(NOW))
        assert _straight(result) is crossed, opens_s
        assert crossed or _clear_during(result, opens_s, 90.0), opens_s


def _clear_during(result, start_s: float, end_s: float) -> bool:
    """Whether the path keeps the clearance from the block from ``start_s`` to ``end_s``.

    Sampled (400 points a segment, 5 cm slack). It may pass near it at other times (the
    time-aware plan cuts its corner where it may).
    """
    points, times = result.path.points, result.path.times_s
    for i in range(len(points) - 1):
        for s in np.linspace(0.0, 1.0, 400):
            t = times[i] + s * (times[i + 1] - times[i])
            xy = shapely.Point(points[i] + s * (points[i + 1] - points[i]))
            holds = start_s - 0.05 <= t <= end_s + 0.05
            if holds and xy.distance(BLOCK) < REQUIRED_M - 0.05:
                return False
    return True


def test_a_zone_is_crossed_after_it_closes_on_the_unix_clock():
    period = ActivePeriod(NOW - 60.0, NOW + 5.0)  # closes 5 s after departure
    city = build_map([_zone(period)], bounds=BOUNDS)
    assert _straight(plan(city, START, GOAL, zones=ZoneTerms(NOW)))
    still = plan(city, START, GOAL, zones=ZoneTerms(NOW - 10.0))  # holds until t = 15 s
    assert not _straight(still) and _clear_during(still, 0.0, 15.0)


def test_a_zone_needing_an_authorisation_holds_unless_the_flight_names_it():
    city = build_map(
        [Obstacle("r1", BLOCK, ObstacleKind.NO_FLY, authorization="R1")], bounds=BOUNDS
    )
    assert _around(plan(city, START, GOAL, zones=ZoneTerms(NOW)))
    authorised = ZoneTerms(NOW, frozenset({"R1"}))
    assert _straight(plan(city, START, GOAL, zones=authorised))
    assert _around(plan(city, START, GOAL, zones=ZoneTerms(NOW, frozenset({"R2"}))))


def test_the_maps_of_the_zones_that_hold_are_kept_by_their_set():
    north = _zone(ActivePeriod(NOW, NOW + 60.0), geometry=shapely.box(40, 60, 60, 80))
    south = _zone(ActivePeriod(NOW + 5000.0, NOW + 6000.0), geometry=shapely.box(40, 20, 60, 40))
    city = build_map(
        [dataclasses.replace(north, id="north"), dataclasses.replace(south, id="s")], bounds=BOUNDS
    )
    early = plan(city, (10.0, 70.0), (90.0, 70.0), zones=ZoneTerms(NOW))  # north holds
    late = plan(city, (10.0, 30.0), (90.0, 30.0), zones=ZoneTerms(NOW + 4995.0))  # south
    assert early.metrics.length_m > 81.0 and late.metrics.length_m > 81.0
    north_passed = plan(city, (10.0, 70.0), (90.0, 70.0), zones=ZoneTerms(NOW + 4995.0))
    assert north_passed.metrics.length_m == pytest.approx(80.0)
    north_only, south_only = np.array([True, False]), np.array([False, True])
    keys = city._sub_maps.keys()
    assert subset_key(north_only) in keys and subset_key(south_only) in keys
    assert subset_key(np.array([False, False])) in keys  # the first trial: no timed zone
    maps = [city.sub_map(subset_key(mask), lambda: None) for mask in (north_only, south_only)]
    assert [[o.id for o in m.world.obstacles] for m in maps] == [["north"], ["s"]]
    assert city.nbytes <= city.max_nbytes


def test_a_map_without_periods_plans_exactly_as_without_terms():
    city = build_map(
        [Obstacle("zone", BLOCK, ObstacleKind.NO_FLY), shapely.box(20, 0, 25, 30)], bounds=BOUNDS
    )
    for uav in (UAVConfig(), UAVConfig(altitude=AltitudeConfig())):
        plain = plan(city, START, GOAL, uav=uav)
        termed = plan(city, START, GOAL, uav=uav, zones=ZoneTerms(NOW, frozenset({"zone"})))
        assert np.array_equal(plain.path.points, termed.path.points)
        assert np.array_equal(plain.path.times_s, termed.path.times_s)
        assert dataclasses.replace(plain.metrics, planning_ms=0) == dataclasses.replace(
            termed.metrics, planning_ms=0
        )
    assert city._sub_maps.keys() == []


def test_a_zone_floor_counts_in_time_at_a_level():
    period = ActivePeriod(0.0, 3600.0, after_departure=True)
    city = build_map([_zone(period, base_m=60.0)], bounds=BOUNDS)
    under = plan(
        city,
        START,
        GOAL,
        uav=UAVConfig(altitude=AltitudeConfig(min_m=40, max_m=40)),
        zones=ZoneTerms(NOW),
    )
    over = plan(
        city,
        START,
        GOAL,
        uav=UAVConfig(altitude=AltitudeConfig(min_m=80, max_m=80)),
        zones=ZoneTerms(NOW),
    )
    assert _straight(under) and under.level.cruise_m == 40.0
    assert _around(over) and over.level.cruise_m == 80.0


def _result(points, times, heights=None) -> PlanResult:
    metrics = Metrics(0.0, 0.0, 0.0, len(points), 0.0, 0.0, 0.0, 0)
    result = PlanResult(TimedPath(points, times), metrics, PlanStatus.REACHED, "astar")
    if heights is None:
        return result
    from planner.core.types import FlightLevel

    level = FlightLevel(max(heights), np.asarray(heights, dtype=float), 0.0, 0.0, 0.0)
    return dataclasses.replace(result, level=level)


def test_zones_met_are_those_the_path_comes_near_while_they_hold():
    square = shapely.box(10, 1, 20, 11)  # 1 m north of a path along y = 0
    zone = _zone(ActivePeriod(12.0, 14.0, after_departure=True), geometry=square)
    world = build_map([zone], bounds=(0, -5, 30, 15)).world
    terms, clearance = ZoneTerms(NOW), ZoneClearance(1.1, 5.0)
    passing = _result([[0.0, 0.0], [30.0, 0.0]], [0.0, 30.0])  # beside it from t = 10 to 20
    assert zones_met(world, passing, np.array([0]), terms, clearance) == [0]
    assert zones_met(world, passing, np.array([0]), terms, ZoneClearance(0.9, 5.0)) == []
    early = _result([[0.0, 0.0], [30.0, 0.0]], [0.0, 3.0])  # past it by t = 2
    assert zones_met(world, early, np.array([0]), terms, clearance) == []
    # at a level: under a zone from 60 m, 5 m of vertical clearance
    raised = dataclasses.replace(zone, base_m=60.0)
    world = build_map([raised], bounds=(0, -5, 30, 15)).world
    low = _result([[0.0, 0.0], [0.0, 0.0], [30.0, 0.0]], [0.0, 1.0, 31.0], [0.0, 50.0, 50.0])
    high = _result([[0.0, 0.0], [0.0, 0.0], [30.0, 0.0]], [0.0, 1.0, 31.0], [0.0, 56.0, 56.0])
    assert zones_met(world, low, np.array([0]), terms, clearance) == []
    assert zones_met(world, high, np.array([0]), terms, clearance) == [0]


def test_a_time_aware_plan_meets_zones_in_time_as_well():
    far = Track.constant_velocity("far", 0.5, 0.0, (95.0, 5.0), (0.0, 0.0))  # never in the way
    for opens_s, crossed in ((30.0, True), (5.0, False)):
        city = build_map([_zone(ActivePeriod(opens_s, 90.0, after_departure=True))], bounds=BOUNDS)
        result = plan(city, START, GOAL, zones=ZoneTerms(NOW), moving_obstacles=[far])
        assert result.metrics.separations  # planned among the movers
        assert _straight(result) is crossed, opens_s
        assert crossed or _clear_during(result, opens_s, 90.0), opens_s
