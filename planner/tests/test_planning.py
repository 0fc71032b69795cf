import math

import numpy as np
import pytest
import shapely

from planner import (
    GoalUnreachableError,
    InvalidMapError,
    InvalidPointError,
    MapTooLargeError,
    PlannerConfig,
    PlanningTimeoutError,
    PlanStatus,
    PointInMarginError,
    PointInObstacleError,
    PointOutOfBoundsError,
    UAVConfig,
    build_map,
    plan,
)
from planner.core.config import TautConfig
from planner.planning import astar_grid

BLOCKS = [shapely.box(x, y, x + 14, y + 14) for x in range(10, 80, 24) for y in range(10, 80, 24)]


@pytest.fixture(scope="module")
def town():
    return build_map(BLOCKS, bounds=(0, 0, 100, 100), resolution=1.0)


@pytest.mark.parametrize("algorithm", ["astar", "astar_apf"])
def test_paths_join_the_endpoints_without_touching_a_block(town, algorithm):
    result = plan(town, (4.0, 4.0), (90.0, 92.0), algorithm=algorithm)
    assert result.status is PlanStatus.REACHED
    assert result.waypoints[0].tolist() == [4.0, 4.0]
    assert result.waypoints[-1].tolist() == [90.0, 92.0]
    line = shapely.LineString(result.waypoints)
    assert not line.intersects(shapely.union_all(BLOCKS))
    assert result.metrics.min_clearance_m >= UAVConfig().required_clearance_m
    assert result.metrics.min_clearance_m == pytest.approx(
        shapely.distance(line, shapely.union_all(BLOCKS))
    )


def test_hybrid_is_clearer_than_smoothed_astar_and_hardly_longer(town):
    plain = plan(town, (4.0, 4.0), (90.0, 92.0), algorithm="astar").metrics
    smooth = plan(town, (4.0, 4.0), (90.0, 92.0), algorithm="astar_smooth").metrics
    hybrid = plan(town, (4.0, 4.0), (90.0, 92.0), algorithm="astar_apf").metrics
    assert smooth.length_m < plain.length_m
    assert hybrid.min_clearance_m >= 1.4 * smooth.min_clearance_m
    assert hybrid.mean_clearance_m > smooth.mean_clearance_m
    # the bend splits put vertices on the arcs round corners (17 here); without them the
    # hybrid has fewer waypoints than plain A*, and with them it is shorter
    unsplit = plan(
        town,
        (4.0, 4.0),
        (90.0, 92.0),
        algorithm="astar_apf",
        config=PlannerConfig(taut=TautConfig(bend_splits=0)),
    ).metrics
    assert unsplit.waypoint_count < plain.waypoint_count
    assert hybrid.length_m < unsplit.length_m


def test_the_length_rule_trades_clearance_for_length_when_it_must(town):
    # 10 m streets under a 6 m danger distance: the free hybrid keeps to the street middles
    smooth = plan(town, (4.0, 4.0), (90.0, 92.0), algorithm="astar_smooth").metrics
    free = plan(town, (4.0, 4.0), (90.0, 92.0)).metrics
    ruled = plan(town, (4.0, 4.0), (90.0, 92.0), config=PlannerConfig(max_length_ratio=1.02))
    assert free.length_m > 1.02 * smooth.length_m  # so the rule has work to do here
    assert ruled.metrics.length_m <= 1.02 * smooth.length_m + 1e-9
    assert ruled.metrics.min_clearance_m >= smooth.min_clearance_m


def test_a_lower_shortcut_cap_keeps_less_in_the_wide_streets_and_is_shorter(town):
    default = plan(town, (4.0, 4.0), (90.0, 92.0)).metrics
    capped = plan(town, (4.0, 4.0), (90.0, 92.0), config=PlannerConfig(shortcut_cap_m=2.0))
    assert capped.metrics.length_m < default.length_m - 1.0
    assert capped.metrics.mean_clearance_m < default.mean_clearance_m
    # what a shortcut keeps: its stretch's clearance up to the cap, less half a cell of slack
    assert capped.metrics.min_clearance_m >= 2.0 - 0.5 - 1e-9
    assert capped.metrics.min_clearance_m < default.min_clearance_m


def test_metrics_of_a_straight_flight_are_exact():
    city = build_map([shapely.box(0, 18, 30, 20)], bounds=(0, 0, 30, 20))
    result = plan(city, (2.5, 3.5), (27.5, 3.5), algorithm="astar_apf")
    metrics = result.metrics
    assert result.waypoints.tolist() == [[2.5, 3.5], [27.5, 3.5]]
    assert metrics.length_m == pytest.approx(25.0)
    assert metrics.min_clearance_m == pytest.approx(14.5)
    assert metrics.mean_clearance_m == pytest.approx(14.5)
    assert metrics.max_turn_deg == 0.0
    assert metrics.flight_time_s == pytest.approx(25.0 / 4.0)
    assert result.times_s.tolist() == pytest.approx([0.0, 25.0 / 4.0])
    assert metrics.expanded_nodes > 0 and metrics.planning_ms > 0


def test_pure_apf_reports_its_local_minimum(town):
    result = plan(town, (17.0, 4.0), (17.0, 96.0), algorithm="apf")
    assert result.status is PlanStatus.LOCAL_MINIMUM
    assert not result.reached
    assert result.metrics.min_clearance_m >= 1.1


def test_builds_the_map_from_obstacles_when_given_bounds():
    result = plan(BLOCKS, (4.0, 4.0), (90.0, 92.0), bounds=(0, 0, 100, 100), algorithm="astar")
    assert result.reached
    with pytest.raises(InvalidMapError, match="bounds are required"):
        plan(BLOCKS, (4.0, 4.0), (90.0, 92.0))


@pytest.mark.parametrize(
    ("start", "error", "code"),
    [
        ((-1.0, 5.0), PointOutOfBoundsError, "point_out_of_bounds"),
        ((15.0, 15.0), PointInObstacleError, "point_in_obstacle"),
        ((9.5, 15.0), PointInMarginError, "point_in_margin"),
        ((math.nan, 5.0), InvalidPointError, "invalid_point"),
        ((math.inf, 5.0), InvalidPointError, "invalid_point"),
    ],
)
def test_bad_starts_are_typed_errors(town, start, error, code):
    with pytest.raises(error) as raised:
        plan(town, start, (90.0, 92.0))
    assert raised.value.which == "start"
    assert raised.value.code == code


def test_obstacle_error_names_the_obstacle(town):
    with pytest.raises(PointInObstacleError) as raised:
        plan(town, (4.0, 4.0), (15.0, 15.0))
    assert raised.value.which == "goal" and raised.value.obstacle_id == "0"


def test_margin_error_carries_the_clearance(town):
    with pytest.raises(PointInMarginError) as raised:
        plan(town, (9.5, 15.0), (90.0, 92.0), uav=UAVConfig(radius_m=1.0))
    assert raised.value.clearance_m == pytest.approx(0.5)
    assert raised.value.required_m == pytest.approx(1.6)


def test_enclosed_goal_is_unreachable():
    courtyard = shapely.box(20, 20, 80, 80).difference(shapely.box(30, 30, 70, 70))
    city = build_map([courtyard], bounds=(0, 0, 100, 100))
    with pytest.raises(GoalUnreachableError):
        plan(city, (5.0, 5.0), (50.0, 50.0))


def test_invalid_polygons_are_repaired_or_rejected():
    bowtie = [(10, 10), (20, 20), (20, 10), (10, 20)]
    city = build_map([bowtie], bounds=(0, 0, 30, 30))
    assert city.world.obstacles[0].geometry.is_valid
    with pytest.raises(InvalidMapError) as raised:
        build_map([[(0, 0), (1, 1), (2, 2)]], bounds=(0, 0, 30, 30))
    assert raised.value.obstacle_id == "0"
    with pytest.raises(InvalidMapError, match="finite"):
        build_map([[(0, 0), (1, math.nan), (2, 0)]], bounds=(0, 0, 30, 30))


def test_bad_maps_are_rejected_before_work():
    with pytest.raises(InvalidMapError, match="min < max"):
        build_map([], bounds=(0, 0, 0, 10))
    with pytest.raises(InvalidMapError, match="resolution"):
        build_map([], bounds=(0, 0, 10, 10), resolution=0)
    with pytest.raises(MapTooLargeError) as raised:
        build_map([], bounds=(0, 0, 1000, 1000), resolution=1.0, max_cells=10_000)
    assert raised.value.cells == 1_000_000


def test_deadline_is_a_typed_error(town):
    with pytest.raises(PlanningTimeoutError):
        plan(town, (4.0, 4.0), (90.0, 92.0), config=PlannerConfig(deadline_s=0.0))


def test_the_map_is_reused_between_plans_without_rebuilding_its_fields(town):
    first = plan(town, (4.0, 4.0), (90.0, 92.0))
    fields = dict(town._derived)
    second = plan(town, (4.0, 4.0), (90.0, 92.0))
    assert np.array_equal(first.waypoints, second.waypoints)
    assert town._derived.keys() == fields.keys()
    assert all(town._derived[key] is array for key, array in fields.items())


def test_astar_grid_matches_the_octile_length_on_an_open_grid():
    cells, length = astar_grid(np.zeros((3, 8), dtype=bool), (0, 0), (2, 7))
    assert length == pytest.approx(5 + 2 * math.sqrt(2))
    assert len(cells) == 8


def test_kept_detours_are_clearer_and_not_much_longer(town):
    from planner.geometry.metrics import path_length
    from planner.problem.problem import PlanningProblem
    from planner.problem.route import grid_route
    from planner.static.detours import local_detours
    from planner.static.smoothing import segment_clearances

    problem = PlanningProblem(town, (4.0, 4.0), (90.0, 92.0))
    points, _ = grid_route(problem, 0.0)
    outcome = local_detours(problem, points)
    assert outcome.tried >= outcome.kept >= 1
    assert segment_clearances(town, outcome.points).min() > segment_clearances(town, points).min()
    assert path_length(outcome.points) <= 1.25 * path_length(points)


def test_no_path_runs_through_a_cell_centre_outside_the_bounds():
    city = build_map([], bounds=(0, 0, 10.4, 10.4), resolution=1.0)  # 11 x 11 cells
    free = city.free_mask(1.1)
    assert not free[:, 10].any() and not free[10, :].any()
    assert free[5, 9]


def test_plain_astar_does_not_go_back_through_the_start_cell():
    # the start (8, 8) joins the cell centre (7.5, 7.5), behind it on the way to (30, 30):
    # the path leaves the start straight for the next centre, never turning back
    city = build_map([shapely.box(40, 0, 50, 20)], bounds=(0, 0, 60, 60))
    result = plan(city, (8.0, 8.0), (30.0, 30.0), algorithm="astar")
    assert result.waypoints[1].tolist() != [7.5, 7.5]
    assert result.metrics.max_turn_deg < 90.0
    assert result.metrics.length_m == pytest.approx(math.dist((8, 8), (30, 30)), abs=1.0)
