"""The least 3D distance from a flown path to extruded obstacles: beside, below or above it."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from planner import AltitudeConfig, Obstacle, ObstacleKind, UAVConfig, build_map, plan
from planner.geometry.clearance3d import Clearance3D, clearance_3d
from planner.geometry.world import World

BOUNDS = (0, 0, 100, 100)
SHED = Obstacle("shed", shapely.box(40, 40, 60, 60), top_m=12.0)  # 12 m high
WALL = Obstacle("wall", shapely.box(40, 80, 60, 90))  # every height
ZONE = Obstacle("zone", shapely.box(0, 0, 30, 100), kind=ObstacleKind.NO_FLY, base_m=60.0)
SOFT = Obstacle("soft", shapely.box(40, 45, 60, 55), kind=ObstacleKind.SOFT, weight=2.0)
EAST = np.array([[35.0, 50.0], [65.0, 50.0]])  # over the shed, 30 m from the wall


def _world(*obstacles: Obstacle) -> World:
    return World.create(obstacles, BOUNDS)


@pytest.mark.parametrize(
    ("height_m", "expected"),
    [
        (20.0, Clearance3D(8.0, "below")),  # 8 m over the roof
        (50.0, Clearance3D(30.0, "beside")),  # the wall, 30 m aside, nearer than the roof
        (12.0, Clearance3D(0.0, "beside")),  # at the roof's height, through the shed
    ],
)
def test_a_level_stretch_is_as_far_as_its_nearest_prism(height_m, expected):
    world = _world(SHED, WALL, SOFT)  # the soft zone is priced, not kept clear of
    assert clearance_3d(world, EAST, np.full(2, height_m)) == expected


def test_under_a_zones_floor_the_nearest_is_above():
    path = np.array([[10.0, 10.0], [20.0, 10.0]])
    found = clearance_3d(_world(ZONE), path, np.array([45.0, 45.0]))
    assert found == Clearance3D(15.0, "above")


def test_a_vertical_leg_and_a_climbing_segment_take_every_height_they_span():
    beside_shed = np.array([[30.0, 50.0], [30.0, 50.0]])  # 10 m west of the shed
    climb = clearance_3d(_world(SHED), beside_shed, np.array([0.0, 30.0]))
    assert climb == Clearance3D(10.0, "beside")  # at 0-12 m it is level with the shed
    over = np.array([[50.0, 50.0], [70.0, 50.0]])  # climbing from over the roof
    assert clearance_3d(_world(SHED), over, np.array([20.0, 40.0])) == Clearance3D(8.0, "below")


def test_nothing_near_is_no_distance():
    assert clearance_3d(_world(), EAST, np.full(2, 20.0)) == Clearance3D(math.inf, None)
    far = np.array([[95.0, 5.0], [99.0, 5.0]])  # past the first reach: searched farther
    assert clearance_3d(_world(WALL), far, np.full(2, 20.0)).distance_m == pytest.approx(
        math.hypot(35.0, 75.0)
    )


def test_a_plan_over_a_shed_reports_the_roof_below():
    city = build_map([SHED], bounds=BOUNDS)
    uav = UAVConfig(altitude=AltitudeConfig())  # band 20-60 m, 5 m of vertical clearance
    result = plan(city, (10.0, 50.0), (90.0, 50.0), uav=uav)
    assert result.level.cruise_m == 20.0  # over the shed in a straight line
    assert (result.metrics.min_clearance_m, result.level.nearest) == (8.0, "below")
    assert result.level.clearance_horizontal_m == math.inf  # nothing reaches 20 m
