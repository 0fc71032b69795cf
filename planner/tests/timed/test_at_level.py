"""Plans at a level among moving obstacles: the stretch at the level, the legs and the ground wait.

The map holds one 10 m shed on the line between the ends, flown over at 40 m (the band's
bottom, so the level is 40 m): the climb takes 40 / 3 s, the stretch 80 m / 4 m/s = 20 s, the
descent 40 / 1.5 s. Every plan is checked exactly: the closest approach in closed form
(:func:`planner.moving.separation.closest_approach`) over the part of the flight that meets the
track's band, at every instant.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from planner import AltitudeConfig, NoSafePlanError, Obstacle, Track, UAVConfig, build_map, plan
from planner.core.config import PlannerConfig, TimeAwareConfig
from planner.core.timed_path import TimedPath
from planner.moving.movers import MoverPack
from planner.moving.separation import closest_approach
from planner.moving.vertical import FlightHeights, margin_in_height
from planner.timed import at_level

START, GOAL = (10.0, 50.0), (90.0, 50.0)
CLIMB_S, STRETCH_S, DESCENT_S = 40.0 / 3.0, 20.0, 40.0 / 1.5
UAV = UAVConfig(altitude=AltitudeConfig(min_m=40, max_m=200, cruise_m=40))
REQUIRED = UAV.required_clearance_m


@pytest.fixture(scope="module")
def city():
    shed = Obstacle("shed", shapely.box(45, 40, 55, 60), top_m=10.0)
    return build_map([shed], bounds=(0, 0, 100, 100), resolution=1.0)


def _crossing(z_min_m: float, z_max_m: float) -> Track:
    """Northwards along x = 50 from the climb's end: at y = 50 when the UAV gets there."""
    return Track.constant_velocity(
        "cross", 1.0, CLIMB_S, (50.0, 0.0), (0.0, 5.0), z_min_m=z_min_m, z_max_m=z_max_m
    )


def _depot(hold_s: float = 15.0) -> Track:
    """Over the depot at 20-60 m until ``hold_s``, then off north at 10 m/s."""
    samples = [(0.0, START), (hold_s, START), (hold_s + 5.0, (10.0, 100.0))]
    return Track.from_samples("depot", 2.0, samples, z_min_m=20.0, z_max_m=60.0)


def _level_part(result, low_m: float) -> TimedPath:
    """The flight from when it first reaches ``low_m`` to when it last leaves it (its stretch)."""
    heights, path = result.level.heights_m, result.path
    high = np.flatnonzero(heights >= low_m)
    first, last = int(high[0]), int(high[-1])
    return TimedPath(path.points[first : last + 1], path.times_s[first : last + 1])


def test_a_mover_crossing_the_level_is_avoided_with_the_legs_timed(city):
    without = plan(city, START, GOAL, uav=UAV)
    track = _crossing(20.0, 60.0)
    assert closest_approach(_level_part(without, 40.0), track)[0] < REQUIRED + 1.0  # it meets
    result = plan(city, START, GOAL, uav=UAV, moving_obstacles=[track])
    heights, times = result.level.heights_m, result.path.times_s
    assert result.level.cruise_m == 40.0 and heights[0] == 0.0 and heights[-1] == 0.0
    assert set(heights[1:-1].tolist()) == {40.0}  # one level, over the shed
    assert times[0] == 0.0 and times[1] == pytest.approx(CLIMB_S)  # the climb, timed
    assert times[-1] - times[-2] == pytest.approx(DESCENT_S)  # the descent, timed
    assert np.array_equal(result.path.points[0], result.path.points[1])  # vertical legs
    assert np.array_equal(result.path.points[-1], result.path.points[-2])
    stretch = _level_part(result, 40.0)
    distance, _ = closest_approach(stretch, track)  # every instant at the level, closed form
    assert distance >= REQUIRED + track.radius_m - 1e-6
    assert result.metrics.arrival_s > without.metrics.arrival_s  # it waited or went round
    (met,) = result.metrics.separations
    assert met.obstacle_id == "cross" and met.distance_m == pytest.approx(distance)
    assert result.metrics.min_separation_m == pytest.approx(distance)
    assert result.metrics.min_clearance_m == pytest.approx(without.metrics.min_clearance_m, abs=1.0)
    assert result.level.clearance_horizontal_m == math.inf  # nothing reaches 40 m


def test_a_mover_whose_band_misses_the_flight_is_left_out(city):
    without = plan(city, START, GOAL, uav=UAV)
    for band in ((150.0, 300.0), (46.0, 300.0)):  # over the level by more than 5 m
        result = plan(city, START, GOAL, uav=UAV, moving_obstacles=[_crossing(*band)])
        assert np.array_equal(result.path.points, without.path.points)
        assert np.array_equal(result.path.times_s, without.path.times_s)
        assert np.array_equal(result.level.heights_m, without.level.heights_m)
        assert result.metrics.separations == () and result.metrics.min_separation_m == math.inf
        assert result.metrics.min_clearance_m == without.metrics.min_clearance_m
        assert result.metrics.mean_clearance_m == without.metrics.mean_clearance_m
        assert result.level.clearance_horizontal_m == without.level.clearance_horizontal_m
        assert result.level.nearest == without.level.nearest
    met = plan(city, START, GOAL, uav=UAV, moving_obstacles=[_crossing(30.0, 60.0)])
    assert met.metrics.arrival_s > without.metrics.arrival_s  # 30-60 m meets 40 m: avoided


def test_a_mover_over_the_depot_makes_the_uav_wait_on_the_ground(city):
    depot = _depot()
    result = plan(city, START, GOAL, uav=UAV, moving_obstacles=[depot])
    # it meets the band from 15 m up, 5 s into the climb; the track is 10 m per second past
    # the depot from t = 15 s: 11 s on the ground (1 s steps) is the first wait that keeps it
    times, heights = result.path.times_s, result.level.heights_m
    assert times[:3].tolist() == pytest.approx([0.0, 11.0, 11.0 + CLIMB_S])
    assert heights[:3].tolist() == [0.0, 0.0, 40.0]
    assert np.array_equal(result.path.points[0], result.path.points[2])
    assert result.metrics.wait_s == pytest.approx(11.0)
    assert result.metrics.arrival_s == pytest.approx(11.0 + CLIMB_S + STRETCH_S + DESCENT_S)
    (met,) = result.metrics.separations  # at 15 m, t = 16 s: the track 10 m north of the depot
    assert (met.obstacle_id, met.distance_m, met.time_s) == ("depot", pytest.approx(10.0), 16.0)
    pack = MoverPack.of([depot], REQUIRED)
    for wait_s, keeps in ((10.0, False), (11.0, True)):
        climb = TimedPath([START] * 3, [0.0, wait_s, wait_s + CLIMB_S])
        flight = FlightHeights(climb, np.array([0.0, 0.0, 40.0]))
        assert (margin_in_height(flight, pack, 5.0).margin_m >= 0) is keeps


def test_a_climb_no_wait_clears_is_refused_naming_the_mover(city):
    parked = Track.from_samples("parked", 2.0, [(0.0, START)], z_min_m=20.0, z_max_m=60.0)
    config = PlannerConfig(time_aware=TimeAwareConfig(max_ground_waits=3))
    with pytest.raises(NoSafePlanError) as refused:
        plan(city, START, GOAL, uav=UAV, config=config, moving_obstacles=[parked])
    assert refused.value.obstacle_id == "parked"
    assert "take-off climb" in str(refused.value) and "up to 3 s" in str(refused.value)


def test_a_mover_on_the_start_as_the_uav_departs_is_refused_without_waiting(city, monkeypatch):
    # on the start at every height at t = 0, then off north at 10 m/s: whatever the wait, the
    # UAV is on the ground there at t = 0, so one climb check refuses it, not 121 (up to 120 s)
    samples = [(0.0, START), (5.0, (10.0, 100.0))]
    leaving = Track.from_samples("leaving", 1.0, samples)
    checks = []

    def counted(*args):
        checks.append(args)
        return margin_in_height(*args)

    monkeypatch.setattr(at_level, "margin_in_height", counted)
    with pytest.raises(NoSafePlanError) as refused:
        plan(city, START, GOAL, uav=UAV, moving_obstacles=[leaving])
    assert len(checks) == 1
    assert (refused.value.obstacle_id, refused.value.time_s) == ("leaving", 0.0)
    assert "still on the ground (a wait of 0 s), so no wait keeps it" in str(refused.value)


def test_a_mover_over_the_goal_during_the_descent_delays_the_take_off(city):
    # over the goal at 0-30 m until 5 s into the descent (t = 38.3 s), then off north at 10 m/s:
    # the descent meets its band from 35 m down, 3.3 s in; 2 s on the ground (1 s steps) clear it
    leave_s = CLIMB_S + STRETCH_S + 5.0
    samples = [(0.0, GOAL), (leave_s, GOAL), (leave_s + 5.0, (90.0, 100.0))]
    landing = Track.from_samples("landing", 1.0, samples, z_max_m=30.0)
    result = plan(city, START, GOAL, uav=UAV, moving_obstacles=[landing])
    times, heights = result.path.times_s, result.level.heights_m
    assert times[:3].tolist() == pytest.approx([0.0, 2.0, 2.0 + CLIMB_S])
    assert heights.tolist() == [0.0, 0.0, 40.0, 40.0, 0.0] and result.metrics.wait_s == 2.0
    into_band_s = times[-2] + 5.0 / 1.5  # 35 m, on the way down
    part = TimedPath([GOAL, GOAL], [into_band_s, times[-1]])  # the descent in its band
    distance, when = closest_approach(part, landing)
    assert distance >= REQUIRED + landing.radius_m - 1e-6
    (met,) = result.metrics.separations
    assert (met.distance_m, met.time_s) == (pytest.approx(distance), pytest.approx(when))
