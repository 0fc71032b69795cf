"""Separation while a flight meets a track's band: the span in closed form, the margin exact."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner import Track
from planner.core.timed_path import TimedPath
from planner.moving.movers import MoverPack, segment_margin
from planner.moving.separation import closest_approach
from planner.moving.vertical import (
    FlightHeights,
    margin_in_height,
    meeting_span,
    separations_in_height,
)


def _band(z_min_m: float, z_max_m: float) -> Track:
    return Track.from_samples("t", 1.0, [(0.0, (0.0, 0.0))], z_min_m=z_min_m, z_max_m=z_max_m)


def _vertical(z_from: float, z_to: float, seconds: float) -> FlightHeights:
    return FlightHeights(TimedPath([[0.0, 0.0]] * 2, [0.0, seconds]), np.array([z_from, z_to]))


@pytest.mark.parametrize(
    ("flight", "band", "span"),
    [
        (_vertical(0.0, 30.0, 10.0), (20.0, 40.0), (5.0, 10.0)),  # a climb into it from 15 m
        (_vertical(30.0, 0.0, 20.0), (0.0, 10.0), (10.0, 20.0)),  # a descent, below 15 m
        (_vertical(0.0, 60.0, 20.0), (20.0, 30.0), (5.0, 35.0 / 3.0)),  # through it
        (_vertical(40.0, 40.0, 9.0), (46.0, 300.0), None),  # a level over 5 m under it
        (_vertical(40.0, 40.0, 9.0), (44.0, 300.0), (0.0, 9.0)),  # a level within 5 m of it
        (_vertical(35.0, 60.0, 5.0), (0.0, 30.0), None),  # from its edge up: one instant
        (_vertical(0.0, 0.0, 9.0), (0.0, math.inf), (0.0, 9.0)),  # on the ground, every height
    ],
)
def test_the_span_a_flight_meets_a_band(flight, band, span):
    found = meeting_span(flight, 0, _band(*band), 5.0)
    assert found == (span if span is None else pytest.approx(span))


def test_the_margin_is_the_closest_approach_over_the_span_met():
    # a track across the map north of the depot at 2 m/s; the UAV waits 4 s, then climbs
    track = Track.from_samples(
        "x", 1.0, [(0.0, (-10.0, 3.0)), (6.0, (2.0, 3.0)), (12.0, (2.0, -9.0))], z_min_m=20.0
    )
    path = TimedPath([[0.0, 0.0]] * 3 + [[30.0, 0.0]], [0.0, 4.0, 14.0, 21.5])
    flight = FlightHeights(path, np.array([0.0, 0.0, 30.0, 30.0]))
    pack = MoverPack.of([track], 1.1)
    # from 15 m up: t = 9 s; the closed form over the rest of the flight, in plan view
    rest = TimedPath([[0.0, 0.0], [0.0, 0.0], [30.0, 0.0]], [9.0, 14.0, 21.5])
    distance, when = closest_approach(rest, track)
    found = margin_in_height(flight, pack, 5.0)
    assert (found.index, found.margin_m, found.time_s) == (
        0,
        pytest.approx(distance - 2.1),
        pytest.approx(when),
    )
    (separation,) = separations_in_height(flight, pack, 5.0)
    assert separation.distance_m == pytest.approx(distance)
    # before 9 s it passes closer in plan view (2 m at t = 7.5 s), under the band
    assert closest_approach(path, track) == pytest.approx((2.0, 7.5))
    assert distance == pytest.approx(math.hypot(2.0, 3.0))  # at t = 9 s, going away


def test_a_track_never_met_in_height_is_left_out():
    flight = _vertical(0.0, 10.0, 5.0)
    pack = MoverPack.of([_band(40.0, 60.0)], 1.1)
    assert separations_in_height(flight, pack, 5.0) == ()
    assert margin_in_height(flight, pack, 5.0).margin_m == math.inf


def _margins_by_loop(flight, pack, clearance_m):
    """The reference: each track's margin over its meeting spans, positions by np.interp."""
    found = []
    for k, track in enumerate(pack.tracks):
        best = (math.inf, math.nan)
        for segment in range(len(flight.path.times_s) - 1):
            span = meeting_span(flight, segment, track, clearance_m)
            if span is None:
                continue
            a, b = flight.path.position_at(span[0]), flight.path.position_at(span[1])
            got = segment_margin(*pack.arrays(), k, a[0], a[1], span[0], b[0], b[1], span[1])
            best = min(best, (float(got[0]), float(got[1])), key=lambda m: m[0])
        found.append(best)
    return found


def test_the_kernel_gives_the_loop_s_margins_to_the_bit():
    rng = np.random.default_rng(5)
    for _ in range(300):
        count = int(rng.integers(2, 8))
        times = np.sort(rng.choice([0.0, 1.0, 2.5, 4.0, 9.0], size=count))  # with repeats
        flight = FlightHeights(
            TimedPath(rng.uniform(-20, 20, (count, 2)), times),
            rng.choice([0.0, 10.0, 30.0], size=count),
        )
        tracks = [
            Track.from_samples(
                f"t{k}",
                1.0,
                [(0.0, tuple(rng.uniform(-20, 20, 2))), (6.0, tuple(rng.uniform(-20, 20, 2)))],
                z_min_m=float(rng.choice([0.0, 15.0])),
                z_max_m=float(rng.choice([math.inf, 25.0])),
            )
            for k in range(3)
        ]
        pack = MoverPack.of(tracks, 1.1)
        expected = _margins_by_loop(flight, pack, 5.0)
        met = [
            (track.id, max(margin + 2.1, 0.0), when)
            for track, (margin, when) in zip(tracks, expected, strict=True)
            if math.isfinite(margin)
        ]
        found = separations_in_height(flight, pack, 5.0)
        assert [(s.obstacle_id, s.distance_m, s.time_s) for s in found] == met
        least = margin_in_height(flight, pack, 5.0)
        assert least.margin_m == min(m for m, _ in expected)
