import math

import numpy as np
import pytest

from planner.core.timed_path import TimedPath
from planner.moving.separation import closest_approach, first_loss, separations
from planner.moving.tracks import Track

STRAIGHT = TimedPath([[0.0, 0.0], [20.0, 0.0]], [0.0, 10.0])  # 2 m/s along x


def test_head_on():
    other = Track.constant_velocity("h", 1.0, 0.0, (20.0, 0.0), (-2.0, 0.0))
    assert closest_approach(STRAIGHT, other) == (0.0, 5.0)
    assert first_loss(STRAIGHT, other, 2.0) == 4.5


def test_crossing_at_right_angles():
    # mover goes up x = 10 at 2 m/s, at (10, -10) at t = 0: both reach (10, 0) at t = 5
    other = Track.constant_velocity("c", 1.0, 0.0, (10.0, -10.0), (0.0, 2.0))
    assert closest_approach(STRAIGHT, other) == (0.0, 5.0)
    # one second late: relative position (-2, 2) + t' (2, -2) ... closest at t = 5.5
    late = Track.constant_velocity("c", 1.0, 1.0, (10.0, -10.0), (0.0, 2.0))
    distance, when = closest_approach(STRAIGHT, late)
    assert when == pytest.approx(5.5)
    assert distance == pytest.approx(math.sqrt(2.0))


def test_parallel_same_velocity_is_constant_distance_first_instant():
    other = Track.constant_velocity("p", 1.0, 0.0, (0.0, 3.0), (2.0, 0.0))
    assert closest_approach(STRAIGHT, other) == (3.0, 0.0)
    assert first_loss(STRAIGHT, other, 3.0) is None
    assert first_loss(STRAIGHT, other, 3.5) == 0.0


def test_overtaking_slower_mover_ahead():
    other = Track.constant_velocity("o", 1.0, 0.0, (5.0, 0.0), (1.0, 0.0))
    # gap 5 - t closes at t = 5 (x = 10)
    assert closest_approach(STRAIGHT, other) == (0.0, 5.0)


def test_hold_before_first_sample():
    # mover waits at (10, 1) until t = 8, then leaves upwards: we pass under it at t = 5
    other = Track.from_samples("w", 0.5, [(8.0, (10.0, 1.0)), (9.0, (10.0, 5.0))])
    assert closest_approach(STRAIGHT, other) == (1.0, 5.0)


def test_constant_velocity_after_last_sample():
    # samples end at t = 1 at (16, 4) moving down 1 m/s: at (16, 0) at t = 5... we pass x = 16 at 8
    other = Track.from_samples("a", 0.5, [(0.0, (16.0, 5.0)), (1.0, (16.0, 4.0))])
    distance, when = closest_approach(STRAIGHT, other)
    # relative at t: (2t - 16, 5 - t); minimise (2t-16)^2 + (5-t)^2 -> t = 37/5
    assert when == pytest.approx(7.4)
    assert distance == pytest.approx(math.hypot(2 * 7.4 - 16, 5 - 7.4))


def test_uav_holds_outside_its_span_and_waits():
    # wait at (0, 0) from t 0 to 4, then fly to (8, 0) by t 8
    times = np.array([0.0, 4.0, 8.0])
    points = np.array([[0.0, 0.0], [0.0, 0.0], [8.0, 0.0]])
    path = TimedPath(points, times)
    other = Track.constant_velocity("x", 0.5, 0.0, (4.0, -4.0), (0.0, 1.0))
    # mover crosses y = 0 at t = 4 while we still wait 4 m away; then, s = t - 4, the
    # relative position is (2s - 4, -s): closest at s = 1.6, sqrt(3.2) m
    distance, when = closest_approach(path, other)
    assert when == pytest.approx(5.6)
    assert distance == pytest.approx(math.sqrt(3.2))
    waiting_only = closest_approach(TimedPath(points[:2], times[:2]), other)
    assert waiting_only == (4.0, 4.0)
    single = closest_approach(TimedPath([[0.0, 0.0]], [3.0]), other)
    assert single == (pytest.approx(math.hypot(4.0, 1.0)), 3.0)


def test_separations_in_order():
    a = Track.constant_velocity("a", 1.0, 0.0, (20.0, 0.0), (-2.0, 0.0))
    b = Track.from_samples("b", 1.0, [(0.0, (10.0, 6.0))])
    found = separations(STRAIGHT, [a, b])
    assert [(s.obstacle_id, s.distance_m, s.time_s) for s in found] == [
        ("a", 0.0, 5.0),
        ("b", 6.0, 5.0),
    ]


def test_exact_is_never_above_dense_sampling_and_close_to_it():
    rng = np.random.default_rng(7)
    for _ in range(200):
        times = np.cumsum(rng.uniform(0.0, 3.0, 6))
        points = rng.uniform(-20, 20, (6, 2))
        samples = [
            (float(t), tuple(p))
            for t, p in zip(
                np.cumsum(rng.uniform(0.1, 4.0, 4)) - 2.0, rng.uniform(-20, 20, (4, 2)), strict=True
            )
        ]
        track = Track.from_samples("r", 1.0, samples)
        timed = TimedPath(points, times)
        distance, when = closest_approach(timed, track)
        dense = np.linspace(times[0], times[-1], 20001)
        path = np.column_stack([np.interp(dense, times, points[:, i]) for i in range(2)])
        sampled = np.hypot(*(path - track.position_at(dense)).T)
        assert distance <= sampled.min() + 1e-9
        assert distance >= sampled.min() - 0.05
        at = np.array([np.interp(when, times, points[:, i]) for i in range(2)])
        assert np.hypot(*(at - track.position_at(when))) == pytest.approx(distance, abs=1e-9)
        loss = first_loss(timed, track, distance + 0.5)
        assert loss is not None and loss <= when + 1e-9
        assert sampled[dense < loss - 1e-6].min(initial=np.inf) >= distance + 0.5 - 1e-6
        assert first_loss(timed, track, distance - 1e-6) is None


def test_the_part_of_a_timed_path_between_two_times():
    path = TimedPath([[0.0, 0.0], [0.0, 0.0], [8.0, 0.0]], [0.0, 4.0, 8.0])
    part = path.between(2.0, 6.0)
    assert part.times_s.tolist() == [2.0, 4.0, 6.0]
    assert part.points.tolist() == [[0, 0], [0, 0], [4, 0]]
    assert path.between(9.0, 12.0).points.tolist() == [[8, 0], [8, 0]]
    assert path.between(3.0, 3.0).times_s.tolist() == [3.0]


def test_bad_path():
    track = Track.from_samples("a", 1.0, [(0.0, (0, 0))])
    with pytest.raises(ValueError):
        closest_approach(TimedPath(np.zeros((2, 2)), [1.0, 0.0]), track)
    with pytest.raises(ValueError):
        TimedPath(np.zeros((3, 2)), [0.0, 1.0])
    with pytest.raises(ValueError):
        TimedPath(np.zeros((0, 2)), [])
