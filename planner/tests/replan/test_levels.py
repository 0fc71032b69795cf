"""The closed loop at a level: the first plan is plan()'s, replans stay at its level.

The map holds one 10 m shed on the line between the ends, lower than the band (40-120 m, the
preferred cruise 40 m): a plan at a level flies over it at 40 m. The climb takes 40 / 3 s, the
stretch 180 m / 4 m/s = 45 s, the descent 40 / 1.5 s. The lurker (band 20-60 m, so it meets
the level) stands beside the line until t = 39 s and then crosses it where the UAV is at about
t = 46 s: a UAV that sees only the history learns of it late and replans. The helicopter's
band (200-300 m) is far above the envelope: it is left out.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from planner import (
    AltitudeConfig,
    Obstacle,
    ObstacleKind,
    Track,
    UAVConfig,
    build_map,
    level_flight,
    plan,
)
from planner.moving.movers import MoverPack
from planner.moving.vertical import FlightHeights, margin_in_height
from planner.problem.problem import PlanningProblem
from planner.replan.events import DoneEvent, PlanEvent, ReplanEvent, SimulationConfig
from planner.replan.levels import LevelReplanner
from planner.replan.loop import simulate
from planner.replan.published import PublishedZone, ZoneFeed
from planner.replan.session import ReplanSession

START, GOAL = (10.0, 50.0), (190.0, 50.0)
CLIMB_S, STRETCH_S, DESCENT_S = 40.0 / 3.0, 45.0, 40.0 / 1.5
UAV = UAVConfig(altitude=AltitudeConfig(min_m=40, max_m=120, cruise_m=40))
REQUIRED = UAV.required_clearance_m


@pytest.fixture(scope="module")
def city():
    shed = Obstacle("shed", shapely.box(90, 40, 110, 60), top_m=10.0)
    return build_map([shed], bounds=(0, 0, 200, 100), resolution=1.0)


def _lurker() -> Track:
    samples = [(0.0, (140.0, 20.0)), (39.0, (140.0, 20.0)), (55.0, (140.0, 100.0))]
    return Track.from_samples("lurker", 2.0, samples, z_min_m=20.0, z_max_m=60.0)


def _heli() -> Track:
    """Crosses the line at 2 m/s, far above the envelope."""
    return Track.constant_velocity(
        "heli", 5.0, 0.0, (100.0, 0.0), (0.0, 2.0), z_min_m=200.0, z_max_m=300.0
    )


def _fly(city, observe: str, zones: ZoneFeed | None = None):
    problem = PlanningProblem.checked(city, START, GOAL, UAV)
    sim = SimulationConfig(observe=observe)
    return list(simulate(problem, [_lurker(), _heli()], sim, zones, LevelReplanner(level_flight)))


def test_the_first_plan_is_the_plan_of_plan_among_the_same_movers(city):
    expected = plan(city, START, GOAL, uav=UAV, moving_obstacles=[_lurker(), _heli()])
    first = _fly(city, "full")[0]
    assert isinstance(first, PlanEvent) and first.plan.level is not None
    assert np.array_equal(first.plan.path.points, expected.path.points)
    assert np.array_equal(first.plan.path.times_s, expected.path.times_s)
    assert np.array_equal(first.plan.level.heights_m, expected.level.heights_m)
    assert first.plan.level.heights_m.tolist() == [0.0, 40.0, 40.0, 40.0, 0.0]  # waits at 40 m
    assert [s.obstacle_id for s in first.plan.metrics.separations] == ["lurker"]


def test_the_stream_flies_over_the_shed_and_replans_at_its_level(city):
    events = _fly(city, "history")
    first, done = events[0], events[-1]
    assert isinstance(first, PlanEvent) and first.plan.level is not None
    # over the shed (not round it): straight up, straight across at 40 m, straight down
    assert first.plan.path.points.tolist() == [list(START), list(START), list(GOAL), list(GOAL)]
    assert first.plan.level.heights_m.tolist() == [0.0, 40.0, 40.0, 0.0]
    ends = [0.0, CLIMB_S, CLIMB_S + STRETCH_S, CLIMB_S + STRETCH_S + DESCENT_S]
    assert first.plan.path.times_s.tolist() == pytest.approx(ends)
    replans = [e for e in events if isinstance(e, ReplanEvent)]
    assert [r.reason.obstacle_id for r in replans] == ["lurker"]
    replan = replans[0].plan
    assert replan.level is not None and replan.level.cruise_m == 40.0
    assert replans[0].reason.conflict_time_s > 39.0  # it could not know before the lurker moved
    heights = replan.level.heights_m
    assert set(heights[:-1].tolist()) == {40.0} and heights[-1] == 0.0  # at 40 m, then down
    assert replan.path.times_s[0] == pytest.approx(39.5)  # from where it is, at its time
    assert replan.path.times_s[-1] - replan.path.times_s[-2] == pytest.approx(DESCENT_S)
    assert isinstance(done, DoneEvent) and done.status == "reached" and done.level is not None
    assert (done.metrics.collisions, done.metrics.separation_losses) == (0, 0)
    # the separation from the lurker while the flight is in its band, measured exactly
    flown = FlightHeights(done.path, done.level.heights_m)
    pack = MoverPack.of([_lurker()], REQUIRED)
    assert margin_in_height(flown, pack, 5.0).margin_m >= -1e-6
    assert [s.obstacle_id for s in done.metrics.separations] == ["lurker"]  # no helicopter
    assert done.metrics.min_separation_m >= REQUIRED + 2.0 - 1e-6


def test_the_done_event_carries_the_flown_height_profile(city):
    done = _fly(city, "history")[-1]
    assert isinstance(done, DoneEvent) and done.level is not None
    times, heights = done.path.times_s, done.level.heights_m
    arrival = float(times[-1])
    expected = np.minimum.reduce([3.0 * times, np.full(len(times), 40.0), 1.5 * (arrival - times)])
    assert heights == pytest.approx(expected)  # climb at 3 m/s, 40 m, descent at 1.5 m/s
    assert heights[0] == 0.0 and heights[-1] == 0.0 and heights.max() == 40.0
    assert (done.level.cruise_m, done.level.climb_m, done.level.descent_m) == (40.0, 40.0, 40.0)
    assert done.level.nearest == "below" and done.metrics.min_clearance_m == pytest.approx(30.0)
    assert math.isinf(done.level.clearance_horizontal_m)  # nothing reaches 40 m
    assert done.path.points[-1].tolist() == list(GOAL)


def test_a_zone_published_over_the_flown_level_is_met_one_above_it_is_not(city):
    box = shapely.box(150, 30, 160, 70)
    low = Obstacle("low", box, kind=ObstacleKind.NO_FLY, base_m=0.0, top_m=60.0)
    high = Obstacle("high", box, kind=ObstacleKind.NO_FLY, base_m=80.0)  # above 40 m + 5 m
    for zone, replanned in ((low, True), (high, False)):
        feed = ZoneFeed((PublishedZone(20.0, zone),))
        events = _fly(city, "full", feed)
        causes = [e.reason.cause for e in events if isinstance(e, ReplanEvent)]
        assert ("zone_published" in causes) is replanned
        done = events[-1]
        assert isinstance(done, DoneEvent) and done.status == "reached"
        assert done.level is not None and done.level.cruise_m == 40.0


def test_a_session_plans_at_the_level_of_plan_and_replans_there(city):
    problem = PlanningProblem.checked(city, START, GOAL, UAV)
    session = ReplanSession(problem, replanner=LevelReplanner(level_flight))
    expected = plan(city, START, GOAL, uav=UAV)
    assert np.array_equal(session.plan.path.points, expected.path.points)
    assert session.plan.level is not None
    assert session.plan.level.heights_m.tolist() == expected.level.heights_m.tolist()
    here = session.plan.path.position_at(30.0)
    assert session.update_uav(30.0, here) is None
    event = session.observe("uav-9", 1.0, 30.0, (170.0, 50.0))  # seen standing on the line
    assert event is not None and event.reason.obstacle_id == "uav-9"
    assert event.plan.path.times_s[0] == 30.0
    assert event.plan.path.points[0].tolist() == here.tolist()
    assert event.plan.metrics.min_separation_m >= REQUIRED + 1.0 - 1e-6
    assert event.plan.level is not None
    assert set(event.plan.level.heights_m[:-1].tolist()) == {40.0}
    assert event.plan.level.heights_m[-1] == 0.0


def test_a_replan_hovers_above_the_goal_until_a_crane_has_crossed_below_the_level(city):
    # the crane (band 0-30 m, under the level) stands 40 m north of the goal until t = 30 s,
    # then crosses the goal southwards at 1 m/s: it meets the descent, not the level stretch
    samples = [(0.0, (190.0, 90.0)), (30.0, (190.0, 90.0)), (110.0, (190.0, 10.0))]
    crane = Track.from_samples("crane", 2.0, samples, z_min_m=0.0, z_max_m=30.0)
    problem = PlanningProblem.checked(city, START, GOAL, UAV)
    sim = SimulationConfig(observe="history")
    events = list(simulate(problem, [crane], sim, replanner=LevelReplanner(level_flight)))
    (replan,) = [e for e in events if isinstance(e, ReplanEvent)]
    assert replan.reason.obstacle_id == "crane" and replan.plan.level is not None
    # the same line at 40 m, then a hover above the goal (whole seconds), then the descent
    assert replan.plan.level.heights_m.tolist() == [40.0, 40.0, 40.0, 0.0]
    assert replan.plan.path.points[1:].tolist() == [list(GOAL)] * 3
    hover_s = replan.plan.metrics.wait_s
    hovered_s = replan.plan.path.times_s[2] - replan.plan.path.times_s[1]
    assert hover_s == 13.0 and hovered_s == pytest.approx(13.0)
    done = events[-1]
    assert isinstance(done, DoneEvent) and done.status == "reached" and done.level is not None
    flown = FlightHeights(done.path, done.level.heights_m)
    assert margin_in_height(flown, MoverPack.of([crane], REQUIRED), 5.0).margin_m >= 0.0
    assert (done.metrics.collisions, done.metrics.separation_losses) == (0, 0)
