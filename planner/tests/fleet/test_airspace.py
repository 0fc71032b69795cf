"""Motions on the shared clock and their exact conflicts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner import TimedPath, plan
from planner.fleet.airspace import (
    Motion,
    conflict_between,
    conflicting_pairs,
    first_conflict,
    motion_of_plan,
)
from planner.moving.separation import closest_approach


def _line(id, start, end, t0, t1, radius=0.5, safety=0.5):
    return Motion(id, radius, safety, TimedPath([start, end], [t0, t1]))


def test_crossing_at_right_angles_is_found_exactly():
    east = _line("east", (0, 0), (40, 0), 0, 10)  # 4 m/s
    north = _line("north", (20, -20), (20, 20), 0, 10)
    found = conflict_between(east, north)
    assert found is not None
    assert (found.first_id, found.second_id) == ("east", "north")
    assert found.distance_m == pytest.approx(0.0, abs=1e-12)
    assert found.time_s == pytest.approx(5.0)
    assert found.required_m == pytest.approx(1.5)


def test_the_closest_approach_of_offset_crossings_is_closed_form():
    # Same speed, one passes the crossing point 1 s after the other: the smallest distance of
    # two points at 4 m/s on perpendicular lines, 4 m apart in arrival, is 4 / sqrt(2).
    east = _line("east", (0, 0), (40, 0), 0, 10)
    north = _line("north", (20, -20), (20, 20), 1, 11, radius=1.5, safety=1.0)
    found = conflict_between(east, north)
    assert found is not None and found.distance_m == pytest.approx(4 / math.sqrt(2))
    assert found.required_m == pytest.approx(0.5 + 1.5 + 1.0)  # the larger safety distance
    wide = _line("north", (20, -20), (20, 20), 1, 11, radius=1.0, safety=1.0)
    assert conflict_between(east, wide) is None  # 2.83 m apart, 2.5 m required


def test_a_distance_equal_to_the_requirement_is_not_a_conflict():
    a = _line("a", (0, 0), (10, 0), 0, 10)
    b = _line("b", (0, 1.5), (10, 1.5), 0, 10)
    assert conflict_between(a, b) is None
    assert conflict_between(a, _line("b", (0, 1.49), (10, 1.49), 0, 10)) is not None


def test_motions_conflict_only_while_both_are_in_the_airspace():
    a = _line("a", (0, 0), (10, 0), 0, 10)
    later = _line("b", (0, 0), (10, 0), 10.5, 20)  # same path, after a left
    assert conflict_between(a, later) is None
    touching = _line("b", (10, 0), (20, 0), 10, 20)  # starts where and when a ends
    assert conflict_between(a, touching) is not None


def test_the_check_agrees_both_ways_and_with_dense_sampling():
    rng = np.random.default_rng(7)
    for _ in range(30):
        a_times, a_points = np.cumsum(rng.uniform(0.5, 3, 6)), rng.uniform(0, 30, (6, 2))
        b_times, b_points = np.cumsum(rng.uniform(0.5, 3, 5)), rng.uniform(0, 30, (5, 2))
        a = Motion("a", 0.5, 0.5, TimedPath(a_points, a_times))
        b = Motion("b", 0.5, 0.5, TimedPath(b_points, b_times))
        start, end = max(a.start_s, b.start_s), min(a.end_s, b.end_s)
        if start >= end:
            continue
        t = np.linspace(start, end, 20_001)
        gap = np.hypot(
            np.interp(t, a_times, a_points[:, 0]) - np.interp(t, b_times, b_points[:, 0]),
            np.interp(t, a_times, a_points[:, 1]) - np.interp(t, b_times, b_points[:, 1]),
        )
        ab = conflict_between(Motion(**{**a.__dict__, "radius_m": 1e3}), b)
        ba = conflict_between(b, Motion(**{**a.__dict__, "radius_m": 1e3}))
        assert ab is not None and ba is not None
        assert ab.distance_m == pytest.approx(ba.distance_m, abs=1e-9)
        assert ab.distance_m <= gap.min() + 1e-12
        assert ab.distance_m == pytest.approx(gap.min(), abs=0.02)


def test_a_motion_as_a_track_for_another_uav():
    east = _line("east", (0, 0), (40, 0), 100, 110, radius=0.5, safety=1.0)
    track = east.track_for(departure_s=100.0, safety_distance_m=0.6)
    assert track.radius_m == pytest.approx(0.5 + 0.4)  # its larger safety distance, carried
    assert track.position_at(5.0).tolist() == [20.0, 0.0]
    assert track.position_at(50.0).tolist() == [40.0, 0.0]  # held after its span
    assert track.position_at(-5.0).tolist() == [0.0, 0.0]  # and before it
    north = TimedPath([[20.0, -20.0], [20.0, 20.0]], [0.0, 10.0])
    assert closest_approach(north, track) == pytest.approx((0.0, 5.0))


def test_a_plan_becomes_a_motion_that_holds_at_its_goal():
    result = plan([], (1, 1), (9, 1), bounds=(0, 0, 10, 10))
    motion = motion_of_plan("u", result, 50.0, 0.5, 0.6, hold_s=10.0)
    assert motion.path.times_s.tolist() == [50.0, 52.0, 62.0]
    assert motion.path.points.tolist() == [[1, 1], [9, 1], [9, 1]]
    assert motion_of_plan("u", result, 0.0, 0.5, 0.6, hold_s=0.0).end_s == 2.0


def test_pairs_and_first_conflict():
    a = _line("a", (0, 0), (40, 0), 0, 10)
    b = _line("b", (20, -20), (20, 20), 0, 10)
    c = _line("c", (0, 30), (40, 30), 0, 10)
    d = _line("d", (40, 0), (0, 0), 0, 10)  # head-on with a, crossing b at the same point
    assert [(x.first_id, x.second_id) for x in conflicting_pairs([a, b, c, d])] == [
        ("a", "b"),
        ("a", "d"),
        ("b", "d"),
    ]
    assert first_conflict(c, [a, b, d]) is None
    found = first_conflict(a, [c, d, b])
    assert found is not None and found.second_id == "d"
