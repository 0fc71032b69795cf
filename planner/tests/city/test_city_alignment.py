"""A city's windows group their cells in blocks where a map of the whole district does."""

from __future__ import annotations

import pytest

from bench.common.datasets import load_footprints
from bench.scenarios.hamburg_pairs import sample_pairs
from bench.scenarios.mirrored_city import mirrored_city
from planner import build_city, build_map, plan, plan_city
from planner.city.config import CityConfig


def test_the_tile_lattice_is_rounded_up_to_whole_corridor_blocks():
    square = [[(10, 10), (20, 10), (20, 20), (10, 20)]]
    assert build_city(square, bounds=(0, 0, 400, 400)).tile_m == 252.0  # 250 m: 62.5 blocks
    fine = build_city(square, bounds=(0, 0, 400, 400), resolution=0.5)
    assert fine.tile_m == 250.0  # 2 m blocks: 250 m is whole
    assert build_city(square, bounds=(0, 0, 400, 400), config=CityConfig(tile_m=1.0)).tile_m == 4.0


@pytest.mark.shared_data
def test_a_district_at_the_city_corner_plans_as_on_its_own_map(bench_data):
    # Stellingen, 3 x 3 copies: with windows 250 m apart (62.5 blocks) two of these pairs
    # planned otherwise than on the district's own map (one 1.44 % shorter, keeping 1.95 m
    # instead of 4.19 m): the windows' blocks lay two cells off the district's.
    district = load_footprints(bench_data, "hamburg_stellingen")
    alone_map = build_map(district.obstacles, bounds=district.bounds)
    width = max(district.bounds[2] - district.bounds[0], district.bounds[3] - district.bounds[1])
    city = mirrored_city(district, 3 * width / 1000)
    built = build_city(city.obstacles, bounds=city.bounds)
    for start, goal in sample_pairs(alone_map, 20, 3, required_m=1.1, open_space=False):
        alone, inside = plan(alone_map, start, goal), plan_city(built, start, goal)
        assert inside.metrics.length_m == pytest.approx(alone.metrics.length_m, rel=1e-9)
        assert inside.metrics.min_clearance_m == pytest.approx(
            alone.metrics.min_clearance_m, abs=0.01
        )
