"""Prioritized planning of a fleet: each mission around the accepted plans before it.

Missions are planned one at a time, highest ``priority`` first (ties in the given order). Each
is planned alone first (its *solo* plan), flown at its cruise height; if that plan conflicts
with a motion already in the airspace (the accepted plans of the missions before it and the
intents given with the problem; in 3D, :class:`~planner.fleet.airspace.FleetSeparation`), it
flies the same plan at the nearest other level of its envelope where it is clear
(``FleetConfig.level_step_m``, :mod:`planner.fleet.levels`), else it is planned again around
the motions near its height (time-aware, as moving obstacles), and failing that
it takes off later (waiting on the ground, out of the airspace) by the smallest delay, in steps,
that clears them within the horizon (and crosses no zone with periods while it holds: a
mission's ``zones`` are its terms, as :func:`planner.plan` reads them). Every
accepted plan is checked exactly against the airspace
(:func:`planner.fleet.airspace.first_conflict`)
before it joins it; a mission that cannot be deconflicted, or whose plans outlast its budget
(``FleetConfig.mission_budget_s``), gets its error and the others still plan.

The plans are the map's (:class:`~planner.fleet.maps.FleetMap`): on a grid map
:func:`planner.plan`; on a city map (:class:`planner.city.fleet_map.CityFleetMap`) the solo
plan runs across the city's windows, and the plan around the others is the city's time-aware
plan (in the one window round the mission's route where that holds it, else window by window
in time). The conflicts are checked on the motions, the same on every map.

The figures of the answer come from the solo plans: each mission's delay (arrival later than
its solo arrival) and extra length, and how many pairs of solo plans (and solo plans and given
intents) would have conflicted. The missions, the tuning and the answer are
:mod:`planner.fleet.missions`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

from planner.core.deadline import Deadline
from planner.core.errors import NoSafePlanError, PlanningError, PlanningTimeoutError
from planner.core.heights import cruise_band
from planner.core.types import PlanResult
from planner.fleet.airspace import (
    EVERY_HEIGHT,
    Conflict,
    Motion,
    conflicting_pairs,
    first_conflict,
    motion_of_plan,
)
from planner.fleet.levels import other_levels
from planner.fleet.maps import MissionRequest
from planner.fleet.missions import (
    FleetProblem,
    FleetResult,
    Mission,
    MissionFailure,
    MissionPlan,
)
from planner.problem.zone_times import ZoneClearance

__all__ = ["plan_fleet"]


@dataclass(frozen=True)
class _Attempt:
    """One mission being deconflicted: its planning budget, its solo plan and solo motion."""

    mission: Mission
    budget: Deadline
    solo: PlanResult
    solo_motion: Motion


def plan_fleet(problem: FleetProblem) -> FleetResult:
    """Plan every mission in priority order, each clear of the airspace before it.

    Raises only :class:`~planner.core.errors.PlanningTimeoutError` or
    :class:`~planner.core.errors.PlanningCancelledError` (the problem's deadline); any other
    planning error is that mission's outcome.
    """
    missions = problem.missions
    order = sorted(range(len(missions)), key=lambda i: (-missions[i].priority, i))
    outcomes: list[MissionPlan | MissionFailure | None] = [None] * len(missions)
    airspace = list(problem.airspace)
    solo_motions: list[Motion] = []
    for index in order:
        problem.deadline.check("fleet")
        mission = missions[index]
        budget = problem.deadline.within(problem.fleet.mission_budget_s)
        try:
            solo = problem.fleet_map.plan_alone(_request(problem, mission, budget))
        except PlanningError as error:
            problem.deadline.check("fleet")  # a timeout or cancel ends the fleet, not the mission
            outcomes[index] = MissionFailure(mission, error)
            continue
        solo_motion = _motion(problem, mission, solo, _cruise_m(mission))
        attempt = _Attempt(mission, budget, solo, solo_motion)
        solo_motions.append(attempt.solo_motion)
        outcome = _deconflict(problem, attempt, airspace)
        if isinstance(outcome, MissionPlan):
            airspace.append(outcome.motion)
        outcomes[index] = outcome
    accepted = [o.motion for o in outcomes if isinstance(o, MissionPlan)]
    separation = problem.fleet.separation
    solo_pairs = conflicting_pairs(solo_motions, separation)
    solo_count = len(solo_pairs + _cross(problem, solo_motions, problem.airspace))
    check = conflicting_pairs(accepted, separation) + _cross(problem, accepted, problem.airspace)
    done = tuple(o for o in outcomes if o is not None)
    return FleetResult(done, solo_count, tuple(check))


def _request(problem: FleetProblem, mission: Mission, budget: Deadline) -> MissionRequest:
    """One flat plan of the mission in its zones, by its ``budget`` and ``config.deadline_s``."""
    return MissionRequest(
        mission.start,
        mission.goal,
        problem.fleet.algorithm,
        replace(mission.uav, altitude=None),
        problem.config,
        budget.within(problem.config.deadline_s),
        mission.zones,
    )


def _meets_zones(problem: FleetProblem, mission: Mission, result: PlanResult) -> bool:
    """Whether the (delayed) plan crosses a zone with periods while it holds for the mission."""
    if mission.zones is None:
        return False
    clearance = ZoneClearance(mission.uav.required_clearance_m, 0.0)
    return problem.fleet_map.crossed(result, mission.zones, clearance)


def _plan_around(
    problem: FleetProblem, mission: Mission, airspace: Sequence[Motion], budget: Deadline
) -> MissionPlan | None:
    """The time-aware plan around the airspace, if the planner finds one and it checks out.

    The motions clear of the mission's height band are left out (they are never in its way).
    """
    uav, separation = mission.uav, problem.fleet.separation
    cruise = _cruise_m(mission)
    band = _band(problem, cruise)
    least_apart = separation.horizontal_m - uav.radius_m - uav.safety_distance_m
    tracks = [
        motion.track_for(mission.departure_s, uav.safety_distance_m, least_apart)
        for motion in airspace
        if motion.end_s >= mission.departure_s  # gone before departure: not in the way
        and separation.vertically_near(band, motion.band_m)  # clear in height: nor that
    ]
    try:
        result = problem.fleet_map.plan_among(_request(problem, mission, budget), tracks)
    except NoSafePlanError:
        return None
    except PlanningTimeoutError:  # this plan's or the mission's budget: a ground delay may do
        problem.deadline.check("fleet")  # the fleet's budget ends the fleet
        return None
    if result is None:  # no one map holds it (a long mission on a city): a ground delay may do
        return None
    motion = _motion(problem, mission, result, cruise)
    if not result.reached or _first(problem, motion, airspace) is not None:
        return None
    return MissionPlan(mission, result, motion, result, "time_aware", cruise)


def _cruise_m(mission: Mission) -> float | None:
    """The height the mission cruises at: its envelope's preferred cruise (None: flat)."""
    altitude = mission.uav.altitude
    return None if altitude is None else altitude.preferred_cruise_m


def _band(problem: FleetProblem, cruise_m: float | None) -> tuple[float, float]:
    """The heights a motion at ``cruise_m`` occupies (every height without one)."""
    if cruise_m is None:
        return EVERY_HEIGHT
    return cruise_band(cruise_m, problem.fleet.height_uncertainty_m)


def _motion(
    problem: FleetProblem, mission: Mission, result: PlanResult, cruise_m: float | None
) -> Motion:
    uav = mission.uav
    motion = motion_of_plan(
        mission.id,
        result,
        mission.departure_s,
        uav.radius_m,
        uav.safety_distance_m,
        problem.fleet.hold_s,
    )
    return motion.at_band(_band(problem, cruise_m))


def _first(problem: FleetProblem, motion: Motion, airspace: Sequence[Motion]) -> Conflict | None:
    return first_conflict(motion, airspace, problem.fleet.separation)


def _deconflict(
    problem: FleetProblem, attempt: _Attempt, airspace: Sequence[Motion]
) -> MissionPlan | MissionFailure:
    """The solo plan if clear, else at another level, else around the airspace, else later.

    The plan around the airspace is made by the mission's budget; the other levels and the
    smallest ground delay that clears are searched by the fleet's deadline (a cheap check per
    level or step).
    """
    mission, solo, solo_motion = attempt.mission, attempt.solo, attempt.solo_motion
    cruise = _cruise_m(mission)
    conflict = _first(problem, solo_motion, airspace)
    if conflict is None:
        return MissionPlan(mission, solo, solo_motion, solo, "solo", cruise)
    levelled = _at_other_level(problem, attempt, airspace)
    if levelled is not None:
        return levelled
    around = None
    if problem.fleet.time_aware:
        around = _plan_around(problem, mission, airspace, attempt.budget)
    if around is not None:
        return replace(around, solo=solo)
    return _ground_delay(problem, attempt, airspace, conflict)


def _at_other_level(
    problem: FleetProblem, attempt: _Attempt, airspace: Sequence[Motion]
) -> MissionPlan | None:
    """The solo plan at the nearest other level of the mission's envelope where it is clear."""
    mission, step = attempt.mission, problem.fleet.level_step_m
    if step is None or mission.uav.altitude is None:
        return None
    for level in other_levels(mission.uav.altitude, step):  # bounded by the envelope
        problem.deadline.check("fleet levels")
        motion = attempt.solo_motion.at_band(_band(problem, level))
        if _first(problem, motion, airspace) is None:
            return MissionPlan(mission, attempt.solo, motion, attempt.solo, "level", level)
    return None


def _ground_delay(
    problem: FleetProblem, attempt: _Attempt, airspace: Sequence[Motion], conflict: Conflict
) -> MissionPlan | MissionFailure:
    """The solo plan taking off by the smallest delay, in steps, that clears the airspace."""
    mission, solo, cruise = attempt.mission, attempt.solo, _cruise_m(attempt.mission)
    step, horizon = problem.fleet.delay_step_s, problem.fleet.max_delay_s
    for k in range(1, int(horizon // step) + 1):  # bounded by the horizon
        problem.deadline.check("fleet ground delay")
        later = _later(solo, k * step)
        if _meets_zones(problem, mission, later):  # crossed before it opened, not so later
            continue
        motion = _motion(problem, mission, later, cruise)
        blocking = _first(problem, motion, airspace)
        if blocking is None:
            return MissionPlan(mission, later, motion, solo, "ground_delay", cruise)
        conflict = blocking
    error = NoSafePlanError(
        f"mission {mission.id!r} stays in conflict with {conflict.second_id!r} within "
        f"{horizon:g} s of delay",
        obstacle_id=conflict.second_id,
        time_s=conflict.time_s - mission.departure_s,
    )
    return MissionFailure(mission, error)


def _later(result: PlanResult, delay_s: float) -> PlanResult:
    """The plan taking off ``delay_s`` later (on the ground until then: not in the airspace)."""
    metrics = replace(result.metrics, arrival_s=result.metrics.arrival_s + delay_s)
    return replace(result, path=result.path.shifted(delay_s), metrics=metrics)


def _cross(
    problem: FleetProblem, motions: Sequence[Motion], intents: Sequence[Motion]
) -> list[Conflict]:
    found = []
    for motion in motions:
        for intent in intents:
            conflict = _first(problem, motion, [intent])
            if conflict is not None:
                found.append(conflict)
    return found
