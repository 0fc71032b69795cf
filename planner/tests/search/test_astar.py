import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from planner import (
    Deadline,
    GoalUnreachableError,
    PlanningTimeoutError,
    PointInObstacleError,
    PointOutOfBoundsError,
)
from planner.planning import astar_grid
from planner.search import astar
from planner.search.astar import SearchGrid, astar_search
from planner.search.timed_scratch import TimedScratch


def test_exact_path_around_a_wall_without_cutting_corners():
    blocked = np.zeros((4, 5), dtype=bool)
    blocked[0:3, 2] = True
    cells, length = astar_grid(blocked, (0, 0), (0, 4))
    # (2,1)->(3,2) would cut the corner of (2,2), so the path steps through (3,1) and (3,3)
    assert cells.tolist() == [
        [0, 0],
        [1, 1],
        [2, 1],
        [3, 1],
        [3, 2],
        [3, 3],
        [2, 4],
        [1, 4],
        [0, 4],
    ]
    assert math.isclose(length, 6 + 2 * math.sqrt(2), abs_tol=1e-12)


def test_diagonal_needs_both_orthogonal_neighbours():
    blocked = np.array([[False, True], [False, False]])
    cells, length = astar_grid(blocked, (0, 0), (1, 1))
    assert cells.tolist() == [[0, 0], [1, 0], [1, 1]]
    assert length == 2.0


def test_open_grid_length_is_octile():
    cells, length = astar_grid(np.zeros((10, 20), dtype=bool), (0, 0), (6, 19))
    assert math.isclose(length, 13 + 6 * math.sqrt(2), rel_tol=0, abs_tol=1e-9)
    assert cells[0].tolist() == [0, 0] and cells[-1].tolist() == [6, 19]
    steps = np.abs(np.diff(cells, axis=0))
    assert (steps.max(axis=1) == 1).all()


def test_is_deterministic():
    rng = np.random.default_rng(0)
    blocked = rng.random((60, 60)) < 0.25
    blocked[0, 0] = blocked[59, 59] = False
    first = astar_grid(blocked, (0, 0), (59, 59))
    for _ in range(3):
        again = astar_grid(blocked, (0, 0), (59, 59))
        assert np.array_equal(first[0], again[0]) and first[1] == again[1]


def test_unreachable_goal_is_a_typed_error():
    blocked = np.zeros((5, 5), dtype=bool)
    blocked[:, 2] = True
    with pytest.raises(GoalUnreachableError):
        astar_grid(blocked, (0, 0), (0, 4))


def test_blocked_or_outside_endpoints_are_typed_errors():
    blocked = np.zeros((3, 3), dtype=bool)
    blocked[1, 1] = True
    with pytest.raises(PointInObstacleError) as error:
        astar_grid(blocked, (1, 1), (0, 0))
    assert error.value.which == "start"
    with pytest.raises(PointOutOfBoundsError) as error:
        astar_grid(blocked, (0, 0), (3, 0))
    assert error.value.which == "goal"


def test_potential_cost_steers_away_from_costly_cells():
    free = np.ones((5, 9), dtype=bool)
    cost = np.ones((5, 9), dtype=np.float32)
    cost[2, 1:8] = 10.0  # the straight row is expensive
    plain = astar_search(free, (2, 0), (2, 8))
    weighted = astar_search(free, (2, 0), (2, 8), cost_multiplier=cost)
    assert plain.cells[:, 0].tolist() == [2] * 9
    assert 2 not in weighted.cells[1:-1, 0].tolist()
    assert weighted.length_cells > plain.length_cells


def _random_free(seed, shape=(70, 90), blocked_share=0.3):
    free = np.random.default_rng(seed).random(shape) >= blocked_share
    free[0, 0] = free[-1, -1] = True
    return free


def _free_cells(free, count, seed):
    rows, cols = np.nonzero(free)
    picked = np.random.default_rng(seed).choice(len(rows), size=count, replace=False)
    return [(int(rows[i]), int(cols[i])) for i in picked]


def test_searches_that_reuse_the_working_arrays_match_fresh_ones():
    free = _random_free(1)
    cost = (1.0 + 3.0 * np.random.default_rng(2).random(free.shape)).astype(np.float32)
    shared = SearchGrid.of(free, cost)
    cells = _free_cells(free, 24, 3)
    for start, goal in zip(cells[::2], cells[1::2], strict=True):
        try:
            fresh = astar_search(SearchGrid.of(free, cost), start, goal)
        except GoalUnreachableError:
            with pytest.raises(GoalUnreachableError):
                astar_search(shared, start, goal)
            continue
        reused = astar_search(shared, start, goal)
        assert np.array_equal(reused.cells, fresh.cells)
        assert (reused.cost, reused.expanded_nodes) == (fresh.cost, fresh.expanded_nodes)


class _ExpiresAfter(Deadline):
    """A deadline that passes at its ``checks``-th check."""

    def __init__(self, checks):
        super().__init__()
        self.left = checks

    def check(self, stage):
        self.left -= 1
        if self.left <= 0:
            raise PlanningTimeoutError(0.0, stage=stage)


def test_a_search_stopped_by_its_deadline_or_without_a_path_leaves_clean_arrays(monkeypatch):
    monkeypatch.setattr(astar, "_CHUNK_EXPANSIONS", 5)
    free = np.ones((60, 60), dtype=bool)
    grid = SearchGrid.of(free)
    with pytest.raises(PlanningTimeoutError):
        astar_search(grid, (0, 0), (59, 59), deadline=_ExpiresAfter(3))
    walled = free.copy()
    walled[:, 30] = False
    walled_grid = SearchGrid.of(walled, scratch=grid.scratch)
    with pytest.raises(GoalUnreachableError):
        astar_search(walled_grid, (0, 0), (0, 59))
    with grid.scratch.lend() as scratch:
        assert not scratch.slot.any() and not scratch.state[:2].any()
    again = astar_search(grid, (0, 0), (59, 59))
    assert np.array_equal(again.cells, astar_search(free, (0, 0), (59, 59)).cells)


def test_concurrent_searches_on_one_grid_each_get_their_own_arrays():
    free = _random_free(4, shape=(150, 150), blocked_share=0.2)
    grid = SearchGrid.of(free)
    cells = _free_cells(free, 16, 5)
    pairs = list(zip(cells[::2], cells[1::2], strict=True))

    def lengths(_):
        out = []
        for start, goal in pairs:
            try:
                out.append(astar_search(grid, start, goal).length_cells)
            except GoalUnreachableError:
                out.append(math.inf)
        return out

    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lengths, range(8)))
    assert all(result == results[0] for result in results)
    assert results[0] == lengths(None)


def test_a_timed_search_with_more_states_than_the_set_gets_fresh_arrays():
    scratch = TimedScratch.of_size(cells=10, states=20)
    own = scratch.started(3, 1.5, 20)
    assert own is scratch.search and scratch.search.slot[3] == 1
    scratch.clean()
    fresh = scratch.started(3, 1.5, 50)
    assert fresh.states == 50 and fresh.slot[3] == 1 and fresh.g[3] == 0.0
    assert fresh.arrive[3] == 1.5 and int(fresh.slot.sum()) == 1
    assert not scratch.search.slot.any()  # the set's own arrays stay clean
