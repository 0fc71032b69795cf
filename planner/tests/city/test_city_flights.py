"""The closed loop across a city: a stream's flight and a live session past one window."""

from __future__ import annotations

import numpy as np
import pytest

from planner import ReplanSession, Track, build_map, simulate
from planner.city.citymap import build_city
from planner.city.flights import CityReplanner, city_flight_problem, kept_distance_m
from planner.city.plan import plan_city, window_for
from planner.city.tiles import SubmapCache
from planner.core.config import PlannerConfig
from planner.core.deadline import Deadline
from planner.core.errors import PlanningCancelledError, PointInObstacleError
from planner.core.types import Bounds, PlanResult
from planner.core.vehicle import UAVConfig
from planner.geometry.world import polyline_of
from planner.replan.events import DoneEvent, PlanEvent, ReplanEvent, SimulationConfig
from planner.tests.city.town import BLOCKS, BOUNDS, SMALL_WINDOWS

START, GOAL = (5.0, 5.0), (595.0, 395.0)
UAV = UAVConfig()
MOVER_RADIUS_M = 2.0


def town():
    return build_city(BLOCKS, bounds=BOUNDS, config=SMALL_WINDOWS)


def late_crosser(planned: PlanResult, share: float, still_until_s: float) -> Track:
    """A mover at rest until ``still_until_s``, then at 3 m/s through where the plan is at
    ``share`` of its flight, when it is there: the first plan cannot know it will move."""
    when = share * planned.path.end_s
    velocity = np.array([3.0, -3.0])
    crossing = planned.path.position_at(when)
    times = np.arange(still_until_s, when + 60.0, 1.0)
    samples = [(0.0, tuple(crossing - velocity * (when - still_until_s)))]
    samples += [(float(t), tuple(crossing + velocity * (t - when))) for t in times]
    return Track.from_samples("crossing", MOVER_RADIUS_M, samples)


@pytest.fixture(scope="module")
def unhindered():
    # the time-aware plan, as the flight's first is made, with a mover that never comes near
    far = Track.from_samples("far", 1.0, [(0.0, (-5000.0, -5000.0))])
    return plan_city(town(), START, GOAL, moving_obstacles=[far])


def test_a_stream_flies_across_the_windows_and_replans_round_a_mover(unhindered):
    city = town()
    assert window_for(city, [(START, GOAL)], Deadline.never()) is None  # past one window
    mover = late_crosser(unhindered, 0.6, still_until_s=0.6 * unhindered.path.end_s - 15.0)
    problem = city_flight_problem(city, (START, GOAL), UAV, PlannerConfig(), Deadline.never())
    events = list(simulate(problem, [mover], SimulationConfig(), replanner=CityReplanner(city)))
    assert isinstance(events[0], PlanEvent) and events[0].plan.reached
    replans = [e for e in events if isinstance(e, ReplanEvent)]
    assert replans and all(e.reason.method == "replan" for e in replans)
    assert replans[0].reason.obstacle_id == "crossing"
    done = events[-1]
    assert isinstance(done, DoneEvent) and done.status == "reached"
    assert done.path.points[-1].tolist() == list(GOAL)
    assert done.metrics.collisions == 0 and done.metrics.separation_losses == 0
    # the flown path's clearance: measured on the whole town, as a map of it measures it
    whole = build_map(BLOCKS, bounds=BOUNDS)
    assert done.metrics.min_clearance_m == pytest.approx(
        whole.world.polyline_clearance(done.path.points), abs=1e-9
    )
    assert done.metrics.min_clearance_m >= UAV.required_clearance_m - 1e-6


def test_a_session_across_the_windows_replans_when_an_observed_mover_comes(unhindered):
    city = town()
    problem = city_flight_problem(city, (START, GOAL), UAV, PlannerConfig(), Deadline.never())
    session = ReplanSession(problem, replanner=CityReplanner(city))
    assert session.plan.reached and session.plan.path.points[-1].tolist() == list(GOAL)
    when = 0.5 * session.plan.path.end_s
    crossing = session.plan.path.position_at(when)
    velocity = np.array([3.0, -3.0])
    now = when - 10.0
    session.update_uav(now, session.plan.path.position_at(now))
    assert session.observe("m", MOVER_RADIUS_M, now - 1.0, crossing - velocity * 11.0) is None
    event = session.observe("m", MOVER_RADIUS_M, now, crossing - velocity * 10.0)
    assert event is not None and event.reason.obstacle_id == "m"
    replanned = event.plan.path
    assert replanned.times_s[0] == pytest.approx(now)
    assert replanned.points[-1].tolist() == list(GOAL)
    (separation,) = event.plan.metrics.separations
    assert separation.obstacle_id == "m"
    assert separation.distance_m >= UAV.required_clearance_m + MOVER_RADIUS_M - 1e-6


def test_a_city_flights_endpoints_are_checked_before_it_flies():
    inside = (BLOCKS[0].centroid.x, BLOCKS[0].centroid.y)
    with pytest.raises(PointInObstacleError, match="goal"):
        city_flight_problem(town(), (START, inside), UAV, PlannerConfig(), Deadline.never())


def test_the_clearance_leaves_out_the_obstacles_that_do_not_hold():
    city = town()
    line = polyline_of(np.array([START, (START[0] + 1.0, START[1])]))
    nearest = kept_distance_m(city, line, frozenset())
    index = int(city.tree.query_nearest(line)[0])
    without = kept_distance_m(city, line, frozenset({index}))
    others = [o.geometry for i, o in enumerate(city.obstacles) if i != index]
    assert nearest < without == pytest.approx(min(line.distance(g) for g in others))


class PeakCache(SubmapCache):
    """A window cache that records the most its budget counted just after each build."""

    peak_bytes = 0

    def _build(self, key, build, leased):
        built = super()._build(key, build, leased)
        self.peak_bytes = max(self.peak_bytes, self.counted_bytes)
        return built


def test_a_city_flight_builds_its_windows_by_its_deadline_and_within_the_cache(unhindered):
    gone = Deadline.never()
    gone.cancel()
    city = town()
    with pytest.raises(PlanningCancelledError):
        city_flight_problem(city, (START, GOAL), UAV, PlannerConfig(), gone)
    assert city.windows.builds == 0
    # room for one leg's window (two windows of at most 40,000 cells) and little more
    budget = int(1.5 * SubmapCache.most_bytes(town_window(), 1.0))
    city = build_city(BLOCKS, bounds=BOUNDS, config=SMALL_WINDOWS, windows=PeakCache(budget))
    problem = city_flight_problem(city, (START, GOAL), UAV, PlannerConfig(), Deadline.never())
    mover = late_crosser(unhindered, 0.6, still_until_s=0.6 * unhindered.path.end_s - 15.0)
    events = list(simulate(problem, [mover], SimulationConfig(), replanner=CityReplanner(city)))
    assert isinstance(events[-1], DoneEvent) and events[-1].status == "reached"
    assert any(isinstance(e, ReplanEvent) for e in events)
    assert city.windows.builds > 3 and 0 < city.windows.peak_bytes <= budget


def town_window():
    """The bounds of a leg's window at its largest: 40,000 cells, twice."""
    return Bounds(0.0, 0.0, 200.0, 400.0)
