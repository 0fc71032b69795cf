"""Invariants on real data from ../shared/benchmarks (skipped when it is absent)."""

import numpy as np
import pytest
import shapely

from bench.common.datasets import HAMBURG_DATASETS, load_footprints, load_movingai, movingai_maps
from planner import GoalUnreachableError, build_map, plan
from planner.planning import astar_grid

SCENARIOS_PER_MAP = 12


def _movingai_paths(root):
    return [p for size in (256, 512, 1024) for p in movingai_maps(root, size)]


@pytest.mark.shared_data
def test_astar_length_is_optimal_on_every_street_map(bench_data):
    paths = _movingai_paths(bench_data)
    cities = {p.stem.split("_")[0] for p in paths}
    assert len(cities) == 10
    for path in paths:
        street = load_movingai(path)
        picked = street.scenarios[:: max(1, len(street.scenarios) // SCENARIOS_PER_MAP)]
        for scenario in picked:
            _, length = astar_grid(~street.free, scenario.start, scenario.goal)
            assert abs(length - scenario.optimal_length) <= 1e-6, (street.name, scenario)


@pytest.mark.shared_data
@pytest.mark.parametrize("dataset", sorted(HAMBURG_DATASETS))
def test_hybrid_paths_on_hamburg_are_collision_free_with_clearance(bench_data, dataset):
    footprints = load_footprints(bench_data, dataset)
    city = build_map(footprints.obstacles, bounds=footprints.bounds, resolution=1.0)
    union = shapely.union_all([o.geometry for o in footprints.obstacles])
    open_cells = np.argwhere(city.clearance_m >= 6.0)
    rng = np.random.default_rng(7)
    planned = 0
    for _ in range(8):
        start, goal = city.grid.centers_of(open_cells[rng.integers(len(open_cells), size=2)])
        try:
            result = plan(city, start, goal, algorithm="astar_apf")
        except GoalUnreachableError:  # an enclosed courtyard may be unreachable: that's all
            continue
        planned += 1
        line = shapely.LineString(result.waypoints)
        assert not line.intersects(union)
        assert result.metrics.min_clearance_m >= 1.1
        assert shapely.distance(line, union) == pytest.approx(result.metrics.min_clearance_m)
    assert planned >= 4
