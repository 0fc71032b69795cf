"""Fleets in 3D: missions on different levels may cross; a conflicting one may change level."""

from __future__ import annotations

import numpy as np

from planner import AltitudeConfig, TimedPath, UAVConfig, build_map
from planner.fleet.airspace import FleetSeparation, Motion, conflict_between, conflicting_pairs
from planner.fleet.missions import FleetConfig, FleetProblem, Mission, MissionPlan
from planner.fleet.prioritized import plan_fleet
from planner.moving.separation import closest_approach
from planner.moving.tracks import Track

OPEN = build_map([], bounds=(0, 0, 100, 100), resolution=1.0)
UNCERTAINTY_M = 5.0  # each band is its cruise height +- this
LEVELS = FleetConfig(level_step_m=15.0, height_uncertainty_m=UNCERTAINTY_M)


def _at(cruise_m: float, low_m: float = 20.0, high_m: float = 120.0) -> UAVConfig:
    return UAVConfig(altitude=AltitudeConfig(min_m=low_m, max_m=high_m, cruise_m=cruise_m))


def _cross(east_uav: UAVConfig, north_uav: UAVConfig) -> tuple[Mission, Mission]:
    """East-west and south-north across the middle, meeting at (50, 50) at the same time."""
    east = Mission("east", (10.0, 50.0), (90.0, 50.0), uav=east_uav)
    north = Mission("north", (50.0, 10.0), (50.0, 90.0), uav=north_uav)
    return east, north


def _plans(problem: FleetProblem) -> list[MissionPlan]:
    result = plan_fleet(problem)
    assert all(isinstance(o, MissionPlan) for o in result.outcomes)
    assert result.conflicts == ()
    return result.plans


def _flown(plan: MissionPlan, band: tuple[float, float]) -> Motion:
    """The test's own motion of an answer: its path from departure, held 30 s, in ``band``."""
    path = plan.result.path.shifted(plan.mission.departure_s)
    held = path.held_until(path.times_s[-1] + 30.0)
    return Motion(plan.mission.id, plan.mission.uav.radius_m, 0.6, held, band)


def test_missions_crossing_on_levels_far_apart_both_fly_solo():
    east, north = _cross(_at(40.0), _at(100.0))
    result = plan_fleet(FleetProblem(OPEN, (east, north), fleet=LEVELS))
    assert result.solo_conflicts == 0 and result.conflicts == ()
    first, second = result.plans
    assert (first.method, second.method) == ("solo", "solo")
    assert (first.cruise_m, second.cruise_m) == (40.0, 100.0)
    assert first.delay_s == second.delay_s == 0.0
    # the same paths at one height would have met: the heights alone keep them apart
    distance, _ = closest_approach(first.result.path, _track(second))
    assert distance < 1.0


def _track(plan: MissionPlan) -> Track:
    points, times = plan.result.path.points, plan.result.path.times_s
    samples = [(float(t), (float(x), float(y))) for t, (x, y) in zip(times, points, strict=True)]
    return Track.from_samples(plan.mission.id, 0.5, samples)


def test_a_conflict_at_one_height_moves_the_later_mission_to_the_nearest_clear_level():
    east, north = _cross(_at(40.0), _at(40.0))
    result = plan_fleet(FleetProblem(OPEN, (east, north), fleet=LEVELS))
    assert result.solo_conflicts == 1 and result.conflicts == ()
    first, second = result.plans
    assert first.method == "solo" and first.cruise_m == 40.0
    assert second.method == "level" and second.cruise_m == 25.0  # 15 m below: nearest, clear
    assert second.delay_s == 0.0 and second.extra_length_m == 0.0
    assert np.array_equal(second.result.path.points, second.solo.path.points)
    # the oracle: the bands, made here from the heights, are the vertical separation apart
    assert first.cruise_m is not None and second.cruise_m is not None
    gap = abs(first.cruise_m - second.cruise_m) - 2 * UNCERTAINTY_M
    assert gap >= FleetSeparation().vertical_m
    bands = [(c - UNCERTAINTY_M, c + UNCERTAINTY_M) for c in (first.cruise_m, second.cruise_m)]
    flown = [_flown(first, bands[0]), _flown(second, bands[1])]
    assert conflicting_pairs(flown) == []
    assert len(conflicting_pairs([flown[0], flown[1].at_band(bands[0])])) == 1


def test_a_level_taken_below_is_skipped_when_something_flies_there():
    east, north = _cross(_at(40.0), _at(40.0))
    below = Mission("below", (50.0, 10.0), (50.0, 90.0), uav=_at(25.0, low_m=25.0))
    first, second, third = _plans(FleetProblem(OPEN, (east, below, north), fleet=LEVELS))
    assert (first.method, second.method) == ("solo", "solo")
    assert third.method == "level" and third.cruise_m == 55.0  # 25 m is taken: 55 m next


def test_a_mission_whose_band_has_no_other_level_is_planned_around_as_before():
    narrow = _at(40.0, low_m=35.0, high_m=50.0)  # 25 and 55 m are outside its band
    east, north = _cross(_at(40.0), narrow)
    first, second = _plans(FleetProblem(OPEN, (east, north), fleet=LEVELS))
    assert second.method == "time_aware" and second.cruise_m == 40.0 and second.delay_s > 0
    grounded = FleetConfig(level_step_m=15.0, height_uncertainty_m=5.0, time_aware=False)
    first, second = _plans(FleetProblem(OPEN, (east, north), fleet=grounded))
    assert second.method == "ground_delay" and second.delay_s > 0


def test_without_a_level_step_a_mission_keeps_its_height():
    east, north = _cross(_at(40.0), _at(40.0))
    fleet = FleetConfig(height_uncertainty_m=UNCERTAINTY_M)
    first, second = _plans(FleetProblem(OPEN, (east, north), fleet=fleet))
    assert second.method == "time_aware" and second.cruise_m == 40.0


def test_motions_clear_in_height_are_not_in_the_way_of_a_plan_around_the_others():
    """A UAV at 100 m hovers over the middle: the plan around east (at 40 m, the same level)
    may pass under it, so it is the plan around east alone; at every height it is kept off."""
    east, north = _cross(_at(40.0), _at(40.0, low_m=40.0, high_m=40.0))
    hover = TimedPath([[50.0, 50.0], [50.0, 50.0]], [0.0, 600.0])
    high = Motion("high", 3.0, 0.6, hover, (95.0, 105.0))
    fleet = FleetConfig(height_uncertainty_m=UNCERTAINTY_M)
    alone = _plans(FleetProblem(OPEN, (east, north), fleet=fleet))[1]
    under = _plans(FleetProblem(OPEN, (east, north), airspace=(high,), fleet=fleet))[1]
    assert under.method == alone.method == "time_aware"
    assert np.array_equal(under.result.path.points, alone.result.path.points)
    hovering = Track.from_samples("high", 3.0, [(0.0, (50.0, 50.0))])
    assert closest_approach(under.result.path, hovering)[0] < 1.0  # right under it
    flat = Motion("high", 3.0, 0.6, hover)  # at every height: now it is in the way
    around = _plans(FleetProblem(OPEN, (east, north), airspace=(flat,), fleet=fleet))[1]
    assert closest_approach(around.result.path, hovering)[0] >= 3.0 + 0.5 + 0.6 - 1e-6


def test_a_horizontal_separation_keeps_parallel_missions_apart():
    east = Mission("east", (10.0, 50.0), (90.0, 50.0), uav=_at(40.0))
    beside = Mission("beside", (10.0, 60.0), (90.0, 60.0), uav=_at(40.0))  # 10 m apart
    assert plan_fleet(FleetProblem(OPEN, (east, beside))).solo_conflicts == 0
    wide = FleetConfig(separation=FleetSeparation(horizontal_m=15.0))
    result = plan_fleet(FleetProblem(OPEN, (east, beside), fleet=wide))
    assert result.solo_conflicts == 1 and result.conflicts == ()
    first, second = result.plans
    shifted = second.result.path.shifted(second.mission.departure_s)
    samples = [
        (float(t), (float(x), float(y)))
        for t, (x, y) in zip(first.result.path.times_s, first.result.path.points, strict=True)
    ]
    held = Track.from_samples("east", 0.5, samples, velocity_after_mps=(0.0, 0.0))
    end = min(shifted.end_s, first.result.path.end_s + 30.0)
    distance, _ = closest_approach(shifted.between(shifted.start_s, end), held)
    assert distance >= 15.0 - 1e-6


def test_bands_the_vertical_separation_apart_never_conflict():
    east = Motion("east", 0.5, 0.5, TimedPath([[0.0, 0.0], [40.0, 0.0]], [0.0, 10.0]))
    north = Motion("north", 0.5, 0.5, TimedPath([[20.0, -20.0], [20.0, 20.0]], [0.0, 10.0]))
    low, high = east.at_band((25.0, 35.0)), north.at_band((40.0, 50.0))
    assert conflict_between(low, high) is None  # 5 m between the bands: the default
    assert conflict_between(low, north.at_band((39.9, 50.0))) is not None
    assert conflict_between(low, high, FleetSeparation(vertical_m=5.1)) is not None
    assert conflict_between(low, north) is not None  # a motion at every height meets any band
