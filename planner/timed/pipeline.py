"""The time-aware pipeline: plan around moving obstacles, smooth in time, measure exactly.

``astar_apf`` with movers: SIPP over the potential-weighted A* cost with the movers'
velocity-aware repulsion (:mod:`planner.timed.search`), then timed shortcuts that keep both
the static clearance and the separation (:mod:`planner.timed.smoothing`), then the exact
figures: static metrics against the polygons, and the closest approach to every mover in
closed form. ``astar_smooth`` and ``astar`` use no potential (and ``astar`` no smoothing).
The plan departs at ``t = 0``; waits are two waypoints at one position.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from planner.core.config import Algorithm, GridSearch
from planner.core.errors import NoSafePlanError
from planner.core.types import PlanResult, PlanStatus, Separation
from planner.geometry.metrics import measure
from planner.moving.movers import MoverPack, path_margin
from planner.moving.separation import min_separation, separations
from planner.moving.tracks import Track
from planner.problem.problem import PlanningProblem
from planner.problem.route import without_collinear
from planner.static.smoothing import shortcut
from planner.timed.apf_moving import apf_among_movers
from planner.timed.inputs import check_joined
from planner.timed.search import TimedPath, timed_search
from planner.timed.smoothing import drop_straight, timed_shortcut

__all__ = [
    "check_ends_join",
    "plan_reactive",
    "plan_timed",
    "timed_result",
    "timed_route",
    "wait_seconds",
]

_TOLERANCE_M = 1e-6


def wait_seconds(points: np.ndarray, times: np.ndarray) -> float:
    """Time spent on zero-length segments (hovering).

    >>> wait_seconds(np.array([[0.0, 0], [0, 0], [1, 0]]), np.array([0.0, 2.5, 3.0]))
    2.5
    """
    if len(points) < 2:
        return 0.0
    still = np.hypot(*np.diff(points, axis=0).T) == 0
    return float(np.diff(times)[still].sum())


def _uses_potential(algorithm: Algorithm) -> bool:
    return algorithm is Algorithm.ASTAR_APF


def _cost(problem: PlanningProblem) -> tuple[float, float, float] | None:
    """The potential ``(danger, floor, weight)`` of the search's cost, or None without one."""
    config = problem.config
    if not (_uses_potential(config.algorithm) and config.potential_weight > 0):
        return None
    required = problem.uav.required_clearance_m
    return (config.apf.danger_distance_m, max(required, 0.1), config.potential_weight)


def check_ends_join(problem: PlanningProblem) -> None:
    """Raise :class:`~planner.core.errors.PointNotJoinedError` where no grid joins start or goal.

    Checked before a first plan, so that such an endpoint has the static route's answer, not
    :class:`NoSafePlanError`; a replan from mid-path (:mod:`planner.replan.step`) does not ask.
    """
    required, radius = problem.uav.required_clearance_m, problem.config.join_radius_cells
    for point, which in ((problem.start, "start"), (problem.goal, "goal")):
        check_joined(problem.city, point, which, required, _cost(problem), radius)


def timed_route(
    problem: PlanningProblem, window: tuple[int, int, int, int] | None = None
) -> tuple[np.ndarray, np.ndarray, int]:
    """The smoothed timed path (points, times) and the search's expansions.

    ``window`` keeps the search inside those cells (see :func:`timed_search`).

    Raises :class:`NoSafePlanError` where no plan keeps the separation.
    """
    city, uav, config = problem.city, problem.uav, problem.config
    tracks = problem.moving_obstacles
    required = uav.required_clearance_m
    cost = _cost(problem)
    found: TimedPath = timed_search(
        city, problem.start, problem.goal, tracks,
        required_m=required, speed_mps=uav.speed_mps, can_hover=uav.can_hover, cost=cost,
        config=config.time_aware, deadline=problem.deadline, window=window,
        join_radius_cells=config.join_radius_cells,
        corridor=config.corridor if config.grid_search is GridSearch.CORRIDOR else None,
    )  # fmt: skip
    points, times = drop_straight(found.points, found.times_s)
    pack = MoverPack.of(tracks, required)
    if not tracks and config.smoothing and config.algorithm is not Algorithm.ASTAR:
        # nothing moves: the static shortcuts (a numba kernel), flown at cruise speed
        straight = shortcut(
            city, points, required, config.shortcut_keeps_at_most_m, keep=config.shortcut_keeps,
            deadline=problem.deadline,
        ).points  # fmt: skip
        points = without_collinear(straight)
        steps = np.hypot(*np.diff(points, axis=0).T)
        times = np.concatenate([[0.0], np.cumsum(steps)]) / uav.speed_mps
    elif config.smoothing and config.algorithm is not Algorithm.ASTAR:
        smooth_p, smooth_t = timed_shortcut(
            city, points, times, floor_m=required, cap_m=config.shortcut_keeps_at_most_m,
            keep=config.shortcut_keeps, movers=pack,
            speed_mps=uav.speed_mps, can_hover=uav.can_hover, deadline=problem.deadline,
        )  # fmt: skip
        if _keeps_separation(smooth_t, smooth_p, pack):
            points, times = drop_straight(smooth_p, smooth_t)
    if not _keeps_separation(times, points, pack):
        worst = _worst(times, points, tracks, required)
        raise NoSafePlanError(
            "the time-aware path failed its exact separation check",
            obstacle_id=worst.obstacle_id,
            time_s=worst.time_s,
        )
    return points, times, found.expanded_nodes


def _worst(
    times: np.ndarray, points: np.ndarray, tracks: Sequence[Track], required_m: float
) -> Separation:
    found = separations(times, points, tracks)
    margins = [s.distance_m - required_m - t.radius_m for s, t in zip(found, tracks, strict=True)]
    return found[int(np.argmin(margins))]


def _keeps_separation(times: np.ndarray, points: np.ndarray, pack: MoverPack) -> bool:
    """Whether the path keeps each track's required separation (exact, in a kernel)."""
    if pack.count == 0:
        return True
    margin, _, _ = path_margin(*pack.arrays(), times, points, 0, len(times) - 1)
    return bool(margin >= -_TOLERANCE_M)


def plan_timed(
    problem: PlanningProblem, window: tuple[int, int, int, int] | None = None
) -> PlanResult:
    """Plan from ``problem.start`` at t = 0 around its moving obstacles; measure it exactly.

    ``window`` (rows and columns of the grid, end excluded) keeps the search inside it.

    >>> from planner.problem.maps import build_map
    >>> city = build_map([], bounds=(0, 0, 30, 10))
    >>> crossing = Track.constant_velocity("c", 1.0, 0.0, (15.5, -6.0), (0.0, 4.0))
    >>> problem = PlanningProblem(city, (2.5, 5.5), (27.5, 5.5), moving_obstacles=(crossing,))
    >>> result = plan_timed(problem)
    >>> result.metrics.min_separation_m >= 1.1 + 1.0, result.reached
    (True, True)
    """
    started = time.perf_counter()
    points, times, expanded = timed_route(problem, window)
    planning_ms = (time.perf_counter() - started) * 1e3
    return timed_result(problem, points, times, expanded, planning_ms)


def timed_result(
    problem: PlanningProblem,
    points: np.ndarray,
    times: np.ndarray,
    expanded_nodes: int,
    planning_ms: float,
    status: PlanStatus = PlanStatus.REACHED,
) -> PlanResult:
    """A timed path as a plan with its exact metrics (separations on its own clock)."""
    problem.deadline.check("measuring")
    tracks = problem.moving_obstacles
    metrics = measure(
        problem.city.world, points, speed_mps=problem.uav.speed_mps, planning_ms=planning_ms,
        expanded_nodes=expanded_nodes,
    )  # fmt: skip
    found = MoverPack.of(tracks, problem.uav.required_clearance_m).separations(times, points)
    metrics = replace(
        metrics,
        min_separation_m=min_separation(found),
        separations=found,
        wait_s=wait_seconds(points, times),
        arrival_s=float(times[-1]),
    )
    return PlanResult(points, times, metrics, status, problem.config.algorithm.value)


def plan_reactive(problem: PlanningProblem) -> PlanResult:
    """``apf`` among movers: the velocity-aware APF descent, reactive, with no guarantee.

    It may stop short (a local minimum) and its separations are measured, not promised.
    """
    started = time.perf_counter()
    config, uav = problem.config, problem.uav
    required = uav.required_clearance_m
    straight = float(np.hypot(*np.subtract(problem.goal, problem.start)))
    run = apf_among_movers(
        problem.city, problem.start, 0.0, problem.goal,
        MoverPack.of(problem.moving_obstacles, required), apf=config.apf,
        time_aware=config.time_aware, required_m=required, speed_mps=uav.speed_mps,
        max_steps=min(config.apf.max_iterations, int(3 * straight / config.apf.step_m) + 200),
    )  # fmt: skip
    planning_ms = (time.perf_counter() - started) * 1e3
    return timed_result(problem, run.points, run.times_s, len(run.points), planning_ms, run.status)
