"""Rasterising and building cost the map's cells plus the cut edges, whatever the polygons."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from planner import InvalidMapError, MapTooComplexError, build_map
from planner.geometry.grid import Bounds, Grid
from planner.geometry.raster import edge_work, polygon_edges, rasterise


def _random_polygons(rng, count, extent):
    shapes = []
    for _ in range(count):
        centre = rng.uniform(0, extent, 2)
        points = centre + rng.normal(0, extent / 8, (rng.integers(3, 9), 2))
        shapes.append(shapely.make_valid(shapely.Polygon(points)).buffer(0))
    return [s for s in shapes if s.area > 0]


@pytest.mark.parametrize("seed", range(5))
def test_mask_is_conservative_and_tight_on_random_polygons(seed):
    rng = np.random.default_rng(seed)
    polygons = _random_polygons(rng, 6, 20.0)
    grid = Grid.over(Bounds(0, 0, 20, 20), resolution_m=0.5)
    mask = rasterise(grid, polygons).blocked
    union = shapely.union_all(polygons)
    rows, cols = np.indices(grid.shape)
    centres = grid.centers_of(np.column_stack([rows.ravel(), cols.ravel()]))
    inside = shapely.contains_xy(union, centres[:, 0], centres[:, 1]).reshape(grid.shape)
    assert mask[inside].all()  # every centre inside a polygon is blocked
    # every point of a boundary lies in a blocked cell (half-open cells, floor)
    samples = shapely.get_coordinates(shapely.segmentize(shapely.boundary(union), 0.01))
    in_grid = (samples >= 0).all(axis=1) & (samples < 20).all(axis=1)
    cells = np.floor(samples[in_grid] / 0.5).astype(int)
    assert mask[cells[:, 1], cells[:, 0]].all()
    # and nothing is blocked that the polygons do not touch (closed cells)
    blocked_r, blocked_c = np.nonzero(mask)
    boxes = shapely.box(
        blocked_c * 0.5, blocked_r * 0.5, blocked_c * 0.5 + 0.5, blocked_r * 0.5 + 0.5
    )
    assert shapely.intersects(union, boxes).all()


def test_overlapping_and_clockwise_polygons_fill_and_holes_stay_free():
    clockwise = shapely.Polygon([(1, 1), (1, 4), (4, 4), (4, 1)])  # clockwise exterior
    overlapping = shapely.box(2, 2, 6, 6)
    courtyard = shapely.box(10, 10, 18, 18).difference(shapely.box(12, 12, 16, 16))
    grid = Grid.over(Bounds(0, 0, 20, 20), resolution_m=1.0)
    mask = rasterise(grid, [clockwise, overlapping, courtyard]).blocked
    assert mask[1:4, 1:4].all() and mask[2:6, 2:6].all()
    assert not mask[13:16, 13:16].any() and mask[10, 10] and mask[17, 17]  # x = 12 is in col 12
    assert not mask[8, 8]


def test_a_world_sized_polygon_is_cut_to_the_map_before_anything():
    huge = shapely.Polygon([(-1e7, -1e7), (1e7, -1e7), (0, 1e7)])
    city = build_map([huge], bounds=(0, 0, 100, 100), resolution=0.1)
    assert city.grid.shape == (1000, 1000)
    assert (city.clearance_m < 0).all()
    min_x, min_y, max_x, max_y = city.world.obstacles[0].geometry.bounds
    assert min_x >= -10 and min_y >= -10 and max_x <= 110 and max_y <= 110
    assert city.world.clipped


def test_edge_work_follows_the_cut_edges_not_the_bounding_boxes():
    grid = Grid.over(Bounds(0, 0, 2000, 2000), resolution_m=1.0)
    slivers = [
        shapely.Polygon([(0, 10 * i), (2000, 10 * i + 1000), (2000, 10 * i + 1000.05)])
        for i in range(40)
    ]
    work = edge_work(grid, polygon_edges(grid, slivers))
    boxes = sum(np.prod(np.ceil(np.subtract(s.bounds[2:], s.bounds[:2]))) for s in slivers)
    assert work < 40 * 3 * 3100  # about three edges of ~3,000 cells each per sliver
    assert work < boxes / 100


def test_too_many_edge_cells_is_refused_before_rasterising():
    slivers = [shapely.box(0, i, 2000, i + 0.01) for i in range(0, 2000, 2)]
    with pytest.raises(MapTooComplexError) as caught:
        build_map(slivers, bounds=(0, 0, 2000, 2000), max_edge_cells=1_000_000)
    assert caught.value.edge_cells > 1_000_000 and caught.value.code == "map_too_complex"


def test_a_hole_outside_its_polygon_is_an_invalid_map():
    bad = shapely.Polygon([(0, 0), (4, 0), (4, 4), (0, 4)], [[(6, 6), (8, 6), (8, 8), (6, 8)]])
    with pytest.raises(InvalidMapError, match="hole 0 lies outside"):
        build_map([bad], bounds=(0, 0, 10, 10))


def test_clearance_stays_a_lower_bound_near_obstacles_outside_the_bounds():
    outside = [
        shapely.box(-3, 20, -1, 30),
        shapely.box(-40, 0, -30, 50),
        shapely.box(20, 51, 30, 60),
    ]
    inside = [shapely.box(20, 20, 25, 25)]
    city = build_map(outside + inside, bounds=(0, 0, 50, 50), resolution=1.0)
    rows, cols = np.nonzero(city.clearance_m >= 0)
    centres = city.grid.centers_of(np.column_stack([rows, cols]))
    exact = shapely.distance(shapely.union_all(outside + inside), shapely.points(centres))
    assert (city.clearance_m[rows, cols] <= exact + 1e-6).all()
    assert abs(city.clearance_m[25, 0] - exact[(rows == 25) & (cols == 0)][0]) < 1e-3
