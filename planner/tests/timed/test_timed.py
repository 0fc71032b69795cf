"""Time-aware planning among movers: plans that keep their separation, wait, or say why not.

Every plan is checked exactly: separation at every instant, static clearance, legal timing and
waits. The safe intervals the search reads are test_safe_intervals.py's.
"""

import math

import numpy as np
import pytest
import shapely

import planner.timed.search
from planner import (
    NoSafePlanError,
    PlannerConfig,
    Track,
    UAVConfig,
    build_map,
    plan,
    potential_cost,
)
from planner.core.config import Algorithm, CorridorConfig, TimeAwareConfig
from planner.core.deadline import Deadline
from planner.core.errors import BeyondHorizonError, GoalUnreachableError, PlanningTimeoutError
from planner.moving.separation import closest_approach
from planner.problem.problem import PlanningProblem
from planner.search.astar import astar_search
from planner.search.corridor import corridor_search
from planner.tests.timed.search_alone import CORRIDOR, REQUIRED, UAV, search_alone
from planner.timed.pipeline import plan_timed
from planner.timed.search import timed_search


def _assert_valid(result, city, tracks, uav=UAV):
    """Separation at every instant (exact), static clearance, legal timing and waits."""
    times, points = result.path.times_s, result.path.points
    assert np.all(np.diff(times) >= 0)
    steps = np.hypot(*np.diff(points, axis=0).T)
    spans = np.diff(times)
    moving = steps > 0
    assert np.all(steps[moving] <= uav.speed_mps * spans[moving] + 1e-9)
    if not uav.can_hover:
        assert np.all(moving)
    assert result.metrics.min_clearance_m >= uav.required_clearance_m - 1e-9
    for track in tracks:
        distance, _ = closest_approach(result.path, track)
        assert distance >= uav.required_clearance_m + track.radius_m - 1e-6
        dense = np.linspace(times[0], times[-1], 4001)
        path = np.column_stack([np.interp(dense, times, points[:, i]) for i in range(2)])
        sampled = np.hypot(*(path - track.position_at(dense)).T).min()
        assert sampled >= distance - 1e-9


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("weighted", [False, True])
@pytest.mark.parametrize("walled_in_mover", [False, True])
@pytest.mark.parametrize("corridor", [None, CorridorConfig()])
def test_without_movers_near_it_is_the_static_astar(
    seed, weighted, walled_in_mover, corridor, monkeypatch
):
    """No movers: the static A* itself runs; a mover that reaches no free cell: SIPP's kernel
    runs (the static shortcut is made to fail) and finds the same path at the same cost. With
    a corridor both search its band first, as the static corridor search does."""
    rng = np.random.default_rng(seed)
    blocks = [[(16, 16), (34, 16), (34, 34), (16, 34)]]  # a mover in it reaches no free cell
    while len(blocks) < 9:
        x, y = rng.uniform(2, 44, 2)
        w, h = rng.uniform(1, 5, 2)
        if x + w < 14 or x > 36 or y + h < 14 or y > 36:
            blocks.append([(x, y), (x + w, y), (x + w, y + h), (x, y + h)])
    city = build_map(blocks, bounds=(0, 0, 50, 50), resolution=0.5)
    free = city.free_mask(REQUIRED)
    cells = np.argwhere(free)
    a, b = cells[rng.choice(len(cells), 2, replace=False)]
    start, goal = city.grid.centers_of(np.array([a, b]))
    cost = potential_cost(PlannerConfig(potential_weight=20.0), REQUIRED) if weighted else None
    multiplier = city.cost_multiplier(cost) if cost else None
    static = astar_search(free, tuple(a), tuple(b), cost_multiplier=multiplier)
    if corridor is not None:
        grid, blocks = (
            city.search_grid(REQUIRED, cost),
            city.search_blocks(REQUIRED, cost, corridor.block_cells),
        )
        static = corridor_search(grid, blocks, tuple(a), tuple(b), corridor.band_blocks).path
    movers = []
    if walled_in_mover:
        movers = [Track.constant_velocity("walled", 0.5, 0.0, (25.0, 25.0), (0.0, 0.0))]
        monkeypatch.setattr(planner.timed.search, "_static_search", None)
    weight = 20.0 if weighted else None
    timed = search_alone(city, tuple(start), tuple(goal), movers, weight, corridor=corridor)
    assert timed.cells.tolist() == static.cells.tolist()
    assert timed.cost == static.cost
    length = np.hypot(*np.diff(timed.path.points, axis=0).T).sum()
    assert timed.path.end_s == pytest.approx(length / UAV.speed_mps)


def test_head_on_in_a_corridor_steps_aside_and_waits():
    city = build_map(CORRIDOR, bounds=(0, 0, 40, 11), resolution=0.5)
    oncoming = Track.constant_velocity("h", 0.5, 0.0, (38.0, 5.5), (-2.0, 0.0))
    problem = PlanningProblem(city, (2.0, 5.5), (38.0, 5.5), moving_obstacles=(oncoming,))
    result = plan_timed(problem)
    _assert_valid(result, city, [oncoming])
    assert result.reached
    assert result.metrics.wait_s > 0
    assert result.metrics.separations[0].obstacle_id == "h"
    assert result.metrics.min_separation_m == result.metrics.separations[0].distance_m
    assert result.metrics.arrival_s == result.times_s[-1]
    # ignoring it would have hit it head-on
    static = plan(city, (2.0, 5.5), (38.0, 5.5))
    assert closest_approach(static.path, oncoming)[0] < 0.5


def test_a_crossing_mover_in_a_narrow_gap_is_waited_for():
    # a wall at x in [19, 22] with a 4 m gap; a mover sits in the gap until t = 6, then leaves
    walls = [[(19, 0), (22, 0), (22, 7.5), (19, 7.5)], [(19, 11.5), (22, 11.5), (22, 20), (19, 20)]]
    city = build_map(walls, bounds=(0, 0, 40, 20), resolution=0.5)
    blocker = Track.from_samples("b", 1.0, [(6.0, (20.5, 9.5)), (8.0, (20.5, -10.0))])
    result = plan(city, (2.0, 9.5), (38.0, 9.5), moving_obstacles=[blocker])
    _assert_valid(result, city, [blocker])
    assert result.metrics.wait_s > 0
    assert result.metrics.arrival_s > 36.0 / UAV.speed_mps + 1.0


def test_the_search_pauses_by_the_cost_of_its_expansions_and_finds_the_same(monkeypatch):
    """Each kernel call makes what ``next_chunk`` allows (the deadline is checked between
    calls); however small the calls, the search finds the same path with the same work."""
    city = build_map(CORRIDOR, bounds=(0, 0, 40, 11), resolution=0.5)
    oncoming = Track.constant_velocity("h", 0.5, 0.0, (38.0, 5.5), (-2.0, 0.0))
    problem = PlanningProblem(city, (2.0, 5.5), (38.0, 5.5), moving_obstacles=(oncoming,))
    whole = timed_search(problem, problem.packed_movers())
    budgets = []
    real_expand = planner.timed.search.expand

    def counted(*args, budget, **named):
        budgets.append(budget)
        return real_expand(*args, budget=budget, **named)

    monkeypatch.setattr(planner.timed.search, "expand", counted)
    monkeypatch.setattr(planner.timed.search, "next_chunk", lambda expanded, took_s: 16)
    chunked = timed_search(problem, problem.packed_movers())
    assert chunked.path.points.tolist() == whole.path.points.tolist()
    assert chunked.path.times_s.tolist() == whole.path.times_s.tolist()
    assert chunked.expanded_nodes == whole.expanded_nodes > 256
    assert budgets[0] == 256 and set(budgets[1:]) == {16}
    assert len(budgets) >= (whole.expanded_nodes - 256) // 16


def test_without_hovering_there_are_no_waits():
    city = build_map([], bounds=(0, 0, 40, 20), resolution=0.5)
    crossing = Track.constant_velocity("c", 1.0, 0.0, (20.0, -5.0), (0.0, 2.0))
    uav = UAVConfig(can_hover=False)
    result = plan(city, (2.0, 10.0), (38.0, 10.0), uav=uav, moving_obstacles=[crossing])
    _assert_valid(result, city, [crossing], uav)
    assert result.metrics.wait_s == 0


def test_a_mover_parked_on_the_goal_is_no_safe_plan():
    city = build_map([], bounds=(0, 0, 30, 10), resolution=1.0)
    samples = [(0.0, (25.5, 5.5)), (10.0, (27.5, 5.5)), (11.0, (27.5, 5.5))]  # then holds
    parked = Track.from_samples("parked", 1.0, samples)
    with pytest.raises(NoSafePlanError) as caught:
        plan(city, (2.5, 5.5), (27.5, 5.5), moving_obstacles=[parked])
    assert caught.value.obstacle_id == "parked"
    assert caught.value.time_s is not None
    assert caught.value.code == "no_safe_plan"


def test_a_route_longer_than_the_horizon_is_beyond_it_whatever_moves():
    """25 m at 1 m/s is 25 s: past a horizon of 10 s, with movers (the reason is the horizon,
    named as such) or without (nothing to keep the separation from: no horizon applies)."""
    city = build_map([], bounds=(0, 0, 30, 10), resolution=1.0)
    config = PlannerConfig(time_aware=TimeAwareConfig(horizon_s=10.0))
    slow = UAVConfig(speed_mps=1.0)
    far = Track.from_samples("far", 0.5, [(0.0, (29.0, 0.5)), (1.0, (29.0, 0.5))])
    problem = PlanningProblem(city, (2.5, 5.5), (27.5, 5.5), slow, config, moving_obstacles=(far,))
    with pytest.raises(BeyondHorizonError) as caught:
        plan_timed(problem)
    assert caught.value.obstacle_id is None and caught.value.code == "no_safe_plan"
    assert caught.value.arrival_s == pytest.approx(25.0, abs=0.5)
    assert "horizon of 10 s" in str(caught.value)
    alone = plan_timed(PlanningProblem(city, (2.5, 5.5), (27.5, 5.5), slow, config))
    assert alone.reached and alone.metrics.arrival_s == pytest.approx(25.0)


def test_deadline_stops_the_time_aware_search():
    city = build_map([], bounds=(0, 0, 30, 10), resolution=1.0)
    mover = Track.constant_velocity("m", 1.0, 0.0, (15.0, 0.0), (0.0, 1.0))
    with pytest.raises(PlanningTimeoutError):
        plan(city, (2.5, 5.5), (27.5, 5.5), moving_obstacles=[mover], deadline=Deadline.after(0))


def test_deterministic():
    city = build_map(CORRIDOR, bounds=(0, 0, 40, 11), resolution=0.5)
    tracks = [
        Track.constant_velocity("a", 0.5, 0.0, (38.0, 5.5), (-2.0, 0.0)),
        Track.constant_velocity("b", 0.5, 3.0, (10.0, 3.5), (1.0, 0.5)),
    ]
    first = plan(city, (2.0, 5.5), (38.0, 5.5), moving_obstacles=tracks)
    second = plan(city, (2.0, 5.5), (38.0, 5.5), moving_obstacles=tracks)
    assert first.waypoints.tolist() == second.waypoints.tolist()
    assert first.times_s.tolist() == second.times_s.tolist()


@pytest.mark.parametrize(
    "algorithm", [Algorithm.ASTAR_APF, Algorithm.ASTAR_SMOOTH, Algorithm.ASTAR]
)
@pytest.mark.parametrize("seed", range(8))
def test_random_movers_keep_separation(seed, algorithm):
    rng = np.random.default_rng(100 + seed)
    blocks = [[(12, 4), (16, 4), (16, 10), (12, 10)], [(24, 12), (28, 12), (28, 18), (24, 18)]]
    city = build_map(blocks, bounds=(0, 0, 40, 22), resolution=0.5)
    tracks = []
    for k in range(int(rng.integers(1, 8))):
        start = rng.uniform((0, 0), (40, 22))
        velocity = rng.uniform(-6, 6, 2)
        if k % 3 == 0:
            turn = start + velocity * 3.0
            samples = [(0.0, start), (3.0, turn), (6.0, turn + rng.uniform(-15, 15, 2))]
            tracks.append(Track.from_samples(f"t{k}", 0.5, samples))
        else:
            tracks.append(Track.constant_velocity(f"c{k}", 0.5, 0.0, start, velocity))
    config = PlannerConfig(algorithm=algorithm)
    try:
        result = plan(city, (2.0, 11.0), (38.0, 11.0), config=config, moving_obstacles=tracks)
    except NoSafePlanError:
        return
    _assert_valid(result, city, tracks)


def test_metrics_defaults_without_movers():
    city = build_map([], bounds=(0, 0, 10, 10))
    result = plan(city, (1.5, 1.5), (8.5, 8.5))
    assert result.metrics.min_separation_m == math.inf
    assert result.metrics.separations == ()
    assert result.metrics.wait_s == 0
    assert result.metrics.arrival_s == pytest.approx(result.times_s[-1])


def test_start_at_a_cell_centre_next_to_a_mover():
    city = build_map([], bounds=(0, 0, 30, 10), resolution=1.0)
    mover = Track.constant_velocity("m", 0.5, 0.0, (5.5, 0.5), (0.0, 0.5))
    result = plan(city, (2.5, 5.5), (27.5, 5.5), moving_obstacles=[mover])
    _assert_valid(result, city, [mover])


def test_apf_among_movers_is_reactive_and_measured():
    city = build_map([], bounds=(0, 0, 40, 20), resolution=0.5)
    oncoming = Track.constant_velocity("o", 0.5, 0.0, (35.0, 10.0), (-3.0, 0.0))
    result = plan(city, (5.0, 10.0), (35.0, 10.0), algorithm="apf", moving_obstacles=[oncoming])
    assert result.algorithm == "apf"
    assert result.status.value == "reached"
    distance, when = closest_approach(result.path, oncoming)
    assert result.metrics.separations[0].distance_m == pytest.approx(distance)
    assert distance > 0.5 + 0.5  # it steered round the oncoming mover (no guarantee beyond)


def test_a_goal_closed_in_by_static_obstacles_is_unreachable_not_unsafe():
    # A courtyard with no way in: the movers are not why no plan exists, so the error says so.
    court = shapely.Polygon(
        [(10, 10), (30, 10), (30, 30), (10, 30)], [[(15, 15), (25, 15), (25, 25), (15, 25)]]
    )
    city = build_map([court], bounds=(0, 0, 40, 40), resolution=0.5)
    mover = Track.constant_velocity("far", 1.0, 0.0, (38.0, 38.0), (0.0, 0.0))
    with pytest.raises(GoalUnreachableError):
        plan(city, (2.0, 2.0), (20.0, 20.0), moving_obstacles=[mover], deadline=Deadline.after(30))
