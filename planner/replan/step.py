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
from dataclasses import dataclass, replace

import numpy as np

from planner.core.errors import NoSafePlanError
from planner.core.timed_path import TimedPath
from planner.core.types import PlanResult, PlanStatus
from planner.moving.movers import MoverPack
from planner.moving.separation import closest_approach, first_loss
from planner.problem.problem import PlanningProblem
from planner.static.smoothing import segment_clearances
from planner.timed.apf_moving import apf_among_movers
from planner.timed.pipeline import plan_timed, timed_result, timed_route
from planner.timed.smoothing import drop_straight, timed_shortcut

__all__ = [
    "Conflict",
    "ReplanReason",
    "Situation",
    "find_conflict",
    "fix_conflict",
    "reason_for",
    "rebased",
]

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

    ``cause`` is ``"conflict"`` (a predicted loss of separation from ``obstacle_id``),
    ``"off_plan"`` (the vehicle left its plan: ``obstacle_id`` is ``None`` and the conflict
    fields NaN) or ``"zone_published"`` (the plan met a zone published during the flight,
    ``obstacle_id``: :mod:`planner.replan.published`; the conflict fields NaN).
    """

    obstacle_id: str | None
    conflict_time_s: float
    predicted_distance_m: float
    method: str
    took_ms: float
    cause: str = "conflict"


@dataclass(frozen=True, eq=False)
class Situation:
    """What one decision knows: where the vehicle is at ``now_s``, the movers, the horizon.

    ``movers`` are the predicted tracks on the simulation's clock, packed once for the whole
    decision; ``horizon_s`` is how far ahead a new plan must keep the separation from them.
    """

    position: np.ndarray
    now_s: float
    movers: MoverPack
    horizon_s: float

    @property
    def ahead(self) -> tuple[float, float]:
        """The span a new plan is checked over: ``now_s`` to the horizon."""
        return self.now_s, self.now_s + self.horizon_s

    def keeps_separation(self, path: TimedPath) -> bool:
        """Whether ``path`` keeps every mover's separation over the horizon (exact)."""
        margin, _, _ = self.movers.margin(path.between(*self.ahead))
        return margin >= 0


def find_conflict(
    path: TimedPath, movers: MoverPack, now_s: float, horizon_s: float
) -> Conflict | None:
    """The worst predicted loss of separation on the plan within ``[now, now + horizon]``."""
    if not movers.count:
        return None
    window = path.between(now_s, now_s + horizon_s)
    margin, k, _ = movers.margin(window)
    if margin >= 0:
        return None
    track = movers.tracks[k]
    required = float(movers.required_m[k])
    start = first_loss(window, track, required)
    distance, when = closest_approach(window, track)
    return Conflict(track.id, when if start is None else start, distance)


def rebased(result: PlanResult, now_s: float) -> PlanResult:
    """A plan made from t = 0 moved onto the clock at ``now_s``."""
    moved = tuple(replace(s, time_s=s.time_s + now_s) for s in result.metrics.separations)
    metrics = replace(result.metrics, arrival_s=result.metrics.arrival_s + now_s, separations=moved)
    return replace(result, path=result.path.shifted(now_s), metrics=metrics)


def _detour(
    problem: PlanningProblem, plan: TimedPath, conflict: Conflict, situation: Situation
) -> TimedPath | None:
    """An APF detour that rejoins the plan after the conflict, if it is valid; else None."""
    uav, config = problem.uav, problem.config
    rejoin_s = max(_MIN_REJOIN_S, 2 * config.time_aware.danger_distance_m / uav.speed_mps)
    rejoin_t = min(conflict.time_s + rejoin_s, plan.end_s)
    position, target = situation.position, plan.position_at(rejoin_t)
    straight = float(np.hypot(*(target - position)))
    if straight < config.apf.step_m:
        return None
    budget = int(3 * straight / config.apf.step_m) + 40
    leg = problem.between(tuple(position), tuple(target))
    run = apf_among_movers(leg, situation.movers, situation.now_s, budget)
    if run.status is not PlanStatus.REACHED:
        return None
    if segment_clearances(problem.city, run.path.points).min() < uav.required_clearance_m:
        return None
    rejoined = _rejoined(plan, run.path, rejoin_t, uav.can_hover)
    if not situation.keeps_separation(rejoined):
        return None
    return drop_straight(timed_shortcut(problem, situation.movers, rejoined))


def _rejoined(plan: TimedPath, piece: TimedPath, rejoin_t: float, can_hover: bool) -> TimedPath:
    """A new piece that ends on the plan at its point of ``rejoin_t``, then the plan's rest.

    Early, a hovering vehicle waits there for the plan's time; late, the rest moves later.
    """
    later = plan.times_s > rejoin_t
    arrive = piece.end_s
    rest_t, rest_p = plan.times_s[later], plan.points[later]
    pieces_t, pieces_p = [piece.times_s], [piece.points]
    if arrive <= rejoin_t and can_hover:
        pieces_t.append(np.array([rejoin_t]))
        pieces_p.append(piece.points[-1:])
    else:
        rest_t = rest_t + (arrive - rejoin_t)
    return TimedPath(np.vstack([*pieces_p, rest_p]), np.concatenate([*pieces_t, rest_t]))


def _local_replan(
    problem: PlanningProblem, plan: TimedPath, conflict: Conflict, situation: Situation
) -> TimedPath | None:
    """A time-aware plan to a point of the plan past the conflict, then the plan's rest.

    The search stays in a window around the stretch it replaces; None if it finds nothing or
    the result loses separation within the horizon.
    """
    now_s, position = situation.now_s, situation.position
    rejoin_t = min(conflict.time_s + _LOCAL_AHEAD_S, plan.end_s)
    span_p = plan.between(now_s, rejoin_t).points
    target = span_p[-1]
    grid = problem.city.grid
    low = np.minimum(span_p.min(axis=0), position) - _LOCAL_MARGIN_M
    high = np.maximum(span_p.max(axis=0), position) + _LOCAL_MARGIN_M
    first, last = grid.cell_of(*low), grid.cell_of(*high)
    window = (first[0], last[0] + 1, first[1], last[1] + 1)
    movers = situation.movers.shifted(-now_s)
    ends = (float(position[0]), float(position[1])), (float(target[0]), float(target[1]))
    local = replace(problem.between(*ends), moving_obstacles=movers.tracks)
    try:
        piece, _ = timed_route(local, movers, window)
    except NoSafePlanError:
        return None
    rejoined = _rejoined(plan, piece.shifted(now_s), rejoin_t, problem.uav.can_hover)
    return rejoined if situation.keeps_separation(rejoined) else None


def fix_conflict(
    problem: PlanningProblem,
    plan: PlanResult | None,
    conflict: Conflict | None,
    situation: Situation,
) -> tuple[PlanResult, ReplanReason]:
    """A new plan from the situation's position and time, and why; raises ``NoSafePlanError``.

    With a conflict: the APF detour, else the local time-aware replan; else (or with no
    conflict: a first plan, a vehicle off its plan) a fresh time-aware plan to the goal around
    the situation's movers moved onto its clock.
    """
    started = time.perf_counter()
    found = None
    if conflict is not None and plan is not None:
        found = _detour(problem, plan.path, conflict, situation)
    method = "apf_detour"
    if conflict is not None and plan is not None and found is None:
        found = _local_replan(problem, plan.path, conflict, situation)
        method = "replan"
    if found is not None:
        took = (time.perf_counter() - started) * 1e3
        fresh = timed_result(problem, situation.movers, found, 0, took)
    else:
        here, now_s = situation.position, situation.now_s
        movers = situation.movers.shifted(-now_s)
        start = (float(here[0]), float(here[1]))
        local = replace(problem, start=start, moving_obstacles=movers.tracks)
        fresh = rebased(plan_timed(local, movers), now_s)
        method = "replan"
    return fresh, reason_for(conflict, method, (time.perf_counter() - started) * 1e3)


def reason_for(conflict: Conflict | None, method: str, took_ms: float) -> ReplanReason:
    """Why a plan was made by ``method``: the conflict it fixes, else the vehicle off its plan."""
    return ReplanReason(
        None if conflict is None else conflict.obstacle_id,
        math.nan if conflict is None else conflict.time_s,
        math.nan if conflict is None else conflict.distance_m,
        method,
        took_ms,
        "conflict" if conflict is not None else "off_plan",
    )
