"""Prioritized fleet planning: the accepted plans never conflict, failures stay per mission."""

from __future__ import annotations

import numpy as np
import pytest

from planner import Deadline, PlanningTimeoutError, TimedPath, UAVConfig, build_map
from planner.core.errors import NoSafePlanError, PointInObstacleError
from planner.fleet.airspace import Motion, conflicting_pairs, first_conflict
from planner.fleet.missions import (
    FleetConfig,
    FleetProblem,
    Mission,
    MissionFailure,
    MissionPlan,
)
from planner.fleet.prioritized import plan_fleet

OPEN = build_map([], bounds=(0, 0, 100, 100), resolution=1.0)
TOWER = build_map([[(70, 70), (90, 70), (90, 90), (70, 90)]], bounds=(0, 0, 100, 100))


def _cross(**mission):
    """East-west and south-north across the middle, meeting at (50, 50) at the same time."""
    east = Mission("east", (10.0, 50.0), (90.0, 50.0), **mission)
    north = Mission("north", (50.0, 10.0), (50.0, 90.0), **mission)
    return east, north


def test_two_crossing_missions_are_deconflicted():
    east, north = _cross()
    result = plan_fleet(FleetProblem(OPEN, (east, north)))
    assert result.solo_conflicts == 1
    assert result.conflicts == ()
    first, second = result.outcomes
    assert isinstance(first, MissionPlan) and isinstance(second, MissionPlan)
    assert first.method == "solo" and first.delay_s == 0 and first.extra_length_m == 0
    assert second.method == "time_aware" and second.delay_s > 0
    assert first_conflict(second.motion, [first.motion]) is None
    assert conflicting_pairs([first.motion, second.motion]) == []
    # the answer starts and ends where the mission does, and its times start at departure
    assert second.result.waypoints[0].tolist() == [50.0, 10.0]
    assert second.result.waypoints[-1].tolist() == [50.0, 90.0]
    assert second.result.times_s[0] == 0.0
    assert result.makespan_s == pytest.approx(second.result.metrics.arrival_s)


def test_without_time_aware_planning_the_later_one_waits_on_the_ground():
    result = plan_fleet(FleetProblem(OPEN, _cross(), fleet=FleetConfig(time_aware=False)))
    first, second = result.outcomes
    assert isinstance(first, MissionPlan) and isinstance(second, MissionPlan)
    assert second.method == "ground_delay" and second.extra_length_m == 0
    takeoff = second.result.times_s[0]
    assert takeoff > 0 and second.delay_s == pytest.approx(takeoff)
    assert np.array_equal(second.result.waypoints, second.solo.waypoints)
    assert second.motion.start_s == pytest.approx(takeoff)  # on the ground until then
    assert result.conflicts == ()


def test_priority_decides_who_goes_first():
    east, north = _cross()
    north = Mission(north.id, north.start, north.goal, priority=5)
    result = plan_fleet(FleetProblem(OPEN, (east, north)))
    first, second = result.outcomes
    assert isinstance(first, MissionPlan) and isinstance(second, MissionPlan)
    assert second.method == "solo" and first.method != "solo"


def test_departures_spread_apart_need_no_deconfliction():
    east, north = _cross()
    later = Mission(north.id, north.start, north.goal, departure_s=30.0)
    result = plan_fleet(FleetProblem(OPEN, (east, later), fleet=FleetConfig(hold_s=0.0)))
    assert result.solo_conflicts == 0
    assert [o.method for o in result.outcomes if isinstance(o, MissionPlan)] == ["solo", "solo"]
    assert result.makespan_s == pytest.approx(30.0 + 20.0)


def test_a_bad_mission_fails_alone():
    east, north = _cross()
    inside = Mission("inside", (80.0, 80.0), (10.0, 10.0))
    result = plan_fleet(FleetProblem(TOWER, (east, inside, north)))
    assert isinstance(result.outcomes[1], MissionFailure)
    assert isinstance(result.outcomes[1].error, PointInObstacleError)
    assert [type(o) for o in result.outcomes] == [MissionPlan, MissionFailure, MissionPlan]
    assert result.conflicts == ()


def test_intents_in_the_airspace_are_avoided_and_counted():
    east, north = _cross()
    intent = Motion("intent-1", 0.5, 0.6, TimedPath([[50.0, 90.0], [50.0, 10.0]], [0.0, 20.0]))
    result = plan_fleet(FleetProblem(OPEN, (east,), airspace=(intent,)))
    (only,) = result.outcomes
    assert isinstance(only, MissionPlan) and only.method != "solo"
    assert result.solo_conflicts == 1
    assert first_conflict(only.motion, [intent]) is None
    assert result.conflicts == ()


def test_a_mission_that_cannot_be_cleared_within_its_horizon_names_the_blocker():
    east, north = _cross()
    hover = TimedPath([[90.0, 50.0], [90.0, 50.0]], [0.0, 600.0])
    parked = Motion("parked", 0.5, 0.6, hover)  # hovers over east's goal for ten minutes
    fleet = FleetConfig(max_delay_s=20.0)
    result = plan_fleet(FleetProblem(OPEN, (east, north), airspace=(parked,), fleet=fleet))
    failed, planned = result.outcomes
    assert isinstance(failed, MissionFailure) and isinstance(failed.error, NoSafePlanError)
    assert failed.error.obstacle_id == "parked"
    assert isinstance(planned, MissionPlan) and planned.method == "solo"
    assert result.conflicts == ()


def test_different_uavs_keep_the_larger_safety_distance():
    wide = UAVConfig(radius_m=2.0, safety_distance_m=3.0)
    east = Mission("east", (10.0, 50.0), (90.0, 50.0), uav=wide)
    beside = Mission("beside", (10.0, 54.0), (90.0, 54.0))  # 4 m apart, 5.5 m required
    result = plan_fleet(FleetProblem(OPEN, (east, beside)))
    assert result.solo_conflicts == 1 and result.conflicts == ()


def test_the_deadline_ends_the_fleet():
    east, north = _cross()
    with pytest.raises(PlanningTimeoutError):
        plan_fleet(FleetProblem(OPEN, (east, north), deadline=Deadline.after(0.0)))


def test_a_plan_over_its_own_budget_fails_its_mission_not_the_fleet():
    from dataclasses import replace

    from planner import PlannerConfig

    # far too little time for any plan, no limit for the fleet as a whole
    tight = replace(PlannerConfig(), deadline_s=1e-9)
    east, north = _cross()
    problem = FleetProblem(OPEN, (east, north), config=tight)
    result = plan_fleet(problem)
    assert [type(o) for o in result.outcomes] == [MissionFailure, MissionFailure]
    assert all(isinstance(o.error, PlanningTimeoutError) for o in result.outcomes)


def test_a_mission_over_its_budget_fails_alone_and_the_next_one_plans(monkeypatch):
    """The first mission's plan holds until its deadline; the budget, not the fleet's deadline
    (an hour), ends it: planning_timeout with the budget, and the second mission plans."""
    import threading

    import planner.fleet.maps as fleet_maps

    real = fleet_maps.plan

    def held_for_east(city, start, goal, **options):
        if tuple(start) == (10.0, 50.0):
            for _ in range(2_000):  # at most 20 s, far past the budget
                options["deadline"].check("held")
                threading.Event().wait(0.01)
        return real(city, start, goal, **options)

    monkeypatch.setattr(fleet_maps, "plan", held_for_east)
    east, north = _cross()
    problem = FleetProblem(
        OPEN, (east, north), fleet=FleetConfig(mission_budget_s=0.2), deadline=Deadline.after(3600)
    )
    result = plan_fleet(problem)
    failed, planned = result.outcomes
    assert isinstance(failed, MissionFailure) and isinstance(failed.error, PlanningTimeoutError)
    assert failed.error.deadline_s == pytest.approx(0.2)
    assert isinstance(planned, MissionPlan) and planned.method == "solo"
