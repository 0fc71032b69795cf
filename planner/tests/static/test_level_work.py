"""The work a plan at a level does: each level routed, only the kept one measured; levels near."""

from __future__ import annotations

import numpy as np
import shapely

from planner import AltitudeConfig, Obstacle, PlannerConfig, UAVConfig, build_map, plan
from planner.core.deadline import Deadline
from planner.planning import _static_route
from planner.planning import measured as measured_plan
from planner.problem.route import RawPlan
from planner.static.levels import LevelPlanner, LevelRequest, plan_at_levels
from planner.static.near_levels import levels_near

BOUNDS = (0, 0, 100, 100)
START, GOAL = (10.0, 50.0), (90.0, 50.0)
BAND = AltitudeConfig(min_m=20.0, max_m=60.0)


def _sheds() -> list[Obstacle]:
    """Sheds across the straight line, each a little taller: each roof is a level to try."""
    return [
        Obstacle(f"shed{i}", shapely.box(10 * i, 40, 10 * i + 4, 60), top_m=3.0 * i + 18)
        for i in range(2, 8)
    ]


def test_every_level_is_routed_but_only_the_kept_plan_is_measured():
    city = build_map(_sheds(), bounds=BOUNDS)
    uav = UAVConfig(altitude=BAND)
    routed: list[RawPlan] = []
    measured: list[RawPlan] = []

    def route(problem):
        routed.append(_static_route(problem))
        return routed[-1]

    def measure(problem, raw):
        measured.append(raw)
        return measured_plan(problem, raw, 0.0)

    request = LevelRequest(city, START, GOAL, uav, PlannerConfig(), Deadline.never())
    result = plan_at_levels(request, LevelPlanner(route, measure))
    assert len(routed) >= 2 and len(measured) == 1  # two levels or more planned, one measured
    facade = plan(city, START, GOAL, uav=uav)  # the oracle: the same choice through plan()
    assert np.array_equal(result.waypoints, facade.waypoints)
    assert np.array_equal(result.level.heights_m, facade.level.heights_m)
    assert result.metrics.length_m == facade.metrics.length_m
    assert result.metrics.min_clearance_m == facade.metrics.min_clearance_m


def test_the_levels_near_a_slanting_path_are_those_of_every_obstacle_within_reach():
    # a long slanting path past many sheds of distinct roofs: the segments' queries must find
    # what one distance from the whole line finds (shapely, obstacle by obstacle)
    sheds = [
        Obstacle(
            f"s{r}{c}",
            shapely.box(10 * c + 2, 10 * r + 2, 10 * c + 5, 10 * r + 5),
            top_m=20.0 + r + 0.25 * c,
        )
        for r in range(10)
        for c in range(10)
    ]
    world = build_map(sheds, bounds=BOUNDS).world
    path = np.array([[1.0, 1.0], [30.0, 12.0], [55.0, 60.0], [98.0, 97.0]])
    near_m, band = 6.0, AltitudeConfig(min_m=20.0, max_m=60.0)
    line = shapely.LineString(path)
    expected = {
        shed.top_m + band.vertical_clearance_m
        for shed in sheds
        if shapely.distance(line, shed.geometry) <= near_m
        and shed.top_m + band.vertical_clearance_m <= band.max_m
    } | {band.min_m}
    found = levels_near(world, path, band, near_m)
    assert 10 < len(found) < len(sheds)  # some sheds near, not all
    assert found == expected
