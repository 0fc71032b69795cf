"""The closed loop at a level: the first plan as ``/v1/plan`` makes it, every replan at its level.

A flight with a vertical envelope flown by :class:`LevelReplanner` takes its first plan from
``first`` (:func:`planner.level_flight`: the level chosen and flown as
:func:`planner.plan` does among the same movers, one level for the flight, the vertical legs
checked and a wait on the ground where the climb meets a track). The vehicle then flies it:
climb, level stretch, descent. A replan while it is on the level stretch is made from where it
is, in the air at that level: :func:`planner.replan.step.fix_conflict` (the APF detour, the
local replan, else a fresh time-aware plan) on the level's map (the obstacles that reach it),
among the predicted tracks whose band meets the level, then the landing descent is added back
and checked exactly against every track while it passes through its band (hovering above the
goal before it, ``TimeAwareConfig.ground_wait_step_s`` longer each try up to
``max_ground_waits``, where the vehicle can hover). A replan before the climb ends is ``first``
again from where the vehicle is, with the envelope pinned to the flight's level; during the
descent no replan is made (:class:`~planner.core.errors.NoSafePlanError`: the loop keeps the
plan). :func:`conflict_ahead` is the loop's and the session's check of a plan: in height at a
level (:mod:`planner.moving.vertical`), in plan view for a flat plan. :func:`flown_level` gives
the flown path's height profile and its clearance to what reaches its level.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from planner.core.errors import NoSafePlanError
from planner.core.heights import band_reaches
from planner.core.timed_path import TimedPath
from planner.core.types import FlightLevel, PlanResult, Separation
from planner.core.vehicle import AltitudeConfig
from planner.geometry.clearance3d import clearance_3d
from planner.geometry.profile3d import measured_in_3d
from planner.moving.bands import tracks_in_reach, tracks_met
from planner.moving.movers import MoverPack
from planner.moving.separation import min_separation
from planner.moving.tracks import Track
from planner.moving.vertical import FlightHeights, margin_in_height, separations_in_height
from planner.problem.levels import level_map
from planner.problem.problem import PlanningProblem
from planner.replan.step import (
    Conflict,
    ReplanReason,
    Situation,
    find_conflict,
    fix_conflict,
    reason_for,
    rebased,
)
from planner.static.levels import LevelRequest
from planner.static.profile import LevelEnds, at_level

__all__ = ["FirstPlan", "LevelReplanner", "conflict_ahead", "flown_level", "heights_at", "reach"]

_TOLERANCE_M = 1e-6

FirstPlan = Callable[[LevelRequest, tuple[Track, ...]], PlanResult]
"""The plan at a level among tracks (on a clock where the UAV departs at t = 0)."""


def reach(
    tracks: Sequence[Track], altitude: AltitudeConfig | None, levels: bool
) -> tuple[Track, ...]:
    """The tracks a flight can meet: at any level of its envelope (``levels``), else its cruise.

    >>> heli = Track.from_samples("heli", 5.0, [(0.0, (0, 0))], z_min_m=50, z_max_m=60)
    >>> envelope = AltitudeConfig(cruise_m=30)
    >>> len(reach([heli], envelope, True)), reach([heli], envelope, False)
    (1, ())
    """
    return tracks_in_reach(tracks, altitude) if levels else tracks_met(tracks, altitude)


def heights_at(plan: PlanResult, times_s: np.ndarray) -> np.ndarray:
    """The plan's heights at ``times_s`` (linear in time between its waypoints)."""
    assert plan.level is not None
    return np.interp(times_s, plan.path.times_s, plan.level.heights_m)


def conflict_ahead(
    plan: PlanResult,
    movers: MoverPack,
    span_s: tuple[float, float],
    altitude: AltitudeConfig | None,
) -> Conflict | None:
    """The worst predicted loss of separation on the plan within ``span_s`` (from, to).

    A plan at a level meets a track only while it is in the track's band (with ``altitude``'s
    vertical clearance): the conflict's time is that of the least margin. A flat plan:
    :func:`~planner.replan.step.find_conflict`, in plan view.
    """
    if plan.level is None or altitude is None:
        return find_conflict(plan.path, movers, span_s[0], span_s[1] - span_s[0])
    if not movers.count:
        return None
    window = plan.path.between(*span_s)
    flight = FlightHeights(window, heights_at(plan, window.times_s))
    worst = margin_in_height(flight, movers, altitude.vertical_clearance_m)
    if worst.margin_m >= -_TOLERANCE_M:
        return None
    required = float(movers.required_m[worst.index])
    track = movers.tracks[worst.index]
    return Conflict(track.id, worst.time_s, max(worst.margin_m + required, 0.0))


@dataclass(frozen=True)
class LevelReplanner:
    """The closed loop's plans for a flight at a level (module docstring); ``first`` as /v1/plan."""

    first: FirstPlan

    def fix(
        self,
        problem: PlanningProblem,
        plan: PlanResult | None,
        conflict: Conflict | None,
        situation: Situation,
    ) -> tuple[PlanResult, ReplanReason]:
        """A new plan from the situation's position and time; raises ``NoSafePlanError``."""
        started = time.perf_counter()
        if plan is None or plan.level is None:
            fresh = self._planned(problem, None, situation)
            return fresh, reason_for(conflict, "replan", (time.perf_counter() - started) * 1e3)
        begin, end = _stretch(plan)
        now_s = situation.now_s
        if now_s >= float(plan.times_s[end]) and end < len(plan.times_s) - 1:
            raise NoSafePlanError(
                "the vehicle is in its landing descent: a plan at a level is not remade there",
                obstacle_id=None if conflict is None else conflict.obstacle_id,
                time_s=now_s,
            )
        if now_s < float(plan.times_s[begin]):
            fresh = self._planned(problem, plan, situation)
            return fresh, reason_for(conflict, "replan", (time.perf_counter() - started) * 1e3)
        return _at_flight_level(problem, plan, conflict, situation)

    def flown_clearance_m(self, problem: PlanningProblem, points: np.ndarray) -> float:
        """In plan view on the problem's map (at a level the loop uses :func:`flown_level`)."""
        return problem.city.world.polyline_clearance(points)

    def _planned(
        self, problem: PlanningProblem, plan: PlanResult | None, situation: Situation
    ) -> PlanResult:
        """``first`` from where the vehicle is (before the climb ends), on the loop's clock."""
        now_s, uav = situation.now_s, problem.uav
        start: tuple[float, ...] = tuple(problem.start)
        if plan is not None and plan.level is not None and uav.altitude is not None:
            level_m = plan.level.cruise_m
            z_m = float(heights_at(plan, np.array([now_s]))[0])
            start = (float(situation.position[0]), float(situation.position[1]), z_m)
            pinned = replace(uav.altitude, min_m=level_m, max_m=level_m, cruise_m=level_m)
            uav = replace(uav, altitude=pinned)
        request = LevelRequest(
            problem.city, start, problem.goal, uav, problem.config, problem.deadline
        )
        tracks = tuple(track.shifted(-now_s) for track in situation.movers.tracks)
        return rebased(self.first(request, tracks), now_s)


def _stretch(plan: PlanResult) -> tuple[int, int]:
    """The first and last waypoint of the plan at its level."""
    assert plan.level is not None
    at = np.flatnonzero(np.isclose(plan.level.heights_m, plan.level.cruise_m))
    return int(at[0]), int(at[-1])


def _at_flight_level(
    problem: PlanningProblem, plan: PlanResult, conflict: Conflict | None, situation: Situation
) -> tuple[PlanResult, ReplanReason]:
    """The replan from the level stretch: at the level, on its map, among its tracks."""
    assert plan.level is not None and problem.uav.altitude is not None
    level_m, altitude = plan.level.cruise_m, problem.uav.altitude
    clearance = altitude.vertical_clearance_m
    city, _ = level_map(problem.city, level_m, clearance, problem.deadline)
    flat = replace(problem, city=city, uav=replace(problem.uav, altitude=None))
    met = tuple(
        track
        for track in situation.movers.tracks
        if band_reaches(track.z_min_m, track.z_max_m, level_m, level_m, clearance)
    )
    at_level_movers = MoverPack.of(met, problem.uav.required_clearance_m)
    begin, end = _stretch(plan)
    stretch = TimedPath(plan.path.points[begin : end + 1], plan.path.times_s[begin : end + 1])
    ids = {track.id for track in met}
    wanted = conflict if conflict is not None and conflict.obstacle_id in ids else None
    local = replace(situation, movers=at_level_movers)
    fresh, reason = fix_conflict(flat, replace(plan, path=stretch, level=None), wanted, local)
    leveled = at_level(fresh, LevelEnds(level_m, 0.0, altitude), level_m)
    flown = _descended(problem, leveled, situation)
    why = reason_for(conflict, reason.method, reason.took_ms)
    return _measured(problem, flown, situation.movers), why


def _descended(problem: PlanningProblem, flown: PlanResult, situation: Situation) -> PlanResult:
    """The plan with its descent checked against every track in its band, hovering before it."""
    assert flown.level is not None and problem.uav.altitude is not None
    clearance = problem.uav.altitude.vertical_clearance_m
    timed = problem.config.time_aware
    last = len(flown.path.times_s) - 1
    if not flown.reached or flown.level.heights_m[last] == flown.level.cruise_m:
        return flown
    waits = timed.max_ground_waits if problem.uav.can_hover else 0
    worst = None
    for step in range(waits + 1):
        problem.deadline.check("hovering before the landing descent")
        hovered = _hovered(flown, step * timed.ground_wait_step_s)
        assert hovered.level is not None
        tail = slice(last - 1, None)  # from the arrival at the level above the goal
        legs = FlightHeights(
            TimedPath(hovered.path.points[tail], hovered.path.times_s[tail]),
            hovered.level.heights_m[tail],
        )
        worst = margin_in_height(legs, situation.movers, clearance)
        if worst.margin_m >= -_TOLERANCE_M:
            return hovered
    assert worst is not None
    track = situation.movers.tracks[worst.index] if worst.index >= 0 else None
    raise NoSafePlanError(
        f"the landing descent comes within the separation of moving obstacle "
        f"{track.id if track else '?'!r} at t = {worst.time_s:.1f} s, and no hover above the "
        f"goal of up to {waits * timed.ground_wait_step_s:g} s keeps it",
        obstacle_id=track.id if track else None,
        time_s=worst.time_s,
    )


def _hovered(flown: PlanResult, wait_s: float) -> PlanResult:
    """The plan hovering ``wait_s`` at its level above the goal before the descent."""
    if wait_s <= 0:
        return flown
    level, path = flown.level, flown.path
    assert level is not None
    points = np.vstack([path.points[:-1], path.points[-1:], path.points[-1:]])
    times = np.concatenate([path.times_s[:-1], path.times_s[-2:] + wait_s])
    heights = np.concatenate([level.heights_m[:-1], level.heights_m[-2:-1], level.heights_m[-1:]])
    hovered = TimedPath(points, times)
    metrics = replace(
        flown.metrics,
        wait_s=flown.metrics.wait_s + wait_s,
        arrival_s=hovered.end_s,
        waypoint_count=len(points),
    )
    return replace(flown, path=hovered, metrics=metrics, level=replace(level, heights_m=heights))


def _measured(problem: PlanningProblem, flown: PlanResult, movers: MoverPack) -> PlanResult:
    """Its separations from every track while it meets each in height, its 3D clearance."""
    assert flown.level is not None and problem.uav.altitude is not None
    heights = FlightHeights(flown.path, flown.level.heights_m)
    found = separations_in_height(heights, movers, problem.uav.altitude.vertical_clearance_m)
    metrics = replace(flown.metrics, separations=found, min_separation_m=min_separation(found))
    danger_m = problem.config.apf.danger_distance_m
    return measured_in_3d(replace(flown, metrics=metrics), problem.city.world, danger_m)


def flown_level(
    problem: PlanningProblem, path: TimedPath, heights_m: np.ndarray, tracks: Sequence[Track]
) -> tuple[tuple[Separation, ...], float, FlightLevel]:
    """The flown path's separations, its least clearance in 3D, its profile.

    The closest approach to each of ``tracks`` while the flight is in its band (those it never
    meets in height left out); the least 3D distance to the problem's map's obstacles, each
    from its underside to its top (as a plan's ``min_clearance_m`` at a level); the profile's
    ``climb_m`` and ``descent_m`` the metres flown up and down, ``vertical_s`` the seconds of
    the stretches that change height, ``clearance_horizontal_m`` the clearance in plan view to
    the obstacles that reach its level (the highest height flown).
    """
    assert problem.uav.altitude is not None
    clearance = problem.uav.altitude.vertical_clearance_m
    pack = MoverPack.of(tracks, problem.uav.required_clearance_m)
    found = separations_in_height(FlightHeights(path, heights_m), pack, clearance)
    level_m = float(heights_m.max()) if len(heights_m) else 0.0
    city, _ = level_map(problem.city, level_m, clearance, problem.deadline)
    change = np.diff(heights_m)
    vertical_s = float(np.diff(path.times_s)[change != 0].sum())
    near = clearance_3d(problem.city.world, path.points, heights_m)
    level = FlightLevel(
        level_m,
        heights_m,
        float(change[change > 0].sum()),
        float(-change[change < 0].sum()),
        vertical_s,
        clearance_horizontal_m=city.world.polyline_clearance(path.points),
        nearest=near.nearest,
    )
    return found, near.distance_m, level
