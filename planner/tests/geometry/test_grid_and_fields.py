import numpy as np
import pytest
import shapely

from planner import build_map
from planner.geometry.clearance_field import clearance_field
from planner.geometry.fields import PotentialCost, repulsive_potential, step_cost_multiplier
from planner.geometry.grid import Bounds, Grid
from planner.geometry.raster import rasterise


def _mask(bounds, resolution, polygons):
    grid = Grid.over(Bounds(*bounds), resolution)
    return rasterise(grid, polygons).blocked


def test_square_blocks_the_cells_it_covers_and_its_upper_edge_cells():
    mask = _mask((0, 0, 6, 6), 1.0, [shapely.box(1.0, 2.0, 4.0, 3.0)])
    expected = np.zeros((6, 6), dtype=bool)
    expected[2, 1:4] = True  # centres inside the box
    # edges on cell borders: a boundary point at x = 4 or y = 3 counts in the cell above it
    expected[2:4, 1:5] = True
    assert np.array_equal(mask, expected)


def test_thin_sliver_between_centres_is_still_blocked():
    sliver = shapely.box(2.05, 0.0, 2.15, 5.0)  # no cell centre inside it
    mask = _mask((0, 0, 5, 5), 1.0, [sliver])
    assert mask[:, 2].all()
    assert mask.sum() == 5


def test_hole_is_left_free():
    ring = shapely.box(0, 0, 10, 10).difference(shapely.box(3, 3, 7, 7))
    mask = _mask((0, 0, 10, 10), 1.0, [ring])
    assert not mask[4:6, 4:6].any()
    assert mask[0, 0] and mask[9, 9]


def test_cell_conversions_round_trip():
    grid = Grid.over(Bounds(-5, 10, 5, 20), 0.5)
    cells = np.array([[0, 0], [19, 19], [7, 3]])
    centres = grid.centers_of(cells)
    assert [grid.cell_of(x, y) for x, y in centres] == [tuple(c) for c in cells]


def test_clearance_field_never_overestimates_the_true_distance():
    rng = np.random.default_rng(3)
    polygons = [
        shapely.Point(rng.uniform(5, 45), rng.uniform(5, 45)).buffer(rng.uniform(0.3, 4))
        for _ in range(12)
    ]
    polygons.append(shapely.Polygon([(10, 40), (30, 41), (12, 44)]))
    city = build_map(polygons, bounds=(0, 0, 50, 50), resolution=1.0)
    rows, cols = np.nonzero(city.clearance_m >= 0)
    centres = city.grid.centers_of(np.column_stack([rows, cols]))
    exact = city.world.distances(centres)
    field = city.clearance_m[rows, cols]
    assert (field <= exact + 1e-6).all()
    near = field < 4.0
    assert np.median(exact[near] - field[near]) < 0.15  # refined near walls


@pytest.mark.parametrize("resolution", [0.5, 1.0, 2.0])
def test_clearance_field_is_exact_where_the_grid_bound_is_below_the_refine_distance(resolution):
    rng = np.random.default_rng(11)
    polygons = [
        shapely.Point(rng.uniform(5, 45), rng.uniform(5, 45)).buffer(rng.uniform(0.3, 4), 3)
        for _ in range(15)
    ]
    polygons.append(shapely.Polygon([(10, 40), (30, 41), (12, 44)]))  # long thin edges
    grid = Grid.over(Bounds(0, 0, 50, 50), resolution)
    raster = rasterise(grid, polygons)
    coarse = clearance_field(raster, grid, refine_below_m=0.0)
    refined = clearance_field(raster, grid, refine_below_m=4.0)
    rows, cols = np.nonzero((coarse >= 0) & (coarse < 4.0))
    exact = shapely.distance(
        shapely.union_all(polygons), shapely.points(grid.centers_of(np.column_stack([rows, cols])))
    )
    assert len(exact) > 100 and exact.max() > 4.5  # the refined cells reach beyond 4 m
    assert np.abs(refined[rows, cols] - exact).max() < 1e-5
    untouched = (coarse >= 4.0) | (coarse < 0)
    assert np.array_equal(refined[untouched], coarse[untouched])


@pytest.mark.parametrize("resolution", [0.5, 1.0, 2.0])
def test_free_mask_cells_are_clear_over_their_whole_square(resolution):
    city = build_map([shapely.box(10, 10, 20, 14)], bounds=(0, 0, 30, 30), resolution=resolution)
    free = city.free_mask(1.1)
    rows, cols = np.nonzero(free)
    centres = city.grid.centers_of(np.column_stack([rows, cols]))
    half = 0.5 * resolution
    corners = np.vstack([centres + [dx, dy] for dx in (-half, half) for dy in (-half, half)])
    assert city.world.distances(corners).min() >= 1.1 - 1e-9


def _factors_by_numpy(clearance_m, cost):
    """The step-cost factor as numpy computes ``1 + weight * repulsion + band`` (the oracle)."""
    with np.errstate(divide="ignore"):
        potential = repulsive_potential(clearance_m, cost.danger_m, cost.floor_m)
    band = np.where(clearance_m < cost.danger_m, cost.band_weight, 0.0)
    return (1.0 + cost.weight * potential + band).astype(np.float32)


@pytest.mark.parametrize("seed", range(6))
def test_the_step_cost_kernel_gives_numpys_factors_bit_for_bit(seed):
    # blocked (negative), near, far and obstacle-free (inf) cells; floors of 0 give inf factors
    rng = np.random.default_rng(seed)
    clearance = rng.uniform(-3.0, 12.0, size=(40, 60)).astype(np.float32)
    clearance[rng.random(clearance.shape) < 0.05] = np.inf
    for danger, floor, weight, band in [
        (6.0, 1.1, 40.0, 0.1),
        (6.1, 0.0, 13.7, 0.0),
        (3.3, 1.3333, 0.0, 0.25),
    ]:
        cost = PotentialCost(danger, floor, weight, band)
        found = step_cost_multiplier(clearance, cost)
        assert found.dtype == np.float32
        assert np.array_equal(found, _factors_by_numpy(clearance, cost))


@pytest.mark.parametrize("resolution", [1.0, 0.5])
def test_the_clearance_field_is_the_same_to_the_bit_in_any_number_of_bands(resolution):
    rng = np.random.default_rng(5)
    polygons = [
        shapely.box(x, y, x + w, y + h)
        for x, y, w, h in zip(*rng.uniform([0, 0, 1, 1], [70, 50, 12, 9], (40, 4)).T, strict=True)
    ]
    polygons.append(shapely.Point(40, 30).buffer(6).difference(shapely.Point(40, 30).buffer(3)))
    grid = Grid.over(Bounds(0, 0, 80, 60), resolution)
    raster = rasterise(grid, polygons)
    one = clearance_field(raster, grid, bands=1)
    assert one.dtype == np.float32 and (one < 0).any() and (one > 4).any()
    for bands in (2, 3, 4, 7, 50):  # bands of uneven heights, the columns split the same way
        assert np.array_equal(clearance_field(raster, grid, bands=bands), one)


def test_a_large_clearance_field_made_on_the_cores_is_the_one_band_field():
    # 300,000 cells: over the size made on the cores; 8 bands, two at a time on two cores
    rng = np.random.default_rng(9)
    corners = rng.uniform([0, 0], [590, 490], (300, 2))
    sizes = rng.uniform(2, 15, (300, 2))
    pairs = zip(corners, sizes, strict=True)
    polygons = [shapely.box(x, y, x + w, y + h) for (x, y), (w, h) in pairs]
    grid = Grid.over(Bounds(0, 0, 600, 500), 1.0)
    raster = rasterise(grid, polygons)
    one = clearance_field(raster, grid, bands=1)
    assert np.array_equal(clearance_field(raster, grid), one)
    assert np.array_equal(clearance_field(raster, grid, bands=8), one)
