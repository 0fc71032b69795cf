"""Each suite's core on a tiny input: the rows have the right fields and sane values."""

import math

import pytest

from bench.common.datasets import load_footprints, load_movingai, movingai_maps
from bench.reports.document import RunInfo, SuiteResults, render
from bench.scenarios import hamburg_pairs
from bench.suites import hamburg_summary, movingai_peers
from bench.suites import movingai as movingai_suite
from bench.suites import paper as paper_suite
from planner import LengthRule, UAVConfig, build_map


@pytest.fixture(scope="module")
def street(bench_data):
    street = load_movingai(movingai_maps(bench_data, 256)[0])
    far = [s for s in street.scenarios if s.optimal_length > 20]
    return street, far[:2]


@pytest.mark.shared_data
def test_astar_is_exact_on_two_scenarios(street):
    street, scenarios = street
    errors = movingai_suite.check_exactness(street, scenarios)
    assert len(errors) == 2
    assert max(errors) <= movingai_peers.TOLERANCE


@pytest.mark.shared_data
def test_pyastar2d_comparison_rows(street):
    street, scenarios = street
    timings = movingai_peers.compare_pyastar2d(street, scenarios)
    assert [t.optimal_length for t in timings] == [s.optimal_length for s in scenarios]
    for t in timings:
        assert abs(t.ours_length - t.optimal_length) <= movingai_peers.TOLERANCE
        assert math.isfinite(t.peer_length) and t.peer_length > 0
    row = movingai_peers.summarise_peer("pyastar2d", street.name, timings)
    assert row.queries == 2 and row.ours_exact == 1.0
    per_query = [t.ours_ms / t.peer_ms for t in timings]  # two queries: the median is the mean
    assert row.ratio == pytest.approx(sum(per_query) / 2)
    assert 0 <= row.peer_optimal <= 1 and 0 <= row.peer_corner_cutting <= 1


@pytest.mark.shared_data
def test_mcp_comparison_rows(street):
    street, scenarios = street
    timings = movingai_peers.compare_mcp(street, scenarios)
    assert len(timings) == 2
    for t in timings:
        # MCP may cut corners, so its cost is never above the no-corner-cutting optimum.
        assert 0 < t.peer_length <= t.optimal_length + movingai_peers.TOLERANCE


def test_paper_case_with_one_pair():
    result = paper_suite.run_pairs(paper_suite.PAIRS[:1])
    (row,) = result.rows
    required = paper_suite.UAV.required_clearance_m
    assert row.astar_clearance_m >= required and row.hybrid_clearance_m >= required
    assert result.violations == 0
    straight = math.dist(row.start, row.goal)
    assert straight < row.shortest_at_required_m <= row.astar_length_m + 1e-9
    assert row.shortest_at_hybrid_clearance_m <= row.hybrid_length_m + 1e-9
    assert row.hybrid_gap >= -1e-9
    # the length rule keeps astar_apf within 1.02 x astar_smooth, and the row carries the
    # fallback the planner reports
    assert row.ruled_length_m <= paper_suite.LENGTH_RULE_RATIO * row.smooth_length_m + 1e-9
    assert row.rule is not LengthRule.OFF
    assert result.paths == 5 and result.rule_fired == int(row.rule is not LengthRule.NOT_FIRED)
    assert result.median_clearance_ratio == pytest.approx(row.clearance_ratio)
    assert result.median_length_ratio == pytest.approx(row.length_ratio)
    info = RunInfo("python -m bench.run --only paper", "today", [("nproc", "2")], [], {}, True)
    text = render(info, SuiteResults(paper=[result]))
    assert "Table 1" in text and "Table 2" in text and f"{row.clearance_ratio:.2f}" in text


@pytest.mark.shared_data
def test_hamburg_two_pairs_without_the_gap(bench_data):
    footprints = load_footprints(bench_data, "hamburg_1km2")
    city = build_map(footprints.obstacles, bounds=footprints.bounds, resolution=1.0)
    required = UAVConfig().required_clearance_m
    outcomes = []
    for sampling, open_space in (("anywhere", False), ("open space", True)):
        pairs = hamburg_pairs.sample_pairs(
            city, 2, seed=3, required_m=required, open_space=open_space
        )
        assert len(pairs) == 2 and all(a != b for a, b in pairs)
        if open_space:
            assert all(city.world.distances(list(pair)).min() >= 6.0 for pair in pairs)
        outcomes += hamburg_pairs.plan_pairs(city, pairs, sampling)
    assert len(outcomes) == 2 * 2 * 4
    rows = hamburg_summary.summarise(outcomes, required)
    assert {(r.sampling, r.algorithm) for r in rows} == {
        (s, a)
        for s in ("anywhere", "open space")
        for a in ("astar", "apf", "astar_smooth", "astar_apf")
    }
    for row in rows:
        assert row.pairs == 2 and row.violations == 0
        assert row.clearance_disagreement_m < 1e-6  # the planner's edge index agrees with shapely
        if row.algorithm != "apf":
            assert row.reached == 2
            assert row.median_min_clearance_m >= required
            assert row.median_length_m > 0 and row.median_planning_ms > 0
            assert row.median_call_ms >= row.median_planning_ms
            assert row.median_mean_clearance_m >= row.median_min_clearance_m
            assert 0 <= row.median_danger_share <= 1
        assert math.isnan(row.gap_median) and row.gap_paths == 0
    (hybrid,) = [
        r for r in hamburg_summary.ratios(outcomes, "astar_apf") if r.sampling == "open space"
    ]
    assert hybrid.baseline == "astar_smooth"
    assert hybrid.pairs == 2 and hybrid.length_ratio > 0 and hybrid.min_clearance_ratio > 0
    (same,) = [
        r
        for r in hamburg_summary.ratios(outcomes, "astar_smooth", "astar_smooth")
        if r.sampling == "anywhere"
    ]
    assert same.length_ratio == 1.0 and same.mean_clearance_ratio == 1.0
