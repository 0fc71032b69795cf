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
from dataclasses import replace

import numpy as np

from planner.core.config import Algorithm
from planner.core.errors import NoSafePlanError
from planner.core.timed_path import TimedPath
from planner.core.types import PlanResult, PlanStatus, Separation
from planner.geometry.metrics import SearchFacts, measure
from planner.moving.movers import MoverPack
from planner.moving.separation import min_separation, separations
from planner.problem.problem import PlanningProblem
from planner.problem.route import without_collinear
from planner.problem.zone_windows import path_meets
from planner.static.smoothing import ShortcutRules, shortcut
from planner.timed.apf_moving import apf_among_movers
from planner.timed.inputs import check_joined
from planner.timed.search import Window, timed_search
from planner.timed.smoothing import drop_straight, timed_shortcut

__all__ = ["check_ends_join", "plan_reactive", "plan_timed", "timed_result", "timed_route"]

_TOLERANCE_M = 1e-6


def check_ends_join(problem: PlanningProblem) -> None:
    """Raise :class:`~planner.core.errors.PointNotJoinedError` where no grid joins start or goal.

    Checked before a first plan, so that such an endpoint has the static route's answer, not
    :class:`NoSafePlanError`; a replan from mid-path (:mod:`planner.replan.step`) does not ask.
    """
    for point, which in ((problem.start, "start"), (problem.goal, "goal")):
        check_joined(problem, point, which)


def timed_route(
    problem: PlanningProblem, movers: MoverPack, window: Window | None = None
) -> tuple[TimedPath, int]:
    """The smoothed timed path around ``movers`` and the search's expansions.

    ``window`` keeps the search inside those cells (see :func:`timed_search`).

    Raises :class:`NoSafePlanError` where no plan keeps the separation.
    """
    found = timed_search(problem, movers, window)
    path = _smoothed(problem, movers, drop_straight(found.path))
    if not _keeps_separation(path, movers):
        worst = _worst(path, movers, problem.required_clearance_m)
        raise NoSafePlanError(
            "the time-aware path failed its exact separation check",
            obstacle_id=worst.obstacle_id,
            time_s=worst.time_s,
        )
    return path, found.expanded_nodes


def _smoothed(problem: PlanningProblem, movers: MoverPack, path: TimedPath) -> TimedPath:
    """The path's shortcuts, where they keep out of the zones with periods while they hold.

    The shortcuts know the map and the movers, not the zones' windows: a smoothed path that
    comes near a zone while it holds gives way to the search's own path.
    """
    smooth = _shortcuts(problem, movers, path)
    required = problem.required_clearance_m
    if smooth is not path and any(
        path_meets(zone, smooth, required) for zone in problem.timed_zones
    ):
        return path
    return smooth


def _shortcuts(problem: PlanningProblem, movers: MoverPack, path: TimedPath) -> TimedPath:
    """The path smoothed: static shortcuts where nothing moves, else timed ones (if kept)."""
    config = problem.config
    smoothing = config.smoothing and config.algorithm is not Algorithm.ASTAR
    if smoothing and not movers.count:
        # nothing moves: the static shortcuts (a numba kernel), flown at cruise speed
        rules = ShortcutRules(
            problem.required_clearance_m,
            config.shortcut_keeps_at_most_m,
            keep=config.shortcut_keeps,
        )
        straight = shortcut(problem.city, path.points, rules, problem.deadline).points
        return TimedPath.flown(without_collinear(straight), problem.uav.speed_mps)
    if smoothing:
        smooth = timed_shortcut(problem, movers, path)
        if _keeps_separation(smooth, movers):
            return drop_straight(smooth)
    return path


def _worst(path: TimedPath, movers: MoverPack, required_m: float) -> Separation:
    found = separations(path, movers.tracks)
    tracks = movers.tracks
    margins = [s.distance_m - required_m - t.radius_m for s, t in zip(found, tracks, strict=True)]
    return found[int(np.argmin(margins))]


def _keeps_separation(path: TimedPath, movers: MoverPack) -> bool:
    """Whether the path keeps each track's required separation (exact, in a kernel)."""
    if movers.count == 0:
        return True
    margin, _, _ = movers.margin(path)
    return margin >= -_TOLERANCE_M


def plan_timed(problem: PlanningProblem, movers: MoverPack | None = None) -> PlanResult:
    """Plan from ``problem.start`` at t = 0 around its moving obstacles; measure it exactly.

    ``movers`` are the problem's moving obstacles packed, where the caller has packed them
    already (a replanning decision does); else they are packed here, once.

    >>> from planner.problem.map_build import build_map
    >>> from planner.moving.tracks import Track
    >>> city = build_map([], bounds=(0, 0, 30, 10))
    >>> crossing = Track.constant_velocity("c", 1.0, 0.0, (15.5, -6.0), (0.0, 4.0))
    >>> problem = PlanningProblem(city, (2.5, 5.5), (27.5, 5.5), moving_obstacles=(crossing,))
    >>> result = plan_timed(problem)
    >>> result.metrics.min_separation_m >= 1.1 + 1.0, result.reached
    (True, True)
    """
    started = time.perf_counter()
    movers = problem.packed_movers() if movers is None else movers
    path, expanded = timed_route(problem, movers)
    planning_ms = (time.perf_counter() - started) * 1e3
    return timed_result(problem, movers, path, expanded, planning_ms)


def timed_result(
    problem: PlanningProblem,
    movers: MoverPack,
    path: TimedPath,
    expanded_nodes: int,
    planning_ms: float,
    status: PlanStatus = PlanStatus.REACHED,
) -> PlanResult:
    """A timed path as a plan with its exact metrics (separations from ``movers``, their clock)."""
    problem.deadline.check("measuring")
    facts = SearchFacts(planning_ms, expanded_nodes)
    metrics = measure(problem.city.world, path.points, problem.uav.speed_mps, facts)
    found = movers.separations(path)
    metrics = replace(
        metrics,
        min_separation_m=min_separation(found),
        separations=found,
        wait_s=path.wait_s,
        arrival_s=path.end_s,
    )
    return PlanResult(path, metrics, status, problem.config.algorithm.value)


def plan_reactive(problem: PlanningProblem, movers: MoverPack | None = None) -> PlanResult:
    """``apf`` among movers: the velocity-aware APF descent, reactive, with no guarantee.

    It may stop short (a local minimum) and its separations are measured, not promised.
    ``movers`` as for :func:`plan_timed`.
    """
    started = time.perf_counter()
    movers = problem.packed_movers() if movers is None else movers
    apf = problem.config.apf
    straight = float(np.hypot(*np.subtract(problem.goal, problem.start)))
    budget = min(apf.max_iterations, int(3 * straight / apf.step_m) + 200)
    run = apf_among_movers(problem, movers, 0.0, budget)
    planning_ms = (time.perf_counter() - started) * 1e3
    return timed_result(problem, movers, run.path, len(run.path.points), planning_ms, run.status)
