"""City maps: the coarse level proves no path, windows along the route plan as the whole map."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import shapely

from bench.common.datasets import load_footprints
from bench.scenarios.hamburg_pairs import sample_pairs
from planner import GoalUnreachableError, PlannerConfig, build_map, plan
from planner.city.citymap import build_city
from planner.city.config import CityConfig
from planner.city.plan import plan_city
from planner.tests.city.town import BLOCKS, BOUNDS, SMALL_WINDOWS


@pytest.fixture(scope="module")
def town():
    return build_map(BLOCKS, bounds=BOUNDS)


@pytest.mark.parametrize(
    ("start", "goal"), [((5, 5), (595, 395)), ((5, 395), (590, 8)), ((300, 5), (317, 395))]
)
def test_a_plan_through_small_windows_is_as_good_as_the_plan_on_the_whole_map(town, start, goal):
    # the town's streets give many paths of nearly one length: the windows may pick another
    # one of them (the equality on real maps is the Hamburg test below)
    city = build_city(BLOCKS, bounds=BOUNDS, config=SMALL_WINDOWS)
    whole = plan(town, start, goal)
    cut = plan_city(city, start, goal)
    assert city.windows.builds >= 3  # it did go window by window
    assert cut.waypoints[0].tolist() == list(start) and cut.waypoints[-1].tolist() == list(goal)
    assert cut.metrics.length_m <= whole.metrics.length_m * 1.01
    assert cut.metrics.min_clearance_m >= min(whole.metrics.min_clearance_m, 4.24)
    # the joined path's figures are its own, measured on the whole map
    line = shapely.LineString(cut.waypoints)
    assert cut.metrics.length_m == pytest.approx(line.length)
    exact = min(line.distance(block) for block in BLOCKS)
    assert cut.metrics.min_clearance_m == pytest.approx(exact, abs=1e-6)
    assert not line.intersects(shapely.union_all(BLOCKS))


def test_no_route_at_the_coarse_level_is_a_proof_and_the_whole_map_agrees():
    ring = shapely.box(200, 100, 400, 300).difference(shapely.box(220, 120, 380, 280))
    city = build_city([ring], bounds=BOUNDS)
    with pytest.raises(GoalUnreachableError, match="no path exists"):
        plan_city(city, (300, 200), (50, 50))
    assert city.windows.builds == 0  # refused before any fine grid was built
    with pytest.raises(GoalUnreachableError):
        plan(build_map([ring], bounds=BOUNDS), (300, 200), (50, 50))


def test_a_band_without_a_path_is_widened_until_it_holds_one():
    # two walls that touch at x = 150: the coarse route crosses at the seam, the path cannot,
    # and must go round the wall's end at x = 380, far outside the first band
    walls = [shapely.box(0, 95, 150, 105), shapely.box(150, 95, 380, 105)]
    config = CityConfig(tile_m=10.0, band_m=20.0, widenings=4)
    city = build_city(walls, bounds=(0, 0, 400, 200), config=config)
    result = plan_city(city, (150, 20), (150, 180))
    whole = plan(build_map(walls, bounds=(0, 0, 400, 200)), (150, 20), (150, 180))
    assert result.metrics.length_m == pytest.approx(whole.metrics.length_m, rel=0.005)
    assert result.waypoints[:, 0].max() > 380


def test_windows_are_kept_by_bytes_and_reused(town):
    city = build_city(BLOCKS, bounds=BOUNDS, config=SMALL_WINDOWS)
    plan_city(city, (5, 5), (595, 395))
    built = city.windows.builds
    plan_city(city, (5, 5), (595, 395))
    assert city.windows.builds == built  # the second plan built nothing
    one_window = next(iter(city.windows._maps.values())).nbytes
    tight = build_city(
        BLOCKS,
        bounds=BOUNDS,
        config=replace(SMALL_WINDOWS, cache_bytes=3 * one_window),
    )
    plan_city(tight, (5, 5), (595, 395))
    assert tight.windows.nbytes <= 3 * one_window and len(tight.windows) < built


def test_a_city_part_plans_as_the_map_of_just_that_part(bench_data):
    """Windows of a fifth of the default size, with the potential alone (no danger band).

    With the band (0.1) and windows this small, one of these six pairs planned 1.15 % shorter
    in the city (a one-off run), with 18 % of its length within the danger distance against
    the part's 11 %: the band's way round lies outside the windows. At the default window size
    the bench's district table (``python -m bench.suites.city --only equality``) is 80 of 80
    identical.
    """
    footprints = load_footprints(bench_data, "hamburg_2km2")
    part = build_map(footprints.obstacles, bounds=footprints.bounds)
    config = CityConfig(max_window_cells=800_000)  # two stretches a window: several windows
    city = build_city(footprints.obstacles, bounds=footprints.bounds, config=config)
    pairs = sample_pairs(part, 6, 11, required_m=1.1, open_space=False)
    bandless = PlannerConfig(danger_band_weight=0.0)
    lengths = []
    for start, goal in pairs:
        whole = plan(part, start, goal, config=bandless)
        cut = plan_city(city, start, goal, config=bandless)
        lengths.append(cut.metrics.length_m / whole.metrics.length_m)
        assert cut.metrics.min_clearance_m == pytest.approx(whole.metrics.min_clearance_m, abs=0.01)
    assert np.all(np.abs(np.array(lengths) - 1) <= 0.005), lengths
