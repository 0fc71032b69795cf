import numpy as np
import pytest
import shapely

from planner import PlannerConfig, build_map
from planner.core.deadline import Deadline
from planner.core.errors import PlanningError
from planner.core.types import PlanStatus
from planner.geometry.metrics import path_length
from planner.problem.problem import PlanningProblem
from planner.problem.route import grid_route
from planner.static.apf import Descent, apf_descend
from planner.static.detours import CANNOT_GAIN, KEPT, danger_runs, local_detours
from planner.static.smoothing import segment_clearances

BLOCKS = [shapely.box(x, y, x + 14, y + 14) for x in range(10, 80, 24) for y in range(10, 80, 24)]


@pytest.fixture(scope="module")
def town():
    return build_map(BLOCKS, bounds=(0, 0, 100, 100), resolution=1.0)


def _full_descent_detours(problem, points):
    """The detours a descent kept before it could stop early: run to the end, then judge."""
    config, city = problem.config, problem.city
    clearance = segment_clearances(city, points)
    pieces, done = [], 0
    for entry, exit_ in danger_runs(clearance, config.apf.danger_distance_m):
        original = points[entry : exit_ + 1]
        length = path_length(original)
        bound = int(config.detour_max_stretch * length / 0.25) + 10
        descent = Descent(config.apf, problem.required_clearance_m, bound)
        run = apf_descend(city, tuple(original[0]), tuple(original[-1]), descent)
        needed = max(problem.required_clearance_m, clearance[entry:exit_].min() + 0.05)
        if (
            run.status is PlanStatus.REACHED
            and path_length(run.points) <= config.detour_max_stretch * length
            and segment_clearances(city, run.points).min() >= needed
        ):
            pieces += [points[done:entry], run.points]
            done = exit_ + 1
    return np.vstack([*pieces, points[done:]])


@pytest.mark.parametrize(("goal", "scale"), [((90.0, 92.0), 0.0), ((92.0, 40.0), 1.0)])
def test_stopping_a_descent_early_keeps_exactly_the_detours_a_full_one_keeps(town, goal, scale):
    problem = PlanningProblem(
        town, (4.0, 4.0), goal, config=PlannerConfig(), deadline=Deadline.never()
    )
    points, _ = grid_route(problem, scale)
    outcome = local_detours(problem, points)
    assert outcome.kept >= 1
    assert np.array_equal(outcome.points, _full_descent_detours(problem, points))


def test_a_run_whose_entry_is_too_close_is_not_descended(town):
    problem = PlanningProblem(town, (4.0, 4.0), (90.0, 92.0), deadline=Deadline.never())
    run = np.array([[8.5, 12.0], [7.0, 13.0], [8.5, 14.0]])  # entry 1.5 m from a block
    outcome = local_detours(problem, run)
    assert outcome.outcomes.tolist() == [CANNOT_GAIN]
    assert (outcome.tried, outcome.kept, outcome.descended) == (1, 0, 0)
    assert np.array_equal(outcome.points, run)


def _random_town(seed):
    rng = np.random.default_rng(seed)
    corners = rng.uniform(0, 110, size=(30, 2))
    sizes = rng.uniform(3, 14, size=(30, 2))
    boxes = [shapely.box(x, y, x + w, y + h) for (x, y), (w, h) in zip(corners, sizes, strict=True)]
    return build_map(boxes, bounds=(0, 0, 120, 120), resolution=1.0), rng


def test_the_kernel_keeps_exactly_the_detours_judging_each_full_descent_keeps():
    """Seeded towns: the kernel keeps what a full descent and a full check of each run keep."""
    seen = set()
    for seed in range(5):
        city, rng = _random_town(seed)
        free = np.argwhere(city.free_mask(1.1))
        for _ in range(3):
            start, goal = city.grid.centers_of(free[rng.choice(len(free), size=2)])
            problem = PlanningProblem(city, tuple(start), tuple(goal), deadline=Deadline.never())
            try:
                points, _ = grid_route(problem, 1.0)
            except PlanningError:
                continue
            outcome = local_detours(problem, points)
            assert np.array_equal(outcome.points, _full_descent_detours(problem, points))
            seen.update(outcome.outcomes.tolist())
    assert KEPT in seen and len(seen) > 1  # detours kept and detours refused
