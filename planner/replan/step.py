"""One replanning decision: find a predicted loss of separation ahead, and fix it.

A plan here is a timed path on the simulation's clock (absolute seconds). The check looks at the
part of it within the horizon against the predicted tracks (exact, closed form). A fix is
first a local APF detour among the movers (:mod:`planner.timed.apf_moving`) that rejoins the plan
after the conflict, accepted only if it keeps the static clearance and, over the horizon, the
separation (both checked exactly); else a time-aware plan (:mod:`planner.timed.pipeline`) from the
current position and time to the plan's point a little past the conflict, searched in a window
around that stretch, then the plan's rest (checked the same way); else a fresh time-aware plan
to the goal.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from planner.core.errors import NoSafePlanError
from planner.core.types import PlanResult, PlanStatus
from planner.moving.movers import MoverPack, path_margin
from planner.moving.separation import closest_approach, first_loss, motion_between
from planner.moving.tracks import Track
from planner.problem.problem import PlanningProblem
from planner.static.smoothing import segment_clearances
from planner.timed.apf_moving import apf_among_movers
from planner.timed.pipeline import plan_timed, timed_result, timed_route
from planner.timed.smoothing import drop_straight, timed_shortcut

__all__ = ["Conflict", "ReplanReason", "find_conflict", "fix_conflict", "rebased"]

_MIN_REJOIN_S = 4.0
_LOCAL_AHEAD_S = 12.0  # a local replan rejoins the plan this long after the conflict
_LOCAL_MARGIN_M = 40.0  # and searches this far around the stretch it replaces


@dataclass(frozen=True)
class Conflict:
    """A predicted loss of separation: with which obstacle, when it starts, how close it gets."""

    obstacle_id: str
    time_s: float
    distance_m: float


@dataclass(frozen=True)
class ReplanReason:
    """Why a plan changed and how: ``method`` is ``"apf_detour"`` or ``"replan"``.

    ``obstacle_id`` is ``None`` (and the conflict fields NaN) when the vehicle left its plan.
    """

    obstacle_id: str | None
    conflict_time_s: float
    predicted_distance_m: float
    method: str
    took_ms: float


def find_conflict(
    times: np.ndarray,
    points: np.ndarray,
    tracks: Sequence[Track],
    pack: MoverPack,
    now_s: float,
    horizon_s: float,
) -> Conflict | None:
    """The worst predicted loss of separation on the plan within ``[now, now + horizon]``."""
    if not tracks:
        return None
    window_t, window_p = motion_between(times, points, now_s, now_s + horizon_s)
    margin, k, _ = path_margin(*pack.arrays(), window_t, window_p, 0, len(window_t) - 1)
    if margin >= 0:
        return None
    track = tracks[k]
    required = float(pack.required_m[k])
    start = first_loss(window_t, window_p, track, required)
    distance, when = closest_approach(window_t, window_p, track)
    return Conflict(track.id, when if start is None else start, distance)


def rebased(result: PlanResult, now_s: float) -> PlanResult:
    """A plan made from t = 0 moved onto the clock at ``now_s``."""
    moved = tuple(replace(s, time_s=s.time_s + now_s) for s in result.metrics.separations)
    metrics = replace(result.metrics, arrival_s=result.metrics.arrival_s + now_s, separations=moved)
    return replace(result, times_s=result.times_s + now_s, metrics=metrics)


def _detour(
    problem: PlanningProblem,
    times: np.ndarray,
    points: np.ndarray,
    conflict: Conflict,
    position: np.ndarray,
    now_s: float,
    pack: MoverPack,
    horizon_s: float,
) -> tuple[np.ndarray, np.ndarray] | None:
    """An APF detour that rejoins the plan after the conflict, if it is valid; else None."""
    uav, config = problem.uav, problem.config
    required = uav.required_clearance_m
    rejoin_s = max(_MIN_REJOIN_S, 2 * config.time_aware.danger_distance_m / uav.speed_mps)
    rejoin_t = min(conflict.time_s + rejoin_s, float(times[-1]))
    target = np.array([np.interp(rejoin_t, times, points[:, i]) for i in range(2)])
    straight = float(np.hypot(*(target - position)))
    if straight < config.apf.step_m:
        return None
    run = apf_among_movers(
        problem.city, tuple(position), now_s, tuple(target), pack,
        apf=config.apf, time_aware=config.time_aware, required_m=required,
        speed_mps=uav.speed_mps, max_steps=int(3 * straight / config.apf.step_m) + 40,
    )  # fmt: skip
    if run.status is not PlanStatus.REACHED:
        return None
    if segment_clearances(problem.city, run.points).min() < required:
        return None
    new_t, new_p = _rejoined(times, points, run.times_s, run.points, rejoin_t, uav.can_hover)
    window_t, window_p = motion_between(new_t, new_p, now_s, now_s + horizon_s)
    margin, _, _ = path_margin(*pack.arrays(), window_t, window_p, 0, len(window_t) - 1)
    if margin < 0:
        return None
    new_p, new_t = timed_shortcut(
        problem.city, new_p, new_t, floor_m=required, cap_m=config.shortcut_keeps_at_most_m,
        keep=config.shortcut_keeps, movers=pack, speed_mps=uav.speed_mps,
        can_hover=uav.can_hover, deadline=problem.deadline,
    )  # fmt: skip
    return drop_straight(new_p, new_t)


def _rejoined(
    times: np.ndarray,
    points: np.ndarray,
    piece_t: np.ndarray,
    piece_p: np.ndarray,
    rejoin_t: float,
    can_hover: bool,
) -> tuple[np.ndarray, np.ndarray]:
    """A new piece that ends on the plan at its point of ``rejoin_t``, then the plan's rest.

    Early, a hovering vehicle waits there for the plan's time; late, the rest moves later.
    """
    later = times > rejoin_t
    arrive = float(piece_t[-1])
    rest_t, rest_p = times[later], points[later]
    pieces_t, pieces_p = [piece_t], [piece_p]
    if arrive <= rejoin_t and can_hover:
        pieces_t.append(np.array([rejoin_t]))
        pieces_p.append(piece_p[-1:])
    else:
        rest_t = rest_t + (arrive - rejoin_t)
    return np.concatenate([*pieces_t, rest_t]), np.vstack([*pieces_p, rest_p])


def _local_replan(
    problem: PlanningProblem,
    times: np.ndarray,
    points: np.ndarray,
    conflict: Conflict,
    position: np.ndarray,
    now_s: float,
    tracks: Sequence[Track],
    pack: MoverPack,
    horizon_s: float,
) -> tuple[np.ndarray, np.ndarray] | None:
    """A time-aware plan to a point of the plan past the conflict, then the plan's rest.

    The search stays in a window around the stretch it replaces; None if it finds nothing or
    the result loses separation within the horizon.
    """
    rejoin_t = min(conflict.time_s + _LOCAL_AHEAD_S, float(times[-1]))
    _, span_p = motion_between(times, points, now_s, rejoin_t)
    target = span_p[-1]
    grid = problem.city.grid
    low = np.minimum(span_p.min(axis=0), position) - _LOCAL_MARGIN_M
    high = np.maximum(span_p.max(axis=0), position) + _LOCAL_MARGIN_M
    first, last = grid.cell_of(*low), grid.cell_of(*high)
    window = (first[0], last[0] + 1, first[1], last[1] + 1)
    shifted = tuple(track.shifted(-now_s) for track in tracks)
    local = replace(
        problem, start=(float(position[0]), float(position[1])),
        goal=(float(target[0]), float(target[1])), moving_obstacles=shifted,
    )  # fmt: skip
    try:
        piece_p, piece_t, _ = timed_route(local, window)
    except NoSafePlanError:
        return None
    new_t, new_p = _rejoined(
        times, points, piece_t + now_s, piece_p, rejoin_t, problem.uav.can_hover
    )
    window_t, window_p = motion_between(new_t, new_p, now_s, now_s + horizon_s)
    margin, _, _ = path_margin(*pack.arrays(), window_t, window_p, 0, len(window_t) - 1)
    return (new_p, new_t) if margin >= 0 else None


def fix_conflict(
    problem: PlanningProblem,
    plan: PlanResult | None,
    conflict: Conflict | None,
    position: Sequence[float] | np.ndarray,
    now_s: float,
    tracks: Sequence[Track],
    horizon_s: float,
) -> tuple[PlanResult, ReplanReason]:
    """A new plan from ``position`` at ``now_s`` and why; raises ``NoSafePlanError``.

    With a conflict: the APF detour, else the local time-aware replan; else (or with no
    conflict: a first plan, a vehicle off its plan) a fresh time-aware plan to the goal around
    ``tracks`` moved onto its clock.
    """
    started = time.perf_counter()
    here = np.asarray(position, dtype=float)
    pack = MoverPack.of(tracks, problem.uav.required_clearance_m)
    found = None
    if conflict is not None and plan is not None:
        found = _detour(
            problem, plan.times_s, plan.waypoints, conflict, here, now_s, pack, horizon_s
        )
    method = "apf_detour"
    if conflict is not None and plan is not None and found is None:
        found = _local_replan(
            problem, plan.times_s, plan.waypoints, conflict, here, now_s, tracks, pack, horizon_s
        )
        method = "replan"
    if found is not None:
        points, times = found
        on_clock = replace(problem, moving_obstacles=tuple(tracks))
        took = (time.perf_counter() - started) * 1e3
        fresh = timed_result(on_clock, points, times, 0, took)
    else:
        shifted = tuple(track.shifted(-now_s) for track in tracks)
        local = replace(problem, start=(float(here[0]), float(here[1])), moving_obstacles=shifted)
        fresh = rebased(plan_timed(local), now_s)
        method = "replan"
    took_ms = (time.perf_counter() - started) * 1e3
    reason = ReplanReason(
        None if conflict is None else conflict.obstacle_id,
        math.nan if conflict is None else conflict.time_s,
        math.nan if conflict is None else conflict.distance_m,
        method,
        took_ms,
    )
    return fresh, reason
