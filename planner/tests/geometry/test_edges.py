import numpy as np
import pytest
import shapely

from bench.common.datasets import load_footprints
from planner.core.types import Bounds
from planner.geometry.edges import EdgeIndex
from planner.geometry.world import World


def _outside(world, count, seed):
    rng = np.random.default_rng(seed)
    b = world.bounds
    points = np.column_stack(
        [
            rng.uniform(b.min_x - 20, b.max_x + 20, count),
            rng.uniform(b.min_y - 20, b.max_y + 20, count),
        ]
    )
    union = shapely.union_all([o.geometry for o in world.obstacles])
    return points[~shapely.contains_xy(union, points[:, 0], points[:, 1])]


def test_distances_equal_shapely_around_blocks_holes_and_long_edges():
    courtyard = shapely.box(20, 20, 80, 80).difference(shapely.box(30, 30, 70, 70))
    sliver = shapely.Polygon([(0, 95), (100, 96), (0, 97)])
    world = World.create([courtyard, sliver, shapely.box(5, 5, 6, 6)], (0, 0, 100, 100))
    points = _outside(world, 3000, 1)
    assert np.allclose(world.outside_distances(points), world.distances(points), atol=1e-9)


def test_no_edges_means_infinite_distance():
    index = EdgeIndex.over([], Bounds(0, 0, 10, 10))
    assert index.distances(np.array([[1.0, 1.0]])).tolist() == [np.inf]


@pytest.mark.shared_data
def test_distances_equal_shapely_on_hamburg(bench_data):
    footprints = load_footprints(bench_data, "hamburg_1km2")
    world = World.create(footprints.obstacles, footprints.bounds)
    points = _outside(world, 2000, 2)
    assert np.allclose(world.outside_distances(points), world.distances(points), atol=1e-9)


def test_polyline_distance_equals_shapely_and_is_zero_across_an_edge():
    world = World.create(
        [shapely.box(40, 40, 60, 60), shapely.box(10, 70, 30, 72)], (0, 0, 100, 100)
    )
    rng = np.random.default_rng(3)
    union = shapely.union_all([o.geometry for o in world.obstacles])
    for _ in range(200):
        line = rng.uniform(0, 100, size=(rng.integers(2, 6), 2))
        expected = shapely.distance(shapely.LineString(line), shapely.boundary(union))
        assert world.edges.polyline_distance(line) == pytest.approx(expected, abs=1e-9)
    crossing = np.array([[0.0, 50.0], [100.0, 50.0]])
    assert world.edges.polyline_distance(crossing) == 0.0


def test_distances_along_a_path_are_those_of_the_ring_search():
    from planner.geometry.metrics import _pieces, resample

    rng = np.random.default_rng(5)
    boxes = [shapely.box(x, y, x + 6, y + 4) for x, y in rng.uniform(0, 90, size=(40, 2))]
    index = EdgeIndex.over(boxes, Bounds(0, 0, 100, 100))
    for _ in range(20):
        corners = rng.uniform(0, 100, size=(rng.integers(2, 8), 2))
        middles, pieces = _pieces(corners, 0.5)
        samples = resample(corners, 0.5)
        assert np.array_equal(middles, 0.5 * (samples[1:] + samples[:-1]))
        assert np.array_equal(pieces, np.hypot(*np.diff(samples, axis=0).T))
        assert np.array_equal(index.path_distances(middles), index.distances(middles))
