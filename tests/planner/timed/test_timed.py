import math

import numpy as np
import pytest
import shapely

import planner.timed.search
from planner import NoSafePlanError, PlannerConfig, TimedPath, Track, UAVConfig, build_map, plan
from planner.core.config import Algorithm, CorridorConfig, GridSearch, TimeAwareConfig
from planner.core.deadline import Deadline
from planner.core.errors import BeyondHorizonError, GoalUnreachableError, PlanningTimeoutError
from planner.moving.movers import MoverPack, path_margin
from planner.moving.separation import closest_approach
from planner.problem.problem import PlanningProblem
from planner.search.astar import astar_search
from planner.search.corridor import corridor_search
from planner.timed.pipeline import plan_timed
from planner.timed.search import timed_search

UAV = UAVConfig()
REQUIRED = UAV.required_clearance_m
CORRIDOR = [[(0, 0), (40, 0), (40, 2), (0, 2)], [(0, 9), (40, 9), (40, 11), (0, 11)]]


def _search(city, start, goal, tracks, weight=None, corridor=None):
    """The search alone; ``weight`` the potential's (``astar_apf``), else none (``astar``)."""
    config = PlannerConfig(
        algorithm=Algorithm.ASTAR if weight is None else Algorithm.ASTAR_APF,
        potential_weight=weight or 0.0,
        grid_search=GridSearch.FULL if corridor is None else GridSearch.CORRIDOR,
        corridor=corridor or CorridorConfig(),
    )
    problem = PlanningProblem(city, start, goal, UAV, config, moving_obstacles=tuple(tracks))
    return timed_search(problem, problem.packed_movers())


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
    cost = (6.0, REQUIRED, 20.0) if weighted else None  # the potential of a weight of 20
    multiplier = city.cost_multiplier(*cost) if cost else None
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
    timed = _search(city, tuple(start), tuple(goal), movers, weight, corridor=corridor)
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

    def counted(*args):
        budgets.append(args[-1])
        return real_expand(*args)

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


def test_kernel_margin_matches_the_closed_form():
    rng = np.random.default_rng(3)
    for _ in range(100):
        times = np.cumsum(rng.uniform(0.0, 2.0, 5))
        points = rng.uniform(-10, 10, (5, 2))
        samples = [
            (float(t), p)
            for t, p in zip(
                np.cumsum(rng.uniform(0.1, 3.0, 3)) - 1.0, rng.uniform(-10, 10, (3, 2)), strict=True
            )
        ]
        track = Track.from_samples("r", 0.7, samples)
        pack = MoverPack.of([track], 1.1)
        margin, k, when = path_margin(*pack.arrays(), times, points, 0, len(times) - 1)
        assert pack.margin(TimedPath(points, times)) == (margin, k, when)
        distance, _ = closest_approach(TimedPath(points, times), track)
        assert k == 0
        assert margin == pytest.approx(distance - 1.8, abs=1e-9)


def test_kernel_separations_match_the_closed_form():
    from planner.moving.separation import separations

    rng = np.random.default_rng(5)
    for _ in range(50):
        times = np.cumsum(rng.uniform(0.0, 2.0, int(rng.integers(1, 6))))
        points = rng.uniform(-10, 10, (len(times), 2))
        tracks = [
            Track.from_samples(f"r{k}", 0.7, [(float(t), p) for t, p in zip(
                np.cumsum(rng.uniform(0.1, 3.0, 3)) - 1.0, rng.uniform(-10, 10, (3, 2)),
                strict=True,
            )])
            for k in range(3)
        ]  # fmt: skip
        path = TimedPath(points, times)
        kernel = MoverPack.of(tracks, 1.1).separations(path)
        reference = separations(path, tracks)
        for ours, theirs in zip(kernel, reference, strict=True):
            assert ours.obstacle_id == theirs.obstacle_id
            assert ours.distance_m == pytest.approx(theirs.distance_m, abs=1e-9)


def test_metrics_defaults_without_movers():
    city = build_map([], bounds=(0, 0, 10, 10))
    result = plan(city, (1.5, 1.5), (8.5, 8.5))
    assert result.metrics.min_separation_m == math.inf
    assert result.metrics.separations == ()
    assert result.metrics.wait_s == 0
    assert result.metrics.arrival_s == pytest.approx(result.times_s[-1])


def test_safe_intervals_are_exact_on_a_tiny_grid():
    from planner.core.types import Bounds
    from planner.geometry.grid import Grid
    from planner.timed.intervals import resolve, safe_intervals

    grid = Grid.over(Bounds(0, 0, 3, 1), 1.0)
    # along y = 0.5 at 1 m/s from x = -5: centre (1.5, 0.5) is within 1.6 m for |x - 1.5| < 1.6
    mover = Track.constant_velocity("m", 0.5, 0.0, (-5.0, 0.5), (1.0, 0.0))
    found = safe_intervals(MoverPack.of([mover], REQUIRED), grid, 0.0, 0.0)
    cell = 1 * 5 + 2  # padded (1, 2): the middle cell
    assert found.status.tolist() == [0] * 15  # nothing is computed before it is asked for
    status = resolve(cell, 0, 1, found.arrays())
    assert status == 1 and found.status[cell] == 1
    lo, hi = found.records[status - 1]
    assert found.lower[lo:hi].tolist() == pytest.approx([0.0, 6.5 + 1.6], abs=1e-5)
    assert found.upper[lo:hi].tolist() == pytest.approx([6.5 - 1.6, math.inf], abs=1e-5)
    assert found.cells[lo:hi].tolist() == [cell, cell]
    assert found.masks[status - 1].tolist() == [1, 1]  # it passes through: edge and near mover
    assert found.status.tolist().count(0) == 14  # only that cell was resolved


def test_cells_far_from_every_swept_path_are_clear_without_work():
    from planner.core.types import Bounds
    from planner.geometry.grid import Grid
    from planner.moving.pieces import BLOCK
    from planner.timed.intervals import CLEAR, resolve, safe_intervals

    grid = Grid.over(Bounds(0, 0, 64, 64), 1.0)
    # along y = 4.5 for 20 s: it never comes near the top half of the map
    mover = Track.from_samples("m", 0.5, [(0.0, (0.0, 4.5)), (20.0, (60.0, 4.5))])
    found = safe_intervals(MoverPack.of([mover], REQUIRED), grid, 0.0, 6.0)
    blocks = found.blocks.reshape(64 // BLOCK, 64 // BLOCK)
    assert blocks[:2].all() and not blocks[4:].any()
    far = (40 + 1) * 66 + 10 + 1
    assert resolve(far, 40, 10, found.arrays()) == CLEAR
    assert found.count == 0
    near = (4 + 1) * 66 + 30 + 1
    assert resolve(near, 4, 30, found.arrays()) == 1  # on its path: intervals
    assert found.count == 2


def test_a_search_that_outgrows_its_interval_room_finds_the_same_path(monkeypatch):
    import functools

    import planner.timed.search

    city = build_map(CORRIDOR, bounds=(0, 0, 40, 11), resolution=0.5)
    tracks = [Track.constant_velocity(f"m{k}", 0.5, 0.0, (8.0 + 6 * k, -2.0), (0.0, 1.0 + k / 3))
              for k in range(5)]  # fmt: skip
    roomy = _search(city, (2.0, 5.5), (38.0, 5.5), tracks)
    cramped = functools.partial(planner.timed.search.safe_intervals, room=2)
    monkeypatch.setattr(planner.timed.search, "safe_intervals", cramped)
    tight = _search(city, (2.0, 5.5), (38.0, 5.5), tracks)
    assert tight.path.points.tolist() == roomy.path.points.tolist()
    assert tight.path.times_s.tolist() == roomy.path.times_s.tolist()
    assert tight.expanded_nodes == roomy.expanded_nodes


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


def test_the_endpoint_cells_fit_however_many_intervals_they_have():
    """The endpoints are resolved before the kernel checks its room: even a tiny room holds them.

    A mover that passes the start cell again and again gives that cell one safe interval per
    pass: 600 here, more than a room of 2 records (4 intervals) or the default room's 2048.
    """
    from planner.core.types import Bounds
    from planner.geometry.grid import Grid
    from planner.timed.intervals import resolve, safe_intervals

    grid = Grid.over(Bounds(0, 0, 20, 20), 1.0)
    samples = [(0.1 * k, (2.5 + (8.0 if k % 2 else 0.0), 2.5)) for k in range(1200)]
    pacer = Track.from_samples("pacer", 0.5, samples)
    for room in (2, None):
        found = safe_intervals(MoverPack.of([pacer], 0.5), grid, 0.0, 0.0, room=room)
        start = 3 * 22 + 3  # cell (2, 2), padded
        for _ in range(4):  # start and goal, twice: as planner.timed.search resolves them
            found.status[start] = 0
            resolve(start, 2, 2, found.arrays())
            assert found.count <= len(found.lower)
        assert found.records[int(found.counts[0]) - 1, 1] - found.records[
            int(found.counts[0]) - 1, 0] >= 500  # fmt: skip


def test_a_plan_from_a_cell_with_many_safe_intervals():
    """The endpoint's intervals outnumber the pool's first room; the search arrays grow to them.

    The pacer is on the start at departure, so the answer is the typed error naming it (with
    the old room checks the search wrote past its arrays instead).
    """
    city = build_map([], bounds=(0, 0, 20, 20), resolution=1.0)
    samples = [(0.1 * k, (2.5 + (8.0 if k % 2 else 0.0), 2.5)) for k in range(1200)]
    pacer = Track.from_samples("pacer", 0.5, samples)
    with pytest.raises(NoSafePlanError) as raised:
        plan(city, (2.5, 2.5), (17.5, 17.5), moving_obstacles=[pacer])
    assert raised.value.obstacle_id == "pacer"
