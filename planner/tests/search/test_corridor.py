"""The corridor search: blocks first, cells in a band, the whole grid where the band fails."""

from dataclasses import replace

import numpy as np
import pytest

from bench.common.datasets import load_footprints
from bench.scenarios.hamburg_pairs import sample_pairs
from planner import (
    Deadline,
    GoalUnreachableError,
    PlannerConfig,
    PlanningTimeoutError,
    build_map,
    plan,
)
from planner.core.config import CorridorConfig, GridSearch
from planner.problem.route import potential_cost
from planner.search.astar import MOVE_STEPS, Band, SearchGrid, astar_search
from planner.search.corridor import BlockGrid, CorridorOutcome, corridor_search

REQUIRED = 1.1


def _is_path_of(grid: SearchGrid, cells: np.ndarray) -> bool:
    """Whether every cell is free and every step one the grid allows."""
    cols = grid.cols + 2
    flat = (cells[:, 0] + 1) * cols + cells[:, 1] + 1
    if not grid.free[flat].all():
        return False
    steps = np.diff(cells, axis=0).tolist()
    bits = [MOVE_STEPS.tolist().index(step) for step in steps]
    return all(grid.moves[f] >> k & 1 for f, k in zip(flat[:-1], bits, strict=True))


def test_a_band_keeps_the_search_to_its_blocks():
    fine = SearchGrid.of(np.ones((8, 12), dtype=bool))
    blocks = BlockGrid.of(fine, 4)
    top_row = blocks.band(np.array([[0, 0], [0, 1], [0, 2]]), 0)  # block row 0 only
    path = astar_search(fine, (3, 0), (3, 11), band=top_row)
    assert path.cells[:, 0].max() <= 3
    with pytest.raises(GoalUnreachableError):
        astar_search(fine, (3, 0), (7, 11), band=top_row)
    # outside a band's blocks is closed even when the grid is open everywhere
    assert astar_search(fine, (3, 0), (7, 11)).cells[-1].tolist() == [7, 11]
    assert isinstance(top_row, Band)


def test_blocks_join_only_where_a_cell_step_crosses_between_them():
    free = np.ones((8, 8), dtype=bool)
    free[:, 4] = False  # a wall on the first column of the right blocks
    blocks = BlockGrid.of(SearchGrid.of(free), 4)
    # the right blocks still hold free cells (columns 5 to 7), but no step reaches them
    assert blocks.coarse.is_free(0, 1)
    with pytest.raises(GoalUnreachableError):
        astar_search(blocks.coarse, (0, 0), (1, 1))
    with pytest.raises(GoalUnreachableError):
        corridor_search(SearchGrid.of(free), blocks, (0, 0), (7, 7), 1)


def test_the_whole_grid_takes_over_where_the_block_route_runs_through_a_wall():
    free = np.ones((24, 24), dtype=bool)
    free[0:20, 10] = False  # the blocks of column 10 hold free cells on both sides
    fine = SearchGrid.of(free)
    found = corridor_search(fine, BlockGrid.of(fine, 4), (1, 1), (1, 22), 1)
    assert found.outcome is CorridorOutcome.WHOLE_GRID
    exact = astar_search(fine, (1, 1), (1, 22))
    assert np.array_equal(found.path.cells, exact.cells)
    assert found.path.cost == exact.cost
    assert found.path.expanded_nodes > exact.expanded_nodes  # the block search counts too


def test_a_plan_falls_back_to_the_whole_grid_and_keeps_the_clearance():
    wall = [(28.9, 0.0), (29.1, 0.0), (29.1, 34.0), (28.9, 34.0)]  # open above y = 34
    # with its margin it closes columns 27 to 30: the block of columns 24 to 31 holds free
    # cells on both sides, so the block route runs straight through it
    city = build_map([wall], bounds=(0, 0, 60, 40), resolution=1.0)
    start, goal = (10.5, 5.5), (50.5, 5.5)
    config = PlannerConfig(corridor=CorridorConfig(block_cells=8, band_blocks=1))
    blocks = city.search_blocks(REQUIRED, None, 8)
    cell_of = city.grid.cell_of
    found = corridor_search(
        city.search_grid(REQUIRED, None), blocks, cell_of(*start), cell_of(*goal), 1
    )
    assert found.outcome is CorridorOutcome.WHOLE_GRID
    for algorithm in ("astar", "astar_smooth", "astar_apf"):
        result = plan(city, start, goal, algorithm=algorithm, config=config)
        full = plan(
            city,
            start,
            goal,
            algorithm=algorithm,
            config=replace(config, grid_search=GridSearch.FULL),
        )
        assert result.metrics.min_clearance_m >= REQUIRED
        assert max(p[1] for p in result.waypoints) > 34.0  # round the wall's open end
        assert result.metrics.length_m == pytest.approx(full.metrics.length_m)


def test_an_enclosed_goal_is_unreachable_through_the_corridor_search():
    walls = [
        [(10, 10), (30, 10), (30, 12), (10, 12)],
        [(10, 28), (30, 28), (30, 30), (10, 30)],
        [(10, 10), (12, 10), (12, 30), (10, 30)],
        [(28, 10), (30, 10), (30, 30), (28, 30)],
    ]
    city = build_map(walls, bounds=(0, 0, 40, 40))
    with pytest.raises(GoalUnreachableError):
        plan(city, (3.5, 3.5), (20.5, 20.5), algorithm="astar_apf")


def test_the_corridor_search_stops_at_its_deadline():
    fine = SearchGrid.of(np.ones((40, 40), dtype=bool))
    expired = Deadline.after(0.0)
    with pytest.raises(PlanningTimeoutError):
        corridor_search(fine, BlockGrid.of(fine, 4), (0, 0), (39, 39), 1, expired)


def test_full_search_is_exact_a_star_on_the_same_grid():
    city = build_map([[(12, 5), (14, 5), (14, 25), (12, 25)]], bounds=(0, 0, 30, 30))
    config = PlannerConfig(grid_search=GridSearch.FULL)
    result = plan(city, (3.5, 15.5), (26.5, 15.5), algorithm="astar", config=config)
    grid = city.search_grid(REQUIRED, None)
    cells = (city.grid.cell_of(3.5, 15.5), city.grid.cell_of(26.5, 15.5))
    assert result.metrics.expanded_nodes == astar_search(grid, *cells).expanded_nodes


@pytest.mark.shared_data
def test_on_hamburg_the_corridor_expands_a_fraction_of_the_cells(bench_data):
    footprints = load_footprints(bench_data, "hamburg_1km2")
    city = build_map(footprints.obstacles, bounds=footprints.bounds, resolution=1.0)
    cost = potential_cost(PlannerConfig(), REQUIRED)
    fine, blocks = city.search_grid(REQUIRED, cost), city.search_blocks(REQUIRED, cost, 4)
    ratios = []
    for start, goal in sample_pairs(city, 6, 7, required_m=REQUIRED, open_space=False):
        cells = city.grid.cell_of(*start), city.grid.cell_of(*goal)
        exact = astar_search(fine, *cells)
        found = corridor_search(fine, blocks, *cells, 1)
        assert _is_path_of(fine, found.path.cells)
        assert found.path.cost >= exact.cost - 1e-9  # never below the optimum
        ratios.append(found.path.expanded_nodes / exact.expanded_nodes)
        result = plan(city, start, goal, algorithm="astar_apf")
        assert result.metrics.min_clearance_m >= REQUIRED
    assert np.median(ratios) < 0.5
    full = PlannerConfig(grid_search=GridSearch.FULL)  # the planner's default is the corridor
    default = plan(city, start, goal, algorithm="astar").metrics.expanded_nodes
    assert default < plan(city, start, goal, algorithm="astar", config=full).metrics.expanded_nodes


@pytest.mark.parametrize("seed", range(4))
def test_on_random_grids_the_corridor_finds_a_path_exactly_where_a_star_does(seed):
    rng = np.random.default_rng(seed)
    free = rng.random((48, 52)) > 0.3
    fine = SearchGrid.of(free)
    blocks = BlockGrid.of(fine, 4)
    cells = np.argwhere(free)
    outcomes = set()
    for _ in range(30):
        start, goal = (tuple(int(v) for v in cells[i]) for i in rng.choice(len(cells), 2))
        try:
            exact = astar_search(fine, start, goal)
        except GoalUnreachableError:
            with pytest.raises(GoalUnreachableError):
                corridor_search(fine, blocks, start, goal, 1)
            continue
        found = corridor_search(fine, blocks, start, goal, 1)
        outcomes.add(found.outcome)
        assert _is_path_of(fine, found.path.cells)
        assert found.path.cells[0].tolist() == list(start)
        assert found.path.cells[-1].tolist() == list(goal)
        assert found.path.cost >= exact.cost - 1e-9
    assert CorridorOutcome.BAND in outcomes
