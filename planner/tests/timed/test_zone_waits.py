"""Zones with periods in the time-aware search: it waits for a zone to close, or goes round.

Flat, among movers, and at a level (where the zone's windows run on the climb's clock).
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from planner import (
    ActivePeriod,
    AltitudeConfig,
    Obstacle,
    ObstacleKind,
    PlanResult,
    Track,
    UAVConfig,
    ZoneTerms,
    build_map,
    plan,
)

# A wall across the map with one gate (y 16 to 24) that a zone fills; the way round the wall's
# far end (y 190) is about 350 m long against 50 m straight through the gate.
BOUNDS = (0, 0, 60, 200)
START, GOAL = (5.0, 20.0), (55.0, 20.0)
GATE = shapely.box(28, 16, 32, 24)
WALLS = [
    Obstacle("low", shapely.box(28, 0, 32, 16)),
    Obstacle("high", shapely.box(28, 24, 32, 190)),
]
UAV = UAVConfig()
REQUIRED_M = UAV.required_clearance_m
SPEED = UAV.speed_mps
TERMS = ZoneTerms()  # a local map: periods are seconds after departure
ALGORITHMS = ("astar_apf", "astar_smooth")


def _city(*periods: tuple[float, float]):
    active = tuple(ActivePeriod(start, end, after_departure=True) for start, end in periods)
    gate = Obstacle("gate", GATE, ObstacleKind.NO_FLY, active=active)
    return build_map([*WALLS, gate], bounds=BOUNDS)


def _clear_while_holding(result: PlanResult, windows, step_s: float = 0.01) -> bool:
    """Every point of the path keeps the clearance from the gate while it holds (sampled).

    Sampled every ``step_s``: a point between samples is at most ``SPEED * step_s / 2`` from
    one, so the samples must keep that much more.
    """
    points, times = result.path.points, result.path.times_s
    slack = SPEED * step_s / 2 + 1e-6
    for i in range(len(points) - 1):
        a, b, t_a, t_b = points[i], points[i + 1], times[i], times[i + 1]
        count = max(int(np.ceil((t_b - t_a) / step_s)), 1) + 1
        for s in np.linspace(0.0, 1.0, count):
            t = t_a + s * (t_b - t_a)
            if not any(start - step_s <= t <= end + step_s for start, end in windows):
                continue
            xy = shapely.Point(a + s * (b - a))
            if shapely.distance(xy, GATE) < REQUIRED_M - slack:
                return False
    return True


def _way_round_arrival(algorithm: str) -> float:
    """The arrival with the gate closed throughout (the plan of a zone with no periods)."""
    return plan(_city(), START, GOAL, algorithm=algorithm, zones=TERMS).metrics.arrival_s


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_a_gate_closed_for_the_first_40_s_is_waited_out_at_its_edge(algorithm):
    result = plan(_city((0.0, 40.0)), START, GOAL, algorithm=algorithm, zones=TERMS)
    metrics = result.metrics
    # straight through the gate (a grid path: within a cell of the 50 m line)
    assert metrics.length_m == pytest.approx(50.0, abs=1.5)
    # it waits at the gate's edge until it opens: it may not be within 1.1 m of x = 28 (x >
    # 26.9) before t = 40, so it arrives no earlier than 40 s + the 28.1 m left, and it waits
    # within two cells of that edge (a step into the gate's cells closes its first cell too)
    assert 40.0 + (GOAL[0] - 26.9) / SPEED <= metrics.arrival_s <= 40.0 + (GOAL[0] - 23.9) / SPEED
    assert metrics.arrival_s == pytest.approx(metrics.length_m / SPEED + metrics.wait_s)
    assert metrics.zone_wait_s == pytest.approx(metrics.wait_s) and metrics.wait_s > 30.0
    assert metrics.arrival_s < _way_round_arrival(algorithm) - 30.0
    assert _clear_while_holding(result, [(0.0, 40.0)])


def test_a_gate_closed_for_the_first_8_s_is_waited_out_briefly():
    # at 4 m/s the UAV reaches the gate's clearance (x = 26.9) at 5.5 s: it waits until 8 s
    result = plan(_city((0.0, 8.0)), START, GOAL, zones=TERMS)
    metrics = result.metrics
    assert metrics.zone_wait_s == pytest.approx(metrics.wait_s) and 0.0 < metrics.wait_s < 8.0
    assert 8.0 + (GOAL[0] - 26.9) / SPEED <= metrics.arrival_s <= 8.0 + (GOAL[0] - 23.9) / SPEED
    assert _clear_while_holding(result, [(0.0, 8.0)])


@pytest.mark.parametrize("periods", [[(0.0, 2.0)], [(100.0, 200.0)]])
def test_a_gate_closed_only_before_or_after_the_flight_passes_is_flown_straight(periods):
    # closed until 2 s (the UAV is there from 5.5 s) or from 100 s (it has passed by 8 s)
    result = plan(_city(*periods), START, GOAL, zones=TERMS)
    assert result.metrics.length_m == pytest.approx(50.0)
    assert result.metrics.wait_s == 0.0 and result.metrics.arrival_s == pytest.approx(12.5)
    assert _clear_while_holding(result, periods)


def test_a_gate_closed_throughout_the_horizon_is_gone_round():
    result = plan(_city((0.0, 1e9)), START, GOAL, zones=TERMS)
    assert result.metrics.arrival_s == pytest.approx(_way_round_arrival("astar_apf"))
    assert result.metrics.zone_wait_s is None  # the static plan answered
    assert _clear_while_holding(result, [(0.0, 1e9)])


def test_among_movers_the_gate_is_waited_out_as_well():
    far = Track.constant_velocity("far", 1.0, 0.0, (50.0, 150.0), (0.0, 0.0))  # never in the way
    city = _city((0.0, 40.0))
    result = plan(city, START, GOAL, algorithm="astar_smooth", zones=TERMS, moving_obstacles=[far])
    metrics = result.metrics
    assert metrics.separations  # planned among the movers
    assert metrics.length_m == pytest.approx(50.0, abs=1.5)
    assert 40.0 + (GOAL[0] - 26.9) / SPEED <= metrics.arrival_s <= 40.0 + (GOAL[0] - 23.9) / SPEED
    assert metrics.zone_wait_s == pytest.approx(metrics.wait_s) and metrics.wait_s > 30.0
    assert _clear_while_holding(result, [(0.0, 40.0)])


def test_a_soft_zone_elsewhere_on_the_map_leaves_the_wait_as_it_is():
    # the zones' masks run over the obstacles and then the soft zones: a soft zone far from the
    # route must neither break the zones' own maps nor change the wait
    gate = Obstacle(
        "gate", GATE, ObstacleKind.NO_FLY, active=(ActivePeriod(0.0, 40.0, after_departure=True),)
    )
    soft = Obstacle("soft", shapely.box(5, 150, 25, 170), ObstacleKind.SOFT, weight=2.0)
    city = build_map([*WALLS, gate, soft], bounds=BOUNDS)
    result = plan(city, START, GOAL, zones=TERMS)
    alone = plan(_city((0.0, 40.0)), START, GOAL, zones=TERMS)
    assert result.metrics.zone_wait_s == pytest.approx(alone.metrics.zone_wait_s)
    assert result.metrics.arrival_s == pytest.approx(alone.metrics.arrival_s)
    assert result.metrics.soft_zone_length_m == 0.0


# At a level of 30 m (climb 10 s at 3 m/s, descent 20 s at 1.5 m/s) the stretch's clock starts
# when the climb ends: the UAV reaches the gate's clearance 5.5 s later, at t = 15.5 s.
LEVEL_UAV = UAVConfig(altitude=AltitudeConfig(min_m=30.0, max_m=30.0, cruise_m=30.0))
CLIMB_S, DESCENT_S = 10.0, 20.0


def _gate_wait(result: PlanResult) -> tuple[float, float]:
    """The one wait at a level (two waypoints at one place and height): its start and end."""
    points, times, heights = result.path.points, result.path.times_s, result.level.heights_m
    [wait] = [
        (float(times[i]), float(times[i + 1]))
        for i in range(len(points) - 1)
        if np.array_equal(points[i], points[i + 1]) and heights[i] == heights[i + 1] == 30.0
    ]
    return wait


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_at_a_level_a_gate_closed_for_the_first_40_s_is_waited_out_at_its_edge(algorithm):
    city = _city((0.0, 40.0))
    result = plan(city, START, GOAL, algorithm=algorithm, uav=LEVEL_UAV, zones=TERMS)
    metrics, flat = result.metrics, plan(city, START, GOAL, algorithm=algorithm, zones=TERMS)
    assert result.level.cruise_m == 30.0
    assert metrics.length_m == pytest.approx(flat.metrics.length_m)  # through the gate
    # it waits at the gate's edge, from reaching it after the climb until the flat plan's
    # wait ends (the zone's windows on the climb's clock): it arrives the descent after it
    start_s, end_s = _gate_wait(result)
    # a diagonal step and 19 m to (24.5, 20.5), two cells short of the gate's clearance
    assert start_s == pytest.approx(CLIMB_S + (np.sqrt(0.5) + 19.0) / SPEED)
    assert end_s == pytest.approx(_gate_wait_flat(flat)[1]) == pytest.approx(39.75)
    assert metrics.arrival_s == pytest.approx(flat.metrics.arrival_s + DESCENT_S)
    assert metrics.arrival_s == pytest.approx(67.6768, abs=1e-4)
    assert metrics.zone_wait_s == pytest.approx(end_s - start_s)  # the climb is no wait
    held = plan(_city(), START, GOAL, algorithm=algorithm, uav=LEVEL_UAV, zones=TERMS)
    assert metrics.arrival_s < held.metrics.arrival_s - 40.0  # round the wall's far end
    assert held.metrics.zone_wait_s is None
    assert _clear_while_holding(result, [(0.0, 40.0)])


def test_at_a_level_the_wait_ends_on_the_zones_clock_not_the_stretchs():
    # closed until 20 s: reached at 14.93 s after the 10 s climb, left at 19.75 s (not 29.75)
    result = plan(_city((0.0, 20.0)), START, GOAL, uav=LEVEL_UAV, zones=TERMS)
    start_s, end_s = _gate_wait(result)
    assert start_s == pytest.approx(CLIMB_S + (np.sqrt(0.5) + 19.0) / SPEED)
    assert end_s == pytest.approx(19.75)
    assert result.metrics.arrival_s == pytest.approx(47.6768, abs=1e-4)
    assert _clear_while_holding(result, [(0.0, 20.0)])


@pytest.mark.parametrize("periods", [[(0.0, 12.0)], [(0.0, 40.0)]])
def test_at_a_level_a_gate_passed_after_it_opens_or_flown_under_is_not_waited_for(periods):
    # closed until 12 s: the flat plan would wait (it is at the gate at 5.5 s), at a level the
    # UAV is there at 15.5 s; and a zone whose floor (40 m) is 5 m over the level holds above it
    floor_m = 40.0 if periods == [(0.0, 40.0)] else 0.0
    active = tuple(ActivePeriod(a, b, after_departure=True) for a, b in periods)
    gate = Obstacle("gate", GATE, ObstacleKind.NO_FLY, base_m=floor_m, active=active)
    city = build_map([*WALLS, gate], bounds=BOUNDS)
    result = plan(city, START, GOAL, uav=LEVEL_UAV, zones=TERMS)
    metrics = result.metrics
    assert metrics.length_m == pytest.approx(50.0) and metrics.wait_s == 0.0
    assert metrics.arrival_s == pytest.approx(CLIMB_S + 50.0 / SPEED + DESCENT_S)  # 42.5 s
    assert metrics.zone_wait_s is None  # the static plan answered: it meets no zone


def _gate_wait_flat(result: PlanResult) -> tuple[float, float]:
    points, times = result.path.points, result.path.times_s
    [wait] = [
        (float(times[i]), float(times[i + 1]))
        for i in range(len(points) - 1)
        if np.array_equal(points[i], points[i + 1])
    ]
    return wait


def test_at_a_level_among_movers_the_gate_is_waited_out_as_well():
    far = Track.constant_velocity("far", 1.0, 0.0, (50.0, 150.0), (0.0, 0.0))  # never in the way
    city = _city((0.0, 40.0))
    alone = plan(city, START, GOAL, algorithm="astar_smooth", uav=LEVEL_UAV, zones=TERMS)
    result = plan(
        city,
        START,
        GOAL,
        algorithm="astar_smooth",
        uav=LEVEL_UAV,
        zones=TERMS,
        moving_obstacles=[far],
    )
    metrics = result.metrics
    assert metrics.separations  # planned among the movers, at the level
    assert _gate_wait(result) == pytest.approx(_gate_wait(alone))  # until 39.75 s, as alone
    assert metrics.arrival_s == pytest.approx(alone.metrics.arrival_s)
    assert metrics.zone_wait_s == pytest.approx(alone.metrics.zone_wait_s)
    assert _clear_while_holding(result, [(0.0, 40.0)])
