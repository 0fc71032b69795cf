"""The move grid: every step it admits keeps the clearance (exact), and narrow passages open."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from planner import GoalUnreachableError, PointNotJoinedError, UAVConfig, build_map, plan
from planner.problem.endpoints import join_cell
from planner.search.astar import MOVE_STEPS, SearchGrid, astar_search

REQUIRED = UAVConfig().required_clearance_m
GRID_ALGORITHMS = ["astar", "astar_smooth", "astar_apf"]


def _jagged_town(seed: int, count: int = 14, size: float = 60.0):
    """Seeded rotated boxes and thin triangles: sharp corners at every angle."""
    rng = np.random.default_rng(seed)
    shapes = []
    for _ in range(count):
        x, y = rng.uniform(5, size - 5, 2)
        w, h = rng.uniform(1.0, 8.0, 2)
        box = shapely.box(x - w / 2, y - h / 2, x + w / 2, y + h / 2)
        shapes.append(shapely.affinity.rotate(box, float(rng.uniform(0, 180)), origin="centroid"))
        tip = rng.uniform(-4, 4, 2)
        shapes.append(
            shapely.Polygon([(x + 3, y), (x + 3.4, y + 0.3), (x + 3 + tip[0], y + tip[1])])
        )
    return [s for s in shapes if s.is_valid and s.area > 0.01]


@pytest.mark.parametrize("seed", [1, 2])
def test_every_admitted_move_keeps_the_required_clearance_exactly(seed):
    shapes = _jagged_town(seed)
    city = build_map(shapes, bounds=(0, 0, 60, 60), resolution=1.0)
    grid = city.move_grid(REQUIRED, None)
    padded = grid.moves.reshape(grid.rows + 2, grid.cols + 2)
    segments = []
    for k, (d_row, d_col) in enumerate(MOVE_STEPS.tolist()):
        rows, cols = np.nonzero((padded[1:-1, 1:-1] >> k) & 1)
        a = city.grid.centers_of(np.column_stack([rows, cols]))
        b = city.grid.centers_of(np.column_stack([rows + d_row, cols + d_col]))
        segments += [shapely.LineString([p, q]) for p, q in zip(a, b, strict=True)]
    assert len(segments) > 10_000  # most of the open map
    union = shapely.union_all(shapes)
    assert shapely.distance(np.array(segments), union).min() >= REQUIRED - 1e-9


def _street(half_width_m: float, angle_deg: float, offset_m: float):
    """Two blocks with a straight street between them through (30 + offset, 30), and its ends."""
    along = np.array([math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))])
    middle = np.array([30.0 + offset_m, 30.0])
    axis = shapely.LineString([middle - 100 * along, middle + 100 * along])
    street = shapely.buffer(axis, half_width_m, cap_style="flat")
    blocks = list(shapely.get_parts(shapely.box(0, 0, 60, 60).difference(street)))
    return blocks, tuple(middle - 22 * along), tuple(middle + 22 * along)


@pytest.mark.parametrize("angle_deg", [0.0, 45.0, 30.0, 71.0])
@pytest.mark.parametrize("offset_m", [0.0, 0.25, 0.5, 0.7])
def test_a_street_that_keeps_the_required_clearance_plus_one_cell_is_open(angle_deg, offset_m):
    # 4.24 m wide: its middle keeps 2.12 m; at most angles no whole cell square keeps 1.1 m
    blocks, start, goal = _street(REQUIRED + 1.02, angle_deg, offset_m)
    city = build_map(blocks, bounds=(0, 0, 60, 60), resolution=1.0)
    union = shapely.union_all(blocks)
    for algorithm in GRID_ALGORITHMS:
        result = plan(city, start, goal, algorithm=algorithm)
        assert result.reached
        assert shapely.distance(shapely.LineString(result.waypoints), union) >= REQUIRED


def test_the_whole_square_grid_closes_a_diagonal_street_that_the_move_grid_opens():
    blocks, start, goal = _street(REQUIRED + 1.02, 45.0, 0.5)
    city = build_map(blocks, bounds=(0, 0, 60, 60), resolution=1.0)
    free = city.free_mask(REQUIRED)
    with pytest.raises((GoalUnreachableError, PointNotJoinedError)):
        astar_search(
            city.search_grid(REQUIRED, None),
            join_cell(city, start, "start", free, REQUIRED, 3.0),
            join_cell(city, goal, "goal", free, REQUIRED, 3.0),
        )
    nodes = city.node_mask(REQUIRED)
    path = astar_search(
        city.move_grid(REQUIRED, None),
        join_cell(city, start, "start", nodes, REQUIRED, 3.0),
        join_cell(city, goal, "goal", nodes, REQUIRED, 3.0),
    )
    assert path.length_cells == pytest.approx(44.0, abs=2.0)


@pytest.mark.parametrize("algorithm", GRID_ALGORITHMS)
def test_a_time_aware_plan_takes_the_street_only_the_move_grid_opens(algorithm):
    """Among movers the plan runs on the finer move grid where the search grid has no route."""
    from planner import Track
    from planner.moving.separation import closest_approach

    blocks, start, goal = _street(REQUIRED + 1.02, 45.0, 0.5)
    city = build_map(blocks, bounds=(0, 0, 60, 60), resolution=1.0)
    crossing = Track.constant_velocity("crossing", 0.5, 0.0, (40.0, 10.0), (0.0, 2.0))
    result = plan(city, start, goal, algorithm=algorithm, moving_obstacles=[crossing])
    assert result.reached
    union = shapely.union_all(blocks)
    assert shapely.distance(shapely.LineString(result.waypoints), union) >= REQUIRED - 1e-9
    distance, _ = closest_approach(result.path, crossing)
    assert distance >= REQUIRED + crossing.radius_m - 1e-6


def _joined(shapes, bounds, clearance_m, start, goal) -> bool:
    """Whether one part of (bounds minus the shapes grown by the clearance) covers both points."""
    grown = shapely.union_all(
        shapely.buffer(shapes, clearance_m / math.cos(math.pi / 64), quad_segs=16)
    )
    parts = shapely.get_parts(shapely.box(*bounds).difference(grown))
    return any(p.covers(shapely.Point(start)) and p.covers(shapely.Point(goal)) for p in parts)


@pytest.mark.parametrize("seed", [3, 4])
def test_every_pair_joined_at_the_required_clearance_plus_one_cell_is_solved(seed):
    shapes = _jagged_town(seed, count=22)
    bounds = (0, 0, 60, 60)
    city = build_map(shapes, bounds=bounds, resolution=1.0)
    union = shapely.union_all(shapes)
    rng = np.random.default_rng(seed)
    points = rng.uniform(0, 60, size=(400, 2))
    points = points[city.world.distances(points) >= REQUIRED][:40]
    joined = 0
    for start, goal in zip(points[::2], points[1::2], strict=True):
        if not _joined(shapes, bounds, REQUIRED + 1.0, tuple(start), tuple(goal)):
            continue
        joined += 1
        for algorithm in GRID_ALGORITHMS:
            result = plan(city, tuple(start), tuple(goal), algorithm=algorithm)
            assert result.reached, (algorithm, start, goal)
            assert shapely.distance(shapely.LineString(result.waypoints), union) >= REQUIRED
    assert joined >= 5


def test_a_search_takes_exactly_the_steps_its_move_bits_allow():
    free = np.ones((2, 3), dtype=bool)
    moves = np.zeros((4, 5), dtype=np.uint8)
    east, north_east, south_east = 3, 7, 5  # bits of MOVE_STEPS (+1 row is north)
    moves[1, 1] = 1 << north_east  # (0, 0) -> (1, 1)
    moves[2, 2] = 1 << south_east  # (1, 1) -> (0, 2)
    moves[1, 2] = 1 << east  # never reached
    path = astar_search(SearchGrid.of(free, None, moves=moves.ravel()), (0, 0), (0, 2))
    assert path.cells.tolist() == [[0, 0], [1, 1], [0, 2]]
    assert path.length_cells == pytest.approx(2 * math.sqrt(2))
    moves[2, 2] = 0
    with pytest.raises(GoalUnreachableError):
        astar_search(SearchGrid.of(free, None, moves=moves.ravel()), (0, 0), (0, 2))
