"""The fleet suite's core on a small fleet: its missions, its exact checks and its report."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from bench.common.datasets import load_footprints
from bench.reports.fleet import fleet_section, fleet_targets
from bench.suites import fleet as fleet_suite
from planner import AltitudeConfig, FleetConfig, UAVConfig, build_map


@pytest.fixture(scope="module")
def hamburg(bench_data):
    footprints = load_footprints(bench_data, "hamburg_1km2")
    return build_map(footprints.obstacles, bounds=footprints.bounds, resolution=1.0)


@pytest.mark.shared_data
def test_crossing_missions_are_seeded_spaced_and_depart_within_a_minute(hamburg):
    missions = fleet_suite.crossing_missions(hamburg, 16, 3, UAVConfig())
    again = fleet_suite.crossing_missions(hamburg, 16, 3, UAVConfig())
    assert missions == again and len({m.id for m in missions}) == 16
    assert all(0 <= m.departure_s <= fleet_suite.DEPARTURE_WINDOW_S for m in missions)
    ends = [m.start for m in missions] + [m.goal for m in missions]
    closest = min(math.dist(a, b) for i, a in enumerate(ends) for b in ends[i + 1 :])
    assert closest >= fleet_suite.ENDPOINT_SPACING_M
    assert all(math.dist(m.start, m.goal) > 100 for m in missions)  # depots are far apart


@pytest.mark.shared_data
def test_a_small_fleet_comes_back_without_conflicts_and_renders(hamburg):
    missions = fleet_suite.crossing_missions(hamburg, 8, 5, UAVConfig())
    row = fleet_suite.run_fleet(hamburg, missions, "hamburg_1km2", 5, FleetConfig())
    assert row.missions == 8 and row.planned + row.failed == 8
    assert row.fleet_conflicts == 0
    assert sum(row.methods.values()) == row.planned
    assert row.total_s > 0 and row.per_mission_ms > 0
    results = fleet_suite.FleetSuiteResults(row, None, "redis-server is not installed")
    targets = fleet_targets(results)
    assert targets[0][3] == "met" and targets[1][3] == "n/a"
    text = "\n".join(fleet_section(results))
    assert "python -m bench.run --only fleet" in text and "race not run" in text


@pytest.mark.shared_data
def test_the_same_fleet_in_3d_takes_levels_and_reports_them(hamburg):
    missions = fleet_suite.crossing_missions(hamburg, 10, 5, UAVConfig())  # 2 solo conflicts
    flat = fleet_suite.run_fleet(hamburg, missions, "hamburg_1km2", 5, FleetConfig())
    envelope = UAVConfig(altitude=AltitudeConfig())
    in_levels = [replace(m, uav=envelope) for m in missions]
    row = fleet_suite.run_fleet(hamburg, in_levels, "hamburg_1km2", 5, fleet_suite.LEVELS)
    assert row.fleet_conflicts == 0 and row.planned == flat.planned
    assert row.solo_conflicts == flat.solo_conflicts  # the benchmark's solo plans stay flat
    moved_flat = flat.planned - flat.methods.get("solo", 0)
    assert moved_flat > 0 and row.methods.get("level", 0) > 0
    results = fleet_suite.FleetSuiteResults(flat, None, "no redis", row)
    text = "\n".join(fleet_section(results))
    assert f"| {row.methods['level']} (level {row.methods['level']}" in text
