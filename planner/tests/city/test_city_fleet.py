"""Fleets on a city map: each mission across the windows, deconflicted, checked by an oracle.

The oracle is the tests' own closest approach of two piecewise-linear motions (each held at its
goal for the fleet's hold), in closed form on every interval between their breakpoints
(:mod:`tests.closest_approach`, shared with the fleet over HTTP); the
solo plans are checked against :func:`plan_city` called here, and which missions had one window
for a time-aware plan against :func:`window_for`.
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest
import shapely

from planner import ActivePeriod, Obstacle, ObstacleKind, PlannerConfig, TimeAwareConfig
from planner import ZoneTerms as Terms
from planner.city.citymap import build_city
from planner.city.config import CityConfig
from planner.city.fleet_map import CityFleetMap
from planner.city.plan import plan_city, window_for
from planner.core.deadline import Deadline
from planner.core.errors import PlanningTimeoutError
from planner.fleet.missions import FleetConfig, FleetProblem, Mission, MissionFailure, MissionPlan
from planner.fleet.prioritized import plan_fleet
from planner.tests.city.town import BLOCKS, BOUNDS
from planner.tests.fleet.zone_spans import inside_span
from tests.closest_approach import Timeline, closest_approach_m, held

# Windows of at most 90,000 cells: a crossing of the town takes several, and no one window
# holds it; a flight of 150 m fits one.
WINDOWS = CityConfig(tile_m=50.0, band_m=40.0, max_window_cells=90_000)
HOLD_S = FleetConfig().hold_s


def _missions() -> tuple[Mission, ...]:
    """Two crossings of the town along one street, 4 m apart at take-off (they conflict), and
    two flights of 144 m that meet head-on at (272, 182) at the same instant."""
    return (
        Mission("long-a", (5.0, 182.0), (595.0, 182.0)),
        Mission("long-b", (5.0, 178.0), (590.0, 186.0)),
        Mission("short-east", (200.0, 182.0), (344.0, 182.0)),
        Mission("short-north", (272.0, 110.0), (272.0, 254.0)),
    )


def _timeline(plan: MissionPlan) -> Timeline:
    """The accepted plan on the fleet's clock, held at its goal for the hold."""
    points = np.asarray(plan.result.waypoints, dtype=float)
    times = np.asarray(plan.result.times_s, dtype=float) + plan.mission.departure_s
    return held(points, times, HOLD_S)


def _closest(a: MissionPlan, b: MissionPlan) -> float:
    """The least distance of the two centres while both are in the air (inf if never both)."""
    return closest_approach_m(_timeline(a), _timeline(b))


@pytest.fixture(scope="module")
def fleet():
    city = build_city(BLOCKS, bounds=BOUNDS, config=WINDOWS)
    result = plan_fleet(FleetProblem(CityFleetMap(city), _missions()))
    return city, result


def test_every_mission_plans_across_the_city_and_none_conflicts(fleet):
    city, result = fleet
    plans = result.plans
    assert len(plans) == 4 and result.conflicts == ()
    assert result.solo_conflicts == 2  # the two crossings, and the two short flights
    for a, b in itertools.combinations(plans, 2):
        required = 2 * a.mission.uav.radius_m + a.mission.uav.safety_distance_m
        assert _closest(a, b) >= required - 1e-6, (a.mission.id, b.mission.id)
    for plan in plans:
        assert plan.result.waypoints[0].tolist() == list(plan.mission.start)
        assert plan.result.waypoints[-1].tolist() == list(plan.mission.goal)


def test_each_solo_plan_is_the_plan_across_the_windows(fleet):
    city, result = fleet
    fresh = build_city(BLOCKS, bounds=BOUNDS, config=WINDOWS)
    for plan in result.plans:
        alone = plan_city(fresh, plan.mission.start, plan.mission.goal)
        assert plan.solo.metrics.length_m == pytest.approx(alone.metrics.length_m, abs=1e-9)
        assert plan.solo.metrics.min_clearance_m == pytest.approx(alone.metrics.min_clearance_m)
    crossing = plan_city(fresh, (5.0, 182.0), (595.0, 182.0))
    assert crossing.metrics.length_m > 580
    assert fresh.windows.builds >= 3  # a crossing took several windows


def test_a_mission_no_window_holds_is_planned_in_time_across_them_as_one_that_fits(fleet):
    city, result = fleet
    by_id = {plan.mission.id: plan for plan in result.plans}
    never = Deadline.never()
    # the later crossing has no one window: it is planned around the other window by window
    crossing = by_id["long-b"]
    assert window_for(city, [(crossing.mission.start, crossing.mission.goal)], never) is None
    assert crossing.method == "time_aware" and crossing.result.reached
    assert not np.array_equal(crossing.result.waypoints, crossing.solo.waypoints)
    # the later short flight fits one: it is planned around the other in it
    short = by_id["short-north"]
    assert window_for(city, [(short.mission.start, short.mission.goal)], never) is not None
    assert short.method == "time_aware"
    assert by_id["long-a"].method == "solo" and by_id["short-east"].method == "solo"


# A gate across the street the crossings fly, 55 m from their start (about 14 s in): shut from 15
# to 45 s after departure. With a horizon of 10 s the city plan leaves it out (it cannot meet
# the flight by then), so the solo plans pass it open; a delay of 1 s would clear the other
# mission but take the later one through the gate while it is shut.
GATE = shapely.box(60, 176, 64, 189)
SHUT_S = (15.0, 45.0)
TIMED_GATE = Obstacle(
    "gate", GATE, ObstacleKind.NO_FLY, active=(ActivePeriod(*SHUT_S, after_departure=True),)
)


def test_a_ground_delay_on_a_city_never_takes_a_path_into_a_zone_while_it_holds():
    city = build_city([*BLOCKS, TIMED_GATE], bounds=BOUNDS, config=WINDOWS)
    config = PlannerConfig(time_aware=replace(TimeAwareConfig(), horizon_s=10.0))
    first, later = (replace(m, zones=Terms()) for m in _missions()[:2])
    problem = FleetProblem(CityFleetMap(city), (first, later), config=config)
    _, delayed = plan_fleet(problem).outcomes
    assert isinstance(delayed, MissionPlan) and delayed.method == "ground_delay"
    solo = inside_span(delayed.solo, GATE)
    assert solo is not None and solo[1] < SHUT_S[0]  # the solo plan passed it open
    assert solo[1] + 1.0 > SHUT_S[0]  # one second later it would not have
    taken = inside_span(delayed.result, GATE)
    assert taken is not None and taken[0] > SHUT_S[1]  # the delay taken passes it after
    assert np.array_equal(delayed.result.waypoints, delayed.solo.waypoints)


def test_the_mission_budget_bounds_a_plan_across_the_windows():
    city = build_city(BLOCKS, bounds=BOUNDS, config=WINDOWS)
    fleet = FleetConfig(mission_budget_s=1e-6)  # past before the first window is built
    problem = FleetProblem(CityFleetMap(city), _missions()[:2], fleet=fleet)
    outcomes = plan_fleet(problem).outcomes  # the fleet's own deadline (never) is not hit
    errors = [o.error for o in outcomes if isinstance(o, MissionFailure)]
    assert len(errors) == 2 and all(isinstance(e, PlanningTimeoutError) for e in errors)
    assert all(e.deadline_s == pytest.approx(1e-6) for e in errors)
