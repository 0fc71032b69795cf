"""Moving obstacles with a band of heights: left out where they stay clear of the flight's heights.

A helicopter crosses the straight line between the ends exactly when the UAV would pass (x = 100
at t = 22.5 s at 4 m/s); what the UAV does about it is checked against plans made without it
and against the exact closest approach.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner import AltitudeConfig, InvalidTrackError, Track, UAVConfig, build_map, plan
from planner.moving.separation import closest_approach
from planner.problem.problem import PlanningProblem
from planner.replan.events import DoneEvent, SimulationConfig
from planner.replan.loop import simulate
from planner.replan.session import ReplanSession

START, GOAL = (10.0, 50.0), (190.0, 50.0)
SHED = [(20, 80), (30, 80), (30, 90), (20, 90)]  # far off the line: the map needs an obstacle


@pytest.fixture(scope="module")
def field():
    return build_map([SHED], bounds=(0, 0, 200, 100), resolution=1.0)


def _heli(z_min_m: float = 0.0, z_max_m: float = math.inf, t_s: float = 0.0) -> Track:
    """Northwards along x = 100, at y = 50 when the straight flight gets there.

    ``t_s``: when it sets off (a flight at a level reaches x = 100 that much later: its climb).
    """
    speed = 60.0 / 22.5
    return Track.constant_velocity(
        "heli", 5.0, t_s, (100.0, -10.0), (0.0, speed), z_min_m=z_min_m, z_max_m=z_max_m
    )


CLIMB_S = 40.0 / 3.0  # to 40 m at 3 m/s


def _uav(max_m: float = 60.0) -> UAVConfig:
    return UAVConfig(altitude=AltitudeConfig(min_m=20, max_m=max_m, cruise_m=40))


def _same(a, b) -> bool:
    return np.array_equal(a.path.points, b.path.points) and np.array_equal(
        a.path.times_s, b.path.times_s
    )


def _keeps_separation(result, track: Track, uav: UAVConfig) -> bool:
    distance, _ = closest_approach(result.path, track)
    return distance >= uav.required_clearance_m + track.radius_m - 1e-6


def test_a_helicopter_above_the_envelope_is_flown_under_as_if_absent(field):
    uav = _uav()
    without = plan(field, START, GOAL, uav=uav)
    under = plan(field, START, GOAL, uav=uav, moving_obstacles=[_heli(150, 300)])
    assert _same(under, without) and under.level is not None  # at its level, legs and all
    assert under.metrics.separations == ()


def _at_40(max_m: float = 200.0) -> UAVConfig:
    """A UAV held at 40 m (the band's bottom): its climb takes CLIMB_S."""
    return UAVConfig(altitude=AltitudeConfig(min_m=40, max_m=max_m, cruise_m=40))


def test_one_within_the_envelope_but_above_the_cruise_is_left_out_of_the_time_aware_plan(field):
    uav = _at_40()  # it could climb to the helicopter: the plan is among movers, at 40 m
    reference = plan(field, START, GOAL, uav=uav, moving_obstacles=[_heli(t_s=CLIMB_S)])
    assert _keeps_separation(reference, _heli(t_s=CLIMB_S), uav)
    assert reference.metrics.length_m > 180 + 1e-6 or reference.metrics.wait_s > 0  # avoided
    above = plan(field, START, GOAL, uav=uav, moving_obstacles=[_heli(150, 300, CLIMB_S)])
    assert above.metrics.separations == () and above.metrics.wait_s == 0
    assert above.metrics.length_m == pytest.approx(180.0, abs=1e-6)  # straight through
    assert _same(above, plan(field, START, GOAL, uav=uav))  # as without it, legs and all
    assert not _keeps_separation(above, _heli(150, 300, CLIMB_S), uav)  # in plan view: by it


@pytest.mark.parametrize("band", [(20.0, 60.0), (42.0, 300.0)])
def test_a_band_that_reaches_the_level_is_avoided(field, band):
    """At the level, or just above the cruise (within the vertical clearance)."""
    uav = _at_40()
    heli = _heli(*band, t_s=CLIMB_S)
    result = plan(field, START, GOAL, uav=uav, moving_obstacles=[heli])
    assert _keeps_separation(result, heli, uav)
    assert [s.obstacle_id for s in result.metrics.separations] == ["heli"]


def test_a_crane_beside_the_climb_is_met_by_the_legs_and_flown_over(field):
    """From the ground to 10 m: the climb and the descent pass its band, the level does not."""
    uav = _at_40()
    crane = _heli(0.0, 10.0, CLIMB_S)
    result = plan(field, START, GOAL, uav=uav, moving_obstacles=[crane])
    assert _same(result, plan(field, START, GOAL, uav=uav))  # straight over it at 40 m
    assert not _keeps_separation(result, crane, uav)  # in plan view the two meet at x = 100
    (met,) = result.metrics.separations  # met in height on the legs only: far off
    assert met.obstacle_id == "heli" and met.distance_m > 50


def test_flat_plans_keep_every_mover(field):
    banded = plan(field, START, GOAL, moving_obstacles=[_heli(150, 300)])
    every_height = plan(field, START, GOAL, moving_obstacles=[_heli()])
    assert _same(banded, every_height) and _keeps_separation(banded, _heli(), UAVConfig())


def test_the_closed_loop_and_a_session_leave_it_out_too(field):
    uav = _uav(max_m=200)
    problem = PlanningProblem.checked(field, START, GOAL, uav)
    sim = SimulationConfig(observe="full")
    done = list(simulate(problem, [_heli(150, 300)], sim))[-1]
    assert isinstance(done, DoneEvent) and done.status == "reached"
    assert done.metrics.separations == () and done.metrics.replans == 0
    assert done.metrics.separation_losses == 0
    met = list(simulate(problem, [_heli(20, 60)], sim))[-1]
    assert [s.obstacle_id for s in met.metrics.separations] == ["heli"]
    assert met.metrics.separation_losses == 0
    session = ReplanSession(
        PlanningProblem.checked(field, START, GOAL, uav, None, None, [_heli(150, 300)])
    )
    assert session.plan.metrics.separations == ()


def test_a_band_is_checked_and_kept_by_what_the_loop_makes_of_a_track():
    heli = _heli(150, 300)
    assert (heli.observed_until(5.0).z_min_m, heli.shifted(2.0).z_max_m) == (150, 300)
    for low, high in [(60, 60), (-1, 10), (math.nan, 10), (10, math.nan), (math.inf, math.inf)]:
        with pytest.raises(InvalidTrackError) as raised:
            Track.from_samples("x", 1.0, [(0.0, (0, 0))], z_min_m=low, z_max_m=high)
        assert raised.value.reason == "bad_band"
