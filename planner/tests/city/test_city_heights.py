"""A city with heights: a plan at a level flies over what is below it and round what reaches it."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import shapely
from shapely.affinity import translate

from bench.scenarios.hamburg_pairs import sample_pairs
from bench.suites.heights import raised_obstacles
from planner import (
    AltitudeConfig,
    PlannerConfig,
    UAVConfig,
    build_map,
    plan,
    plan_city_at_level,
)
from planner.city.citymap import build_city
from planner.city.config import CityConfig
from planner.city.plan import plan_city
from planner.core.deadline import Deadline
from planner.core.errors import PointInObstacleError
from planner.tests.city.town import (
    BLOCKS,
    BOUNDS,
    HIGH_ZONE,
    RAISED,
    RAISED_BOUNDS,
    SHED,
    SMALL_WINDOWS,
    TOWER,
)

START, GOAL = (10.0, 100.0), (590.0, 100.0)
REQUIRED_M = UAVConfig().required_clearance_m


def _at(level_m: float) -> UAVConfig:
    return UAVConfig(altitude=AltitudeConfig(min_m=level_m, max_m=level_m))


@pytest.fixture
def town():
    """The raised town in windows of at most 40,000 cells: a crossing takes several."""
    return build_city(RAISED, bounds=RAISED_BOUNDS, config=SMALL_WINDOWS)


def test_above_the_shed_it_flies_over_the_shed_and_round_the_tower(town):
    flown = plan_city_at_level(town, START, GOAL, uav=_at(30.0))
    assert town.windows.builds >= 3  # window by window
    line = shapely.LineString(flown.path.points)
    assert line.intersects(SHED.geometry)  # 8 m + 5 m below 30 m: over it
    assert line.intersects(HIGH_ZONE.geometry)  # from 40 m: 30 m + 5 m passes under it
    assert line.distance(TOWER.geometry) >= REQUIRED_M
    assert flown.level is not None and flown.level.cruise_m == 30.0
    assert flown.level.heights_m.tolist() == [0.0] + [30.0] * (len(line.coords) - 2) + [0.0]
    assert flown.level.clearance_horizontal_m == pytest.approx(line.distance(TOWER.geometry))
    # in 3D: the tower beside, the zone's floor 10 m above, the shed's roof 22 m below
    beside = line.distance(TOWER.geometry)
    assert flown.metrics.min_clearance_m == pytest.approx(min(beside, 10.0))
    assert flown.level.nearest == ("beside" if beside < 10.0 else "above")


def test_at_the_bands_bottom_below_the_shed_it_goes_round_both(town):
    flown = plan_city_at_level(town, START, GOAL, uav=_at(10.0))
    line = shapely.LineString(flown.path.points)
    assert line.distance(SHED.geometry) >= REQUIRED_M  # 8 m + 5 m reaches 10 m
    assert line.distance(TOWER.geometry) >= REQUIRED_M
    assert line.intersects(HIGH_ZONE.geometry)
    shed_m, tower_m = line.distance(SHED.geometry), line.distance(TOWER.geometry)
    assert flown.level is not None
    assert flown.level.clearance_horizontal_m == pytest.approx(min(shed_m, tower_m))
    # in 3D the shed's roof edge is 2 m below the level: nearer across and down
    assert flown.metrics.min_clearance_m == pytest.approx(min(math.hypot(shed_m, 2.0), tower_m))
    over = plan_city_at_level(town, START, GOAL, uav=_at(30.0))
    assert flown.metrics.length_m > over.metrics.length_m + 10  # round the shed's 160 m


def test_over_the_zones_floor_it_goes_round_the_zone(town):
    flown = plan_city_at_level(town, START, GOAL, uav=_at(50.0))
    line = shapely.LineString(flown.path.points)
    assert line.distance(HIGH_ZONE.geometry) >= REQUIRED_M
    assert line.intersects(SHED.geometry)


def test_the_level_just_over_the_shed_is_chosen_where_it_costs_least(town):
    # preferred 10 m: round the shed; 13 m (its top and the vertical clearance, near the
    # straight line) costs 3 m more of climb and descent (3 s) and saves the way round
    band = AltitudeConfig(min_m=10.0, max_m=60.0, cruise_m=10.0)
    flown = plan_city_at_level(town, START, GOAL, uav=UAVConfig(altitude=band))
    assert flown.level is not None and flown.level.cruise_m == 13.0
    assert shapely.LineString(flown.path.points).intersects(SHED.geometry)
    assert flown.metrics.min_clearance_m == pytest.approx(5.0) and flown.level.nearest == "below"


class _NothingLeft(Deadline):
    """A deadline that never expires but says no time is left: a second level would miss it."""

    def remaining_s(self) -> float:
        return 0.0


def test_once_a_plan_is_kept_no_level_is_tried_that_the_deadline_would_cut(town):
    band = UAVConfig(altitude=AltitudeConfig(min_m=10.0, max_m=60.0, cruise_m=10.0))
    kept = plan_city_at_level(town, START, GOAL, uav=band, deadline=_NothingLeft())
    assert kept.level is not None and kept.level.cruise_m == 10.0  # 13 m is not planned
    free = plan_city_at_level(town, START, GOAL, uav=band, deadline=Deadline.never())
    assert free.level is not None and free.level.cruise_m == 13.0


def _part_and_city():
    """The raised town as the western part of a city twice as long (its copy 600 m east)."""
    east = [replace(o, id=f"{o.id}-east", geometry=translate(o.geometry, 600.0)) for o in RAISED]
    city = build_city([*RAISED, *east], bounds=(0.0, 0.0, 1200.0, 200.0))
    return build_map(RAISED, bounds=RAISED_BOUNDS), city


@pytest.mark.parametrize(
    "altitude",
    [
        AltitudeConfig(min_m=30.0, max_m=30.0),
        AltitudeConfig(min_m=10.0, max_m=10.0),
        AltitudeConfig(min_m=50.0, max_m=50.0),
        AltitudeConfig(min_m=10.0, max_m=60.0, cruise_m=10.0),
        AltitudeConfig(),
    ],
)
def test_a_city_plan_at_a_level_on_a_part_equals_the_parts_map(altitude):
    part, city = _part_and_city()
    uav = UAVConfig(altitude=altitude)
    on_city = plan_city_at_level(city, START, GOAL, uav=uav)
    alone = plan(part, START, GOAL, uav=uav)
    assert on_city.level is not None and alone.level is not None
    assert on_city.level.cruise_m == alone.level.cruise_m
    assert on_city.metrics.length_m == pytest.approx(alone.metrics.length_m, rel=0.005)
    for figure in ("min_clearance_m", "mean_clearance_m", "danger_share"):  # in 3D
        assert getattr(on_city.metrics, figure) == pytest.approx(
            getattr(alone.metrics, figure), abs=0.01
        )
    horizontal = (on_city.level.clearance_horizontal_m, alone.level.clearance_horizontal_m)
    assert horizontal[0] == pytest.approx(horizontal[1], abs=0.01)
    assert on_city.level.nearest == alone.level.nearest


def test_a_levels_windows_and_coarse_level_are_kept_under_its_set_of_obstacles(town):
    plan_city_at_level(town, START, GOAL, uav=_at(30.0))
    builds, sets = town.windows.builds, len(town.coarse_sets)
    assert sets == 1  # the coarse level of the tower alone
    plan_city_at_level(town, START, GOAL, uav=_at(33.0))  # the same obstacles reach 33 m
    assert (town.windows.builds, len(town.coarse_sets)) == (builds, sets)
    plan_city_at_level(town, START, GOAL, uav=_at(10.0))  # the shed too: its own
    assert town.windows.builds > builds and len(town.coarse_sets) == 2


def test_a_city_without_heights_builds_the_windows_it_builds_flat():
    at_level, flat = (build_city(BLOCKS, bounds=BOUNDS, config=SMALL_WINDOWS) for _ in range(2))
    plan_city_at_level(at_level, (5, 5), (595, 395), uav=_at(30.0))
    plan_city(flat, (5, 5), (595, 395))
    assert not at_level.has_heights and not at_level.coarse_sets
    assert at_level.windows.builds == flat.windows.builds
    assert at_level.windows.nbytes == flat.windows.nbytes


def test_the_vertical_legs_are_checked_against_what_the_ends_stand_in(town):
    on_roof = plan_city_at_level(town, START, (200.0, 100.0, 14.0), uav=_at(30.0))
    assert on_roof.level is not None and on_roof.level.heights_m[-2:].tolist() == [30.0, 14.0]
    assert np.array_equal(on_roof.path.points[-1], [200.0, 100.0])
    for goal in [(200.0, 100.0), (200.0, 100.0, 12.0)]:  # in the shed, or within 5 m of its roof
        with pytest.raises(PointInObstacleError, match="shed"):
            plan_city_at_level(town, START, goal, uav=_at(30.0))


def test_a_hamburg_city_with_heights_plans_a_level_as_the_map_of_that_part(bench_data):
    """hamburg_1km2 with heights from building:levels (3 m a level; no tag: without end) at 20 m.

    Windows of 400,000 cells, the potential alone (no danger band), as the flat test of a city
    part (test_city.py) plans; 234 of the 1,098 buildings reach 20 m. Five of these six pairs
    plan as the part's map does (length and clearance); on one the city's plan is shorter,
    nearer a building that reaches: the part's search, weighed by the potential over the
    whole map, takes a longer way through open space (its ``astar_smooth`` takes the short
    way), where the windows follow the coarse route's.
    So: never longer by more than 0.5 %, the clearance kept, equal where the length is.
    """
    raised, footprints = raised_obstacles(bench_data, math.inf)
    part = build_map(raised, bounds=footprints.bounds)
    config = CityConfig(max_window_cells=800_000)
    city = build_city(raised, bounds=part.world.bounds, config=config)
    reaching = [o.geometry for o in raised if o.top_m + 5.0 > 20.0]
    assert (len(reaching), len(raised)) == (234, 1098)
    bandless = PlannerConfig(danger_band_weight=0.0)
    uav = _at(20.0)
    equal = 0
    for start, goal in sample_pairs(part, 6, 11, required_m=REQUIRED_M, open_space=False):
        alone = plan(part, start, goal, uav=uav, config=bandless)
        on_city = plan_city_at_level(city, start, goal, uav=uav, config=bandless)
        ratio = on_city.metrics.length_m / alone.metrics.length_m
        assert ratio <= 1.005
        line = shapely.LineString(on_city.path.points)
        exact = min(line.distance(geometry) for geometry in reaching)
        assert on_city.level is not None
        assert on_city.level.clearance_horizontal_m == pytest.approx(exact, abs=1e-6)
        assert on_city.metrics.min_clearance_m >= REQUIRED_M  # in 3D, no nearer than across
        assert exact >= REQUIRED_M
        if abs(ratio - 1) <= 0.005:
            equal += 1
            clearance_m = alone.metrics.min_clearance_m
            assert on_city.metrics.min_clearance_m == pytest.approx(clearance_m, abs=0.01)
    assert equal == 5
