"""The UTM volumes bench: Flight Blender's padded box by hand, conflicts counted per pair."""

from __future__ import annotations

import math

import pytest

from bench.suites import utm_volumes
from planner import LocalFrame, Motion, TimedPath
from service.utm import VolumeSettings

FRAME = LocalFrame(9.99, 53.55)


def _flight(name: str, start: tuple[float, float], goal: tuple[float, float], t0: float) -> Motion:
    """At 4 m/s from start to goal, departing at t0, holding 30 s at the goal."""
    duration = math.dist(start, goal) / 4.0
    path = TimedPath([start, goal, goal], [t0, t0 + duration, t0 + duration + 30.0])
    return Motion(name, 0.5, 0.6, path)


def test_flight_blenders_box_is_the_padded_lon_lat_box_times_the_span():
    east = _flight("e", (0.0, 0.0), (400.0, 0.0), 0.0)  # 100 s of flight, 30 s of hold
    # metres per degree at 53.55 N on WGS84: 111,320 cos(lat) / sqrt(1 - e2 sin2) of longitude
    e2 = 0.00669438
    sin2 = math.sin(math.radians(53.55)) ** 2
    per_lon = math.pi / 180 * 6378137 * math.cos(math.radians(53.55)) / math.sqrt(1 - e2 * sin2)
    per_lat = math.pi / 180 * 6378137 * (1 - e2) / (1 - e2 * sin2) ** 1.5
    width = 400.0 + 2 * utm_volumes.PADDING_DEG * per_lon
    height = 2 * utm_volumes.PADDING_DEG * per_lat
    assert utm_volumes.flight_blender_area_time(east, FRAME) == pytest.approx(
        width * height * 130.0, rel=2e-3
    )


def test_measure_counts_the_pairs_whose_volumes_meet():
    crossing = [
        _flight("a", (0.0, 0.0), (400.0, 0.0), 0.0),
        _flight("b", (200.0, -200.0), (200.0, 200.0), 0.0),  # crosses a at (200, 0) at 50 s
        _flight("c", (200.0, -200.0), (200.0, 200.0), 500.0),  # the same, long after
    ]
    row = utm_volumes.measure("defaults", crossing, FRAME, VolumeSettings())
    assert (row.conflicting_pairs, row.pairs) == (1, 3)
    assert row.ratio < 1 / 5
    found = utm_volumes.meetings(crossing, VolumeSettings())
    assert [(m.first, m.second) for m in found] == [("a", "b")]
    assert found[0].closest_m == pytest.approx(0.0, abs=1e-6)
