"""Time-aware plans on a city map: window by window among movers, the times kept across cuts."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from planner import BeyondHorizonError, NoSafePlanError, Track, build_map, plan
from planner.city.citymap import build_city
from planner.city.config import CityConfig
from planner.city.plan import plan_city, window_for
from planner.city.stitching import Request
from planner.city.timed_legs import timed_cut
from planner.core.config import PlannerConfig, TimeAwareConfig
from planner.core.deadline import Deadline
from planner.core.timed_path import TimedPath
from planner.core.types import Bounds, Metrics, PlanResult, PlanStatus
from planner.core.vehicle import UAVConfig
from planner.tests.city.town import BLOCKS, BOUNDS, SMALL_WINDOWS

START, GOAL = (5.0, 5.0), (595.0, 395.0)
UAV = UAVConfig()
MOVER_RADIUS_M = 2.0


def closest_to_linear_mover(path: TimedPath, start: np.ndarray, velocity: np.ndarray) -> float:
    """The closest the path comes to a mover at ``start + velocity * t``, at every t >= 0.

    Both move linearly between the path's times, so each piece's closest approach is in closed
    form; after its end the path holds its last point while the mover goes on.
    """
    times, points = path.times_s, path.points
    best = math.inf
    for k in range(len(times) - 1):
        a = points[k] - (start + velocity * times[k])
        b = points[k + 1] - (start + velocity * times[k + 1])
        best = min(best, _nearest_on(a, b - a, upper=1.0))
    held = points[-1] - (start + velocity * times[-1])
    return min(best, _nearest_on(held, -velocity, upper=math.inf))


def _nearest_on(offset: np.ndarray, step: np.ndarray, upper: float) -> float:
    """The smallest |offset + s step| for s in [0, upper]."""
    squared = float(step @ step)
    s = 0.0 if squared == 0 else min(max(-float(offset @ step) / squared, 0.0), upper)
    return float(np.hypot(*(offset + s * step)))


def crossing_mover(planned: PlanResult, share: float) -> tuple[Track, np.ndarray, np.ndarray]:
    """A mover that is where the plan is at ``share`` of its flight, at that time."""
    when = share * planned.path.end_s
    velocity = np.array([3.0, -3.0])
    start = planned.path.position_at(when) - velocity * when
    track = Track.constant_velocity("crossing", MOVER_RADIUS_M, 0.0, start, velocity)
    return track, start, velocity


def test_a_long_flight_keeps_its_separation_from_a_mover_in_a_later_window():
    # where the time-aware plan flies with a mover that never comes near: the mover that
    # matters crosses that plan where it is at 70 % of its flight, many windows on
    far = Track.from_samples("far", 1.0, [(0.0, (-5000.0, -5000.0))])
    unhindered = plan_city(
        build_city(BLOCKS, bounds=BOUNDS, config=SMALL_WINDOWS), START, GOAL, moving_obstacles=[far]
    )
    mover, mover_start, velocity = crossing_mover(unhindered, 0.7)
    required = UAV.required_clearance_m + MOVER_RADIUS_M
    assert closest_to_linear_mover(unhindered.path, mover_start, velocity) < required
    city = build_city(BLOCKS, bounds=BOUNDS, config=SMALL_WINDOWS)
    assert window_for(city, [(START, GOAL)], Deadline.never()) is None  # past one window
    timed = plan_city(city, START, GOAL, uav=UAV, moving_obstacles=[mover])
    assert city.windows.builds >= 3  # it went window by window
    assert timed.reached
    assert timed.waypoints[0].tolist() == list(START) and timed.waypoints[-1].tolist() == list(GOAL)
    # the separation, by this test's own closest approach, at every time
    assert closest_to_linear_mover(timed.path, mover_start, velocity) >= required - 1e-6
    # times continuous across the cuts: from 0, never back, no piece faster than the vehicle
    times, points = timed.path.times_s, timed.path.points
    steps = np.hypot(*np.diff(points, axis=0).T)
    assert times[0] == 0.0 and np.all(np.diff(times) >= 0)
    assert np.all(steps <= UAV.speed_mps * np.diff(times) + 1e-6)
    # the figures are the joined path's own
    line = shapely.LineString(points)
    assert timed.metrics.length_m == pytest.approx(line.length)
    assert not line.intersects(shapely.union_all(BLOCKS))
    assert timed.metrics.min_clearance_m >= UAV.required_clearance_m
    assert timed.metrics.arrival_s == pytest.approx(times[-1])
    assert timed.metrics.wait_s == pytest.approx(timed.path.wait_s)
    [separation] = timed.metrics.separations
    exact = closest_to_linear_mover(timed.path, mover_start, velocity)
    assert separation.distance_m == pytest.approx(exact, abs=1e-6)


def test_the_horizon_bounds_the_whole_flight_and_its_error_is_on_the_flights_clock():
    # the crossing takes about 200 s at 4 m/s; each window's leg alone takes far less
    far = Track.from_samples("far", 1.0, [(0.0, (-5000.0, -5000.0))])
    city = build_city(BLOCKS, bounds=BOUNDS, config=SMALL_WINDOWS)
    config = PlannerConfig(time_aware=TimeAwareConfig(horizon_s=150.0))
    with pytest.raises(BeyondHorizonError) as refused:
        plan_city(city, START, GOAL, config=config, moving_obstacles=[far])
    assert refused.value.horizon_s == 150.0 and refused.value.arrival_s > 150.0
    assert plan_city(city, START, GOAL, moving_obstacles=[far]).metrics.arrival_s > 150.0


def test_no_safe_plan_in_a_later_window_says_when_on_the_flights_clock():
    parked = Track.from_samples("parked", MOVER_RADIUS_M, [(0.0, GOAL)])  # on the goal, for good
    city = build_city(BLOCKS, bounds=BOUNDS, config=SMALL_WINDOWS)
    with pytest.raises(NoSafePlanError) as refused:
        plan_city(city, START, GOAL, moving_obstacles=[parked])
    assert refused.value.obstacle_id == "parked"
    # no flight at 4 m/s comes within 3.1 m of the goal sooner than this
    earliest_s = (math.dist(START, GOAL) - UAV.required_clearance_m - MOVER_RADIUS_M) / 4.0
    assert refused.value.time_s is not None and refused.value.time_s >= earliest_s


def test_a_flight_that_one_window_holds_is_the_plan_on_that_window():
    city = build_city(BLOCKS, bounds=BOUNDS, config=CityConfig(tile_m=50.0, band_m=40.0))
    start, goal = (5.0, 5.0), (137.0, 92.0)
    mover = Track.constant_velocity("m", 1.0, 0.0, (100.0, 0.0), (0.0, 2.0))
    window = window_for(city, [(start, goal)], Deadline.never())
    assert window is not None
    alone = plan(window, start, goal, moving_obstacles=[mover])
    on_city = plan_city(city, start, goal, moving_obstacles=[mover])
    assert on_city.waypoints.tolist() == alone.waypoints.tolist()
    assert on_city.times_s.tolist() == alone.times_s.tolist()


def test_a_cut_keeps_the_times_and_the_wait_at_its_vertex():
    # a block by x = 70: the vertices at x = 40 have the widest margin, the first is the cut
    submap = build_map([shapely.box(65, 0, 75, 5)], bounds=(0, 0, 100, 20))
    points = [[5.0, 10.0], [40.0, 10.0], [40.0, 10.0], [70.0, 10.0], [95.0, 10.0]]
    times = [100.0, 108.75, 120.0, 127.5, 133.75]  # on the flight's clock, a wait at x = 40
    metrics = Metrics(90.0, math.inf, math.inf, 5, 0.0, 22.5, 1.0, 10)
    result = PlanResult(TimedPath(points, times), metrics, PlanStatus.REACHED, "astar_apf")
    request = Request(UAV, PlannerConfig(), Deadline.never())
    kept = timed_cut(result, np.array([38.0, 10.0]), submap, Bounds(30, 0, 100, 20), request)
    assert kept.path.points.tolist() == points[:3]
    assert kept.path.times_s.tolist() == times[:3]
    assert kept.metrics.wait_s == pytest.approx(11.25)
    assert kept.metrics.arrival_s == 120.0
    assert kept.metrics.length_m == pytest.approx(35.0)
