"""The city fleet's missions: from the depots' spaced pads to customers 1-6 km away."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from bench.common.datasets import load_footprints
from bench.scenarios.city_missions import CUSTOMER_M, PAD_RADIUS_M, depot_missions
from bench.scenarios.mirrored_city import mirrored_city
from bench.suites.city import _district_points
from bench.suites.fleet import DEPARTURE_WINDOW_S, ENDPOINT_SPACING_M
from planner import UAVConfig, build_city


@pytest.mark.shared_data
def test_depot_missions_are_seeded_spaced_free_and_within_reach(bench_data):
    district = load_footprints(bench_data, "hamburg_2km2")
    city = mirrored_city(district, 4.0)
    free = np.array(_district_points(district, 20_000))
    missions = depot_missions(city, free, 24, 5, UAVConfig())
    assert missions == depot_missions(city, free, 24, 5, UAVConfig())
    assert all(0 <= m.departure_s <= DEPARTURE_WINDOW_S for m in missions)
    assert all(CUSTOMER_M[0] <= math.dist(m.start, m.goal) <= CUSTOMER_M[1] for m in missions)
    starts = [m.start for m in missions]
    closest = min(math.dist(a, b) for i, a in enumerate(starts) for b in starts[i + 1 :])
    assert closest >= ENDPOINT_SPACING_M
    by_depot: dict[str, list] = {}
    for m in missions:
        by_depot.setdefault(m.id.split("-")[0], []).append(m.start)
    assert len(by_depot) == 8  # the depots take the missions in turn
    for pads in by_depot.values():
        assert max(math.dist(a, b) for a in pads for b in pads) <= 2 * PAD_RADIUS_M
    built = build_city(city.obstacles, bounds=city.bounds)
    hits = [built.tree.query(shapely.Point(m.goal), predicate="intersects") for m in missions]
    assert all(len(h) == 0 for h in hits)  # customers are in free space
