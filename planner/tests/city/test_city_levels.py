"""A city plan at a level: the flat plan across the windows, at the level a map of walls takes."""

from __future__ import annotations

import numpy as np
import pytest

from planner import AltitudeConfig, UAVConfig, build_map, plan, plan_city_at_level
from planner.city.citymap import build_city
from planner.city.plan import plan_city
from planner.tests.city.town import BLOCKS, BOUNDS, SMALL_WINDOWS

BANDS = [
    AltitudeConfig(),
    AltitudeConfig(min_m=10.0, max_m=80.0, cruise_m=40.0),
    AltitudeConfig(min_m=30.0, max_m=60.0, cruise_m=30.0, climb_mps=0.5),
]


@pytest.fixture(scope="module")
def maps():
    return build_city(BLOCKS, bounds=BOUNDS, config=SMALL_WINDOWS), build_map(BLOCKS, bounds=BOUNDS)


@pytest.mark.parametrize("altitude", BANDS)
@pytest.mark.parametrize(
    ("start", "goal"), [((5, 5), (595, 395)), ((5, 395, 55.0), (590, 8, 12.0))]
)
def test_a_city_flies_its_flat_plan_at_the_level_the_walls_map_chooses(maps, altitude, start, goal):
    city, walls = maps
    uav = UAVConfig(altitude=altitude)
    flown = plan_city_at_level(city, start, goal, uav=uav)
    flat = plan_city(city, start[:2], goal[:2])
    whole = plan(walls, start, goal, uav=uav)  # the level choice itself, on the same walls
    assert flown.level is not None and whole.level is not None
    assert flown.level.cruise_m == whole.level.cruise_m
    heights = flown.level.heights_m
    z0, z1 = (start[2] if len(start) == 3 else 0.0), (goal[2] if len(goal) == 3 else 0.0)
    assert heights[0] == z0 and heights[-1] == z1 and set(heights[1:-1]) == {flown.level.cruise_m}
    horizontal = flown.path.points[1:-1] if z0 != flown.level.cruise_m else flown.path.points
    assert np.array_equal(np.unique(horizontal, axis=0), np.unique(flat.path.points, axis=0))
    assert flown.metrics.length_m == flat.metrics.length_m
    assert flown.metrics.min_clearance_m == flat.metrics.min_clearance_m
