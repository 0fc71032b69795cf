"""Zones published during a flight: the closed loop and a session replan when one meets the plan."""

import math

import numpy as np
import pytest
import shapely

from planner import AltitudeConfig, Obstacle, ObstacleKind, UAVConfig, build_map
from planner.core.zones import ActivePeriod
from planner.problem.added_zones import map_with_zone
from planner.problem.problem import PlanningProblem
from planner.replan.events import DoneEvent, ReplanEvent, SimulationConfig
from planner.replan.loop import simulate
from planner.replan.published import (
    InsideZoneError,
    PublishedZone,
    ZoneFeed,
    ZoneRules,
)
from planner.replan.session import ReplanSession

START, GOAL = (5.0, 30.0), (95.0, 30.0)  # a straight corridor along y = 30, 4 m/s
ACROSS = shapely.box(50, 10, 56, 50)  # across the corridor, ahead of the vehicle at t = 5 s
SIM = SimulationConfig(progress_every=0)


@pytest.fixture(scope="module")
def corridor():
    return build_map([], bounds=(0, 0, 100, 60), resolution=1.0)


def _zone(geometry=ACROSS, **kw):
    return Obstacle("fire", geometry, ObstacleKind.NO_FLY, **kw)


def _fly(city, zones=(), uav=None):
    problem = PlanningProblem.checked(city, START, GOAL, uav=uav)
    feed = ZoneFeed(tuple(PublishedZone(at, zone) for at, zone in zones))
    return list(simulate(problem, [], SIM, feed))


def _flown_after(done: DoneEvent, t_s: float) -> shapely.LineString:
    times, points = done.path.times_s, done.path.points
    cut = done.path.between(t_s, float(times[-1]))
    return shapely.LineString(cut.points if len(cut.points) > 1 else [points[-1], points[-1]])


def _replans(events):
    return [event for event in events if isinstance(event, ReplanEvent)]


def test_a_zone_across_the_corridor_ahead_is_replanned_round_at_its_time(corridor):
    required = UAVConfig().required_clearance_m
    straight = _fly(corridor)
    assert not _replans(straight)  # the oracle's premise: alone it flies through the zone
    assert _flown_after(straight[-1], 5.0).intersects(ACROSS)
    events = _fly(corridor, [(5.0, _zone())])
    replans = _replans(events)
    assert len(replans) == 1
    reason = replans[0].reason
    assert (reason.cause, reason.obstacle_id) == ("zone_published", "fire")
    assert math.isnan(reason.conflict_time_s)
    assert replans[0].plan.path.times_s[0] == pytest.approx(5.0)
    done = events[-1]
    assert isinstance(done, DoneEvent) and done.status == "reached"
    assert np.allclose(done.path.points[-1], GOAL)
    # the flown path from the zone's time on keeps the required clearance from it (shapely)
    assert _flown_after(done, 5.0).distance(ACROSS) >= required - 1e-6


def test_a_zone_behind_the_vehicle_changes_nothing(corridor):
    behind = _zone(shapely.box(8, 10, 14, 50))  # the vehicle is past x = 20 at t = 5 s
    straight, events = _fly(corridor), _fly(corridor, [(5.0, behind)])
    assert not _replans(events)
    assert np.array_equal(events[-1].path.points, straight[-1].path.points)


def test_a_zone_above_the_flights_band_changes_nothing(corridor):
    uav = UAVConfig(altitude=AltitudeConfig(min_m=20, max_m=50, cruise_m=40))
    high = _zone(base_m=60.0)  # floor 60 m, the flight cruises at 40 m (5 m vertical clearance)
    events = _fly(corridor, [(5.0, high)], uav)
    assert not _replans(events)
    assert events[-1].status == "reached" and _flown_after(events[-1], 5.0).intersects(ACROSS)
    low = _zone(base_m=42.0)  # within the vertical clearance of the cruise: it is met
    assert len(_replans(_fly(corridor, [(5.0, low)], uav))) == 1


def test_a_zone_that_holds_only_after_the_vehicle_passed_changes_nothing(corridor):
    later = _zone(active=(ActivePeriod(40.0, 90.0, after_departure=True),))  # past x = 56 by 15 s
    events = _fly(corridor, [(5.0, later)])
    assert not _replans(events) and events[-1].status == "reached"
    sooner = _zone(active=(ActivePeriod(10.0, 90.0, after_departure=True),))  # holds as it passes
    assert len(_replans(_fly(corridor, [(5.0, sooner)]))) == 1


def test_a_vehicle_inside_the_published_zone_ends_inside_zone(corridor):
    around = _zone(shapely.box(20, 20, 40, 40))  # the vehicle is at x = 25 at t = 5 s
    events = _fly(corridor, [(5.0, around)])
    done = events[-1]
    assert isinstance(done, DoneEvent) and done.status == "inside_zone"
    assert "'fire'" in done.detail and done.path.end_s == pytest.approx(5.0)


def test_the_map_with_the_zone_is_built_by_the_rules_maker(corridor):
    made = []

    def maker(city, zone, deadline):
        made.append(zone.id)
        return map_with_zone(city, zone, deadline)

    problem = PlanningProblem.checked(corridor, START, GOAL)
    feed = ZoneFeed((PublishedZone(5.0, _zone()),), ZoneRules(maps=maker))
    events = list(simulate(problem, [], SIM, feed))
    assert made == ["fire"] and len(_replans(events)) == 1


def test_a_session_replans_round_a_zone_published_ahead(corridor):
    required = UAVConfig().required_clearance_m
    session = ReplanSession(PlanningProblem.checked(corridor, START, GOAL))
    assert shapely.LineString(session.plan.path.points).intersects(ACROSS)
    assert session.publish_zone(5.0, _zone(shapely.box(8, 10, 14, 50))) is None  # behind
    event = session.publish_zone(5.0, _zone())
    assert event is not None and event.reason.cause == "zone_published"
    assert event.plan.path.times_s[0] == pytest.approx(5.0)
    assert shapely.LineString(event.plan.path.points).distance(ACROSS) >= required - 1e-6
    assert any(o.id == "fire" for o in session.problem.city.world.obstacles)


def test_a_session_refuses_a_zone_round_the_vehicle_and_keeps_its_plan(corridor):
    session = ReplanSession(PlanningProblem.checked(corridor, START, GOAL))
    plan = session.plan
    with pytest.raises(InsideZoneError) as raised:
        session.publish_zone(5.0, _zone(shapely.box(20, 20, 40, 40)))
    assert raised.value.obstacle_id == "fire" and session.plan is plan
    assert not any(o.id == "fire" for o in session.problem.city.world.obstacles)
