"""One replanning decision: find a predicted loss of separation ahead, and fix it.

A plan here is a timed path on the simulation's clock (absolute seconds). The check looks at the
part of it within the horizon against the predicted tracks (exact, closed form). A fix is
first a local APF detour among the movers (:mod:`planner.apf_moving`) that rejoins the plan
after the conflict, accepted only if it keeps the static clearance and, over the horizon, the
separation (both checked exactly); else a fresh time-aware plan from the current position and
time (:mod:`planner.timed`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from planner.apf_moving import apf_among_movers
from planner.movers import MoverPack, path_margin
from planner.problem import PlanningProblem
from planner.separation import closest_approach, first_loss, motion_between
from planner.smoothing import segment_clearances
from planner.timed import plan_timed, timed_result
from planner.timed_smoothing import drop_straight, timed_shortcut
from planner.tracks import Track
from planner.types import PlanResult, PlanStatus

__all__ = ["Conflict", "ReplanReason", "find_conflict", "fix_conflict", "rebased"]

_MIN_REJOIN_S = 4.0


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
        problem.map, tuple(position), now_s, tuple(target), pack,
        apf=config.apf, time_aware=config.time_aware, required_m=required,
        speed_mps=uav.speed_mps, max_steps=int(3 * straight / config.apf.step_m) + 40,
    )  # fmt: skip
    if run.status is not PlanStatus.REACHED:
        return None
    if segment_clearances(problem.map, run.points).min() < required:
        return None
    later = times > rejoin_t
    arrive = float(run.times_s[-1])
    rest_t, rest_p = times[later], points[later]
    pieces_t, pieces_p = [run.times_s], [run.points]
    if arrive <= rejoin_t and uav.can_hover:
        pieces_t.append(np.array([rejoin_t]))
        pieces_p.append(target[None, :])
    else:
        rest_t = rest_t + (arrive - rejoin_t)
    new_t = np.concatenate([*pieces_t, rest_t])
    new_p = np.vstack([*pieces_p, rest_p])
    window_t, window_p = motion_between(new_t, new_p, now_s, now_s + horizon_s)
    margin, _, _ = path_margin(*pack.arrays(), window_t, window_p, 0, len(window_t) - 1)
    if margin < 0:
        return None
    new_p, new_t = timed_shortcut(
        problem.map, new_p, new_t, floor_m=required, cap_m=config.apf.danger_distance_m,
        keep=config.shortcut_keeps, movers=pack, speed_mps=uav.speed_mps,
        can_hover=uav.can_hover, deadline=problem.deadline,
    )  # fmt: skip
    return drop_straight(new_p, new_t)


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

    The APF detour is tried first when there is a conflict; a fresh time-aware plan (around
    ``tracks`` moved onto its clock) otherwise or where the detour fails.
    """
    started = time.perf_counter()
    here = np.asarray(position, dtype=float)
    pack = MoverPack.of(tracks, problem.uav.required_clearance_m)
    found = None
    if conflict is not None and plan is not None:
        found = _detour(
            problem, plan.times_s, plan.waypoints, conflict, here, now_s, pack, horizon_s
        )
    if found is not None:
        points, times = found
        on_clock = replace(problem, moving_obstacles=tuple(tracks))
        took = (time.perf_counter() - started) * 1e3
        fresh = timed_result(on_clock, points, times, 0, took)
        method = "apf_detour"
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
