"""Endpoints are valid by exact distance and join the grid by an exactly checked leg."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from planner import (
    PlannerConfig,
    PointInMarginError,
    PointNotJoinedError,
    Track,
    UAVConfig,
    build_map,
    plan,
)
from planner.problem.endpoints import join_cell, joining_cells

REQUIRED = UAVConfig().required_clearance_m
WALL = shapely.box(0.0, 0.0, 40.0, 3.0)  # its top edge at y = 3, along the grid lines
NEAR = 3.0 + REQUIRED + 0.1  # 0.1 m above the required clearance: its cell is not free
GRID_ALGORITHMS = ["astar", "astar_smooth", "astar_apf"]


@pytest.fixture(scope="module")
def walled():
    return build_map([WALL], bounds=(0, 0, 40, 20), resolution=1.0)


def _exact_clearance(waypoints):
    return shapely.distance(shapely.LineString(waypoints), WALL)


def test_the_cells_of_the_endpoints_beside_the_wall_are_not_free(walled):
    free = walled.free_mask(REQUIRED)
    assert not free[walled.grid.cell_of(2.3, NEAR)]
    assert not free[walled.grid.cell_of(37.6, NEAR)]


@pytest.mark.parametrize("algorithm", GRID_ALGORITHMS)
def test_a_start_just_above_the_clearance_beside_a_wall_plans(walled, algorithm):
    start, goal = (2.3, NEAR), (36.5, 15.5)
    result = plan(walled, start, goal, algorithm=algorithm)
    assert result.reached
    assert result.waypoints[0].tolist() == list(start)
    assert result.waypoints[-1].tolist() == list(goal)
    assert _exact_clearance(result.waypoints) >= REQUIRED
    assert result.metrics.min_clearance_m == pytest.approx(_exact_clearance(result.waypoints))


@pytest.mark.parametrize("algorithm", GRID_ALGORITHMS)
def test_a_goal_just_above_the_clearance_beside_a_wall_plans(walled, algorithm):
    start, goal = (3.5, 15.5), (37.6, NEAR)
    result = plan(walled, start, goal, algorithm=algorithm)
    assert result.reached and result.waypoints[-1].tolist() == list(goal)
    assert _exact_clearance(result.waypoints) >= REQUIRED


@pytest.mark.parametrize("algorithm", GRID_ALGORITHMS)
def test_both_endpoints_beside_the_wall_plan_with_moving_obstacles(walled, algorithm):
    parked = Track.constant_velocity("parked", 0.5, 0.0, (20.0, 18.0), (0.0, 0.0))
    start, goal = (2.3, NEAR), (37.6, NEAR)
    result = plan(walled, start, goal, algorithm=algorithm, moving_obstacles=[parked])
    assert result.reached
    assert result.waypoints[0].tolist() == list(start)
    assert result.waypoints[-1].tolist() == list(goal)
    assert _exact_clearance(result.waypoints) >= REQUIRED


def test_a_point_below_the_clearance_is_still_refused(walled):
    with pytest.raises(PointInMarginError) as raised:
        plan(walled, (2.3, 3.0 + REQUIRED - 0.01), (36.5, 15.5))
    assert raised.value.which == "start"
    assert raised.value.clearance_m == pytest.approx(REQUIRED - 0.01)


def test_the_leg_is_checked_exactly_and_goes_to_the_nearest_clear_centre(walled):
    free = walled.free_mask(REQUIRED)
    cell = join_cell(walled, (2.3, NEAR), "start", free, REQUIRED, 3.0)
    assert free[cell]
    centre = walled.grid.center_of(*cell)
    assert _exact_clearance([(2.3, NEAR), centre]) >= REQUIRED
    reached = joining_cells(walled, (2.3, NEAR), free, REQUIRED, 3.0)
    assert tuple(reached[0]) == cell
    assert all(free[tuple(c)] for c in reached)


def test_a_nearer_centre_whose_leg_crosses_an_obstacle_is_not_taken():
    pillar = shapely.box(4.0, 4.0, 5.0, 5.0)
    city = build_map([pillar], bounds=(0, 0, 12, 12), resolution=1.0)
    free = np.zeros(city.grid.shape, dtype=bool)
    free[4, 5] = True  # centre (5.5, 4.5), 3.5 m away, behind the pillar
    free[8, 2] = True  # centre (2.5, 8.5), 4.0 m away, in the open
    cells = joining_cells(city, (2.0, 4.5), free, REQUIRED, 5.0)
    assert cells.tolist() == [[8, 2]]


def test_a_valid_point_out_of_reach_of_the_grid_is_a_typed_error(walled):
    config = PlannerConfig(join_radius_cells=0.2)  # no node within 0.2 m of it
    with pytest.raises(PointNotJoinedError) as raised:
        plan(walled, (2.3, NEAR), (36.5, 15.5), config=config)
    error = raised.value
    assert error.code == "point_not_joined" and error.which == "start"
    assert error.clearance_m == pytest.approx(REQUIRED + 0.1)
    assert (error.required_m, error.radius_m, error.resolution_m) == (REQUIRED, 0.2, 1.0)
    assert "finer resolution" in str(error)


@pytest.mark.parametrize("algorithm", GRID_ALGORITHMS)
@pytest.mark.parametrize("which", ["start", "goal"])
def test_with_moving_obstacles_a_point_no_grid_joins_is_the_same_typed_error(algorithm, which):
    # the wall's top at y = 3.5, off the grid lines: the point keeps 1.15 m, its cell centre
    # (y = 4.5) 1.0 m, so neither grid holds its cell, and no other centre is within 0.5 m
    city = build_map([shapely.box(0.0, 0.0, 40.0, 3.5)], bounds=(0, 0, 40, 20), resolution=1.0)
    parked = Track.constant_velocity("parked", 0.5, 0.0, (20.0, 18.0), (0.0, 0.0))
    config = PlannerConfig(join_radius_cells=0.5)
    ends = [(2.3, 3.5 + REQUIRED + 0.05), (36.5, 15.5)][:: 1 if which == "start" else -1]
    for moving in ((), (parked,)):  # static, then time-aware: the same answer
        with pytest.raises(PointNotJoinedError) as raised:
            plan(city, *ends, algorithm=algorithm, config=config, moving_obstacles=moving)
        assert raised.value.which == which
        assert raised.value.clearance_m == pytest.approx(REQUIRED + 0.05)


def _random_town(seed):
    rng = np.random.default_rng(seed)
    corners = rng.uniform(0, 45, size=(12, 2))
    sizes = rng.uniform(1, 8, size=(12, 2))
    boxes = [shapely.box(x, y, x + w, y + h) for (x, y), (w, h) in zip(corners, sizes, strict=True)]
    return build_map(boxes, bounds=(0, 0, 50, 50), resolution=1.0), rng


def test_the_field_shortcut_gives_the_exact_answer_for_every_endpoint():
    """Valid exactly when shapely says so; joined to the first candidate whose leg is clear."""
    from planner.core.errors import PlanningError
    from planner.problem.endpoints import check_endpoint

    for seed in range(4):
        city, rng = _random_town(seed)
        free = city.free_mask(REQUIRED)
        points = np.vstack([rng.uniform(0, 50, size=(150, 2)), rng.integers(0, 50, (50, 2))])
        for x, y in points:
            exact = city.world.distances(np.array([[x, y]]))[0]
            inside = city.world.obstacle_containing(x, y) is not None
            try:
                check_endpoint(city, (x, y), "start", REQUIRED)
                valid = True
            except PlanningError:
                valid = False
            assert valid == (exact >= REQUIRED and not inside), (seed, x, y)
            if not valid:
                continue
            clear = joining_cells(city, (x, y), free, REQUIRED, 3.0)
            if len(clear):
                assert join_cell(city, (x, y), "start", free, REQUIRED, 3.0) == tuple(clear[0])
            else:
                with pytest.raises(PointNotJoinedError):
                    join_cell(city, (x, y), "start", free, REQUIRED, 3.0)
