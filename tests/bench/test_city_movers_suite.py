"""The city-movers suite's movers and its exact count of separation losses, on a straight flight."""

import numpy as np

from bench.suites import city_movers
from planner import Metrics, PlanResult, PlanStatus, TimedPath

# 100 m east at 4 m/s: at x = 30 at 7.5 s, at x = 80 at 20 s
FLIGHT = TimedPath([[0.0, 0.0], [100.0, 0.0]], [0.0, 25.0])
PLAN = PlanResult(FLIGHT, Metrics(100.0, 0.0, 0.0, 2, 0.0, 25.0, 0.0, 0), PlanStatus.REACHED, "x")


def test_each_mover_is_on_the_flight_when_it_is_and_crosses_its_heading():
    movers = city_movers.crossing_movers(PLAN, 3)
    for mover, share in zip(movers, (0.3, 0.55, 0.8), strict=True):
        when = share * 25.0
        assert np.allclose(mover.position_at(when), [100.0 * share, 0.0])
        assert np.allclose(mover.velocity_at(when), [0.0, city_movers.MOVER_SPEED_MPS])
    assert city_movers.losses(PLAN, movers) == 3


def test_a_flight_two_seconds_later_loses_no_separation_and_half_a_second_later_does():
    movers = city_movers.crossing_movers(PLAN, 1)  # at x = 30 at 7.5 s, 5 m/s north
    # by hand: the flight d seconds late is at (4 (t - d) - 30, 37.5 - 5 t) from the mover, a
    # line of direction (4, -5): it passes 20 d / sqrt(41) m from it, 6.25 m for d = 2 s and
    # 1.56 m for d = 0.5 s (before the flight's end, which it holds after 25 + d s)
    later = PlanResult(FLIGHT.shifted(2.0), PLAN.metrics, PLAN.status, "x")
    assert city_movers.losses(later, movers) == 0  # 3.1 m required
    slightly = PlanResult(FLIGHT.shifted(0.5), PLAN.metrics, PLAN.status, "x")
    assert city_movers.losses(slightly, movers) == 1
