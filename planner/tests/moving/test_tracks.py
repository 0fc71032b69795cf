import math

import numpy as np
import pytest

from planner.core.errors import InvalidTrackError, PlanningError
from planner.moving.tracks import Track


def test_linear_between_samples_held_before_and_last_velocity_after():
    track = Track.from_samples("a", 1.0, [(2.0, (0, 0)), (4.0, (4, 0)), (6.0, (4, 2))])
    got = track.position_at([0.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0])
    assert got.tolist() == [[0, 0], [0, 0], [2, 0], [4, 0], [4, 1], [4, 2], [4, 4]]
    assert track.position_at(3.0).shape == (2,)
    assert track.velocity_at(1.0).tolist() == [0, 0]
    assert track.velocity_at(2.0).tolist() == [2, 0]
    assert track.velocity_at(9.0).tolist() == [0, 1]
    assert track.max_speed_mps == 2.0


def test_last_two_samples_at_one_position_hold_there():
    track = Track.from_samples("done", 0.5, [(0.0, (0, 0)), (1.0, (3, 4)), (2.0, (3, 4))])
    assert track.position_at(100.0).tolist() == [3, 4]


def test_constant_velocity_and_single_sample():
    moving = Track.constant_velocity("m", 0.5, 1.0, (0.0, 0.0), (1.0, -2.0))
    assert moving.position_at([0.0, 1.0, 3.0]).tolist() == [[0, 0], [0, 0], [2, -4]]
    still = Track.from_samples("s", 0.5, [(0.0, (7, 7))])
    assert still.position_at(50.0).tolist() == [7, 7]


def test_arrays_are_read_only():
    track = Track.from_samples("a", 1.0, [(0.0, (0, 0)), (1.0, (1, 0))])
    with pytest.raises(ValueError):
        track.positions_m[0, 0] = 5.0


def test_observed_until_predicts_from_the_last_two_seen():
    turn = Track.from_samples("t", 1.0, [(0, (0, 0)), (10, (10, 0)), (20, (10, 10))])
    before_turn = turn.observed_until(10.0)
    assert before_turn.times_s.tolist() == [0.0, 10.0]
    assert before_turn.position_at(15.0).tolist() == [15.0, 0.0]  # the turn surprises it
    after_turn = turn.observed_until(12.0)
    assert after_turn.times_s.tolist() == [0.0, 10.0, 12.0]
    assert after_turn.position_at(15.0).tolist() == [10.0, 5.0]
    assert after_turn.position_at(30.0).tolist() == turn.position_at(30.0).tolist()
    # the past is kept exactly
    assert after_turn.position_at(5.0).tolist() == [5.0, 0.0]


def test_observed_until_of_a_stop_and_before_the_first_sample():
    stop = Track.from_samples("s", 1.0, [(0, (0, 0)), (4, (8, 0)), (10, (8, 0))])
    assert stop.observed_until(3.0).position_at(6.0).tolist() == [12.0, 0.0]
    assert stop.observed_until(5.0).position_at(6.0).tolist() == [8.0, 0.0]
    late = Track.from_samples("late", 1.0, [(5, (1, 1)), (6, (2, 1))])
    assert late.observed_until(2.0).position_at(9.0).tolist() == [1.0, 1.0]


@pytest.mark.parametrize(
    ("samples", "radius", "reason"),
    [
        ([], 1.0, "empty"),
        ([(0.0, (0, 0)), (0.0, (1, 1))], 1.0, "times_not_increasing"),
        ([(1.0, (0, 0)), (0.5, (1, 1))], 1.0, "times_not_increasing"),
        ([(0.0, (math.nan, 0))], 1.0, "not_finite"),
        ([(math.inf, (0, 0))], 1.0, "not_finite"),
        ([(0.0, (0, 0))], math.nan, "not_finite"),
        ([(0.0, (0, 0))], 0.0, "radius_not_positive"),
        ([(0.0, (0, 0))], -1.0, "radius_not_positive"),
        ([(0.0, (0, 0, 0))], 1.0, "bad_shape"),
        ([(0.0, "ab")], 1.0, "bad_shape"),
    ],
)
def test_bad_tracks_are_typed_errors(samples, radius, reason):
    with pytest.raises(InvalidTrackError) as caught:
        Track.from_samples("x-1", radius, samples)
    assert caught.value.reason == reason
    assert caught.value.obstacle_id == "x-1"
    assert caught.value.code == "invalid_track"
    assert isinstance(caught.value, PlanningError)


def test_bad_constant_velocity():
    with pytest.raises(InvalidTrackError) as caught:
        Track.constant_velocity("v", 1.0, 0.0, (0, 0), (np.inf, 0))
    assert caught.value.reason == "not_finite"


def test_shifted():
    track = Track.from_samples("a", 1.0, [(0.0, (0, 0)), (2.0, (2, 0))]).shifted(3.0)
    assert track.position_at(4.0).tolist() == [1.0, 0.0]
