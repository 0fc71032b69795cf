"""A flown path's volumes hold the whole flight, early or late, within the vertex limit, tightly."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from service.utm import (
    FlownPath,
    Volume,
    VolumeSettings,
    area_time,
    reserved_area_time,
    volumes_of_path,
)
from service.utm.volume_types import Circle, shape_of


def _random_flight(seed: int, legs: int = 12) -> FlownPath:
    """Random legs at 2-15 m/s over 400 m, with waits and vertical legs between some of them."""
    rng = np.random.default_rng(seed)
    points, heights, times = [np.zeros(2)], [30.0], [1_700_000_000.0]
    for _ in range(legs):
        kind = rng.choice(["fly", "wait", "climb"], p=[0.6, 0.2, 0.2])
        point, height = points[-1], heights[-1]
        if kind == "fly":
            point = rng.uniform(-200, 200, 2)
            duration = float(np.hypot(*(point - points[-1]))) / rng.uniform(2, 15)
        elif kind == "wait":
            duration = float(rng.uniform(1, 40))
        else:
            height = float(rng.uniform(0, 100))
            duration = abs(height - heights[-1]) / 3 + 0.1
        points.append(point)
        heights.append(height)
        times.append(times[-1] + duration)
    hold = float(rng.uniform(0, 40))
    reach = float(rng.uniform(0.3, 6))
    return FlownPath(np.array(points), np.array(heights), np.array(times), reach, times[-1] + hold)


def _position(path: FlownPath, t: float) -> tuple[np.ndarray, float]:
    """Where the nominal flight is at ``t`` (before it: its start; after it: its last point)."""
    times = path.times_s
    x = np.interp(t, times, path.points_m[:, 0])
    y = np.interp(t, times, path.points_m[:, 1])
    return np.array([x, y]), float(np.interp(t, times, path.heights_m))


def _uncovered_instants(path: FlownPath, volumes: tuple[Volume, ...], settings: VolumeSettings):
    """Instants at which the flight, early or late by up to the time uncertainty, is not held.

    Held means: some volume active then has the whole disc of reach + position uncertainty
    (its centre inside the outline, the outline's boundary at least that far from it) and the
    height widened by the vertical uncertainty (floored at 0) within its band.
    """
    reach = path.reach_m + settings.position_uncertainty_m
    shapes = [shape_of(v) for v in volumes]
    for shape in shapes:
        shapely.prepare(shape)
    u = settings.time_uncertainty_s
    flight = np.linspace(path.times_s[0], path.hold_until_s, 400)
    missing = []
    for t in np.concatenate([flight, path.times_s]):
        for delay in (-u, -u / 2, 0.0, u / 2, u):
            now = t + delay
            if now > path.hold_until_s:  # it holds until then, early or late
                continue
            point, height = _position(path, t)
            if not any(
                v.start_s <= now <= v.end_s
                and v.lower_m <= max(0.0, height - settings.vertical_uncertainty_m)
                and height + settings.vertical_uncertainty_m <= v.upper_m
                and shape.contains(shapely.Point(point))
                and shape.exterior.distance(shapely.Point(point)) >= reach - 1e-9
                for v, shape in zip(volumes, shapes, strict=True)
            ):
                missing.append((float(t), delay))
    return missing


@pytest.mark.parametrize("seed", range(8))
def test_the_volumes_hold_the_whole_flight_early_or_late(seed):
    path = _random_flight(seed)
    settings = VolumeSettings()
    volumes = volumes_of_path(path, settings)
    assert _uncovered_instants(path, volumes, settings) == []
    longest = settings.max_volume_s + 2 * settings.time_uncertainty_s + 1e-9
    waits = [v for v in volumes if v.vertex_count == 4 * settings.quarter_segments]  # one point
    assert all(v.end_s - v.start_s <= longest for v in volumes if v not in waits)
    assert volumes[-1].end_s == pytest.approx(max(path.hold_until_s, path.times_s[-1] + 5.0))


def test_each_outline_holds_shapelys_fine_buffer_of_its_stretch():
    path = _random_flight(3, legs=30)
    settings = VolumeSettings(max_volume_s=1e6)  # one stretch: the whole polyline
    (flight, *_) = volumes_of_path(path, settings)
    reach = path.reach_m + settings.position_uncertainty_m
    fine = shapely.LineString(path.points_m).buffer(reach, quad_segs=256)
    assert fine.difference(shape_of(flight)).area <= 1e-9 * fine.area


def test_a_straight_stretch_is_the_circumscribing_stadium():
    """Offset sides at R, two half 12-gons of circumradius R = r / cos(15 deg): 2RL + 3R^2."""
    path = FlownPath(
        np.array([[0.0, 0.0], [40.0, 0.0]]), np.array([30.0, 30.0]), np.array([0.0, 10.0]), 1.1, 10
    )
    (volume,) = volumes_of_path(path, VolumeSettings())
    circumradius = (1.1 + 2.0 + 0.01) / math.cos(math.pi / 12)  # with the 1 cm simplification
    assert volume.vertex_count == 14
    assert shapely.is_ccw(shapely.LinearRing(volume.outline))
    assert shape_of(volume).area == pytest.approx(2 * circumradius * 40 + 3 * circumradius**2)
    assert (volume.lower_m, volume.upper_m, volume.start_s, volume.end_s) == (25, 35, -5, 15)


def test_the_band_is_floored_at_the_ground_and_a_climb_is_one_stretch():
    path = FlownPath(np.zeros((2, 2)), np.array([2.0, 40.0]), np.array([0.0, 8.0]), 1.0, 8.0)
    (volume,) = volumes_of_path(path, VolumeSettings())
    assert (volume.lower_m, volume.upper_m) == (0.0, 45.0)
    assert volume.vertex_count == 12


def test_a_long_wait_and_the_hold_are_one_volume_each():
    points = np.array([[0.0, 0.0], [0.0, 0.0], [50.0, 0.0]])
    path = FlownPath(points, np.full(3, 30.0), np.array([0.0, 60.0, 70.0]), 1.0, 130.0)
    volumes = volumes_of_path(path, VolumeSettings())
    assert [(v.start_s, v.end_s) for v in volumes] == [(-5, 65), (55, 75), (65, 130)]


def test_a_very_long_path_stays_within_the_vertex_limit_and_covered():
    rng = np.random.default_rng(5)
    turns = rng.uniform(-500, 500, size=(3000, 2))
    times = np.arange(3000) * 20.0
    path = FlownPath(turns, np.full(3000, 30.0), times, 1.1, times[-1] + 30)
    settings = VolumeSettings()
    volumes = volumes_of_path(path, settings)
    assert sum(v.vertex_count for v in volumes) <= settings.max_vertices
    assert sum(
        v.vertex_count for v in volumes_of_path(path, VolumeSettings(max_vertices=10**9))
    ) > (settings.max_vertices)
    short = FlownPath(turns[:60], np.full(60, 30.0), times[:60], 1.1, times[59] + 30)
    assert _uncovered_instants(short, volumes_of_path(short, settings), settings) == []


def test_a_tight_vertex_limit_simplifies_and_still_covers():
    path = _random_flight(2, legs=40)
    settings = VolumeSettings(max_vertices=40)
    volumes = volumes_of_path(path, settings)
    assert sum(v.vertex_count for v in volumes) <= 40
    assert _uncovered_instants(path, volumes, settings) == []


def test_bad_paths_and_settings_are_refused():
    with pytest.raises(ValueError, match="never decrease"):
        FlownPath(np.zeros((2, 2)), np.zeros(2), np.array([1.0, 0.0]), 1.0, 0.0)
    with pytest.raises(ValueError, match="n >= 1"):
        FlownPath(np.zeros((2, 2)), np.zeros(3), np.zeros(2), 1.0, 0.0)
    with pytest.raises(ValueError, match="vertices"):
        VolumeSettings(max_vertices=10)
    with pytest.raises(ValueError, match="exactly one"):
        Volume((), None, 0, 1, 0, 1)


def _square(x: float, y: float, side: float) -> tuple[tuple[float, float], ...]:
    return ((x, y), (x + side, y), (x + side, y + side), (x, y + side))


def test_reserved_area_time_of_overlapping_boxes_by_hand():
    a = Volume(_square(0, 0, 10), None, 0, 50, 0, 10)  # 100 m2 over [0, 10]
    b = Volume(_square(5, 0, 10), None, 0, 50, 5, 20)  # 100 m2 over [5, 20], half over a's
    c = Volume(_square(100, 100, 2), None, 0, 50, 30, 31)  # 4 m2 for 1 s, alone
    # [0, 5]: 100 x 5; [5, 10]: 150 x 5; [10, 20]: 100 x 10; [30, 31]: 4 x 1
    assert reserved_area_time((a, b, c)) == pytest.approx(500 + 750 + 1000 + 4)
    assert reserved_area_time(()) == 0.0


def test_reserved_area_time_of_a_circle():
    disc = Volume((), Circle(0, 0, 10), 0, 50, 0, 2)
    assert reserved_area_time((disc,)) == pytest.approx(2 * math.pi * 100, rel=1e-3)


def test_reserved_area_time_of_three_stacked_squares_by_hand():
    # inclusion-exclusion down to the triple: a, b, c over [0, 10], each shifted 5 m east:
    # the union is 20 x 10 m minus nothing = 200 m2, and b alone over [10, 20] adds 100 x 10
    a = Volume(_square(0, 0, 10), None, 0, 50, 0, 10)
    b = Volume(_square(5, 0, 10), None, 0, 50, 0, 20)
    c = Volume(_square(2.5, 0, 10), None, 0, 50, 0, 10)
    assert reserved_area_time((a, b, c)) == pytest.approx(150 * 10 + 100 * 10)


@pytest.mark.parametrize("seed", range(12))
def test_reserved_area_time_agrees_with_the_span_by_span_union(seed):
    volumes = volumes_of_path(_random_flight(seed), VolumeSettings())
    swept = area_time._sweep(area_time._prisms(volumes))
    assert reserved_area_time(volumes) == pytest.approx(swept, rel=1e-9)


def test_reserved_area_time_of_a_pile_of_volumes_falls_back_to_the_sweep():
    # 40 squares over one another for the same minute: 2^40 meeting sets; the sweep answers
    pile = tuple(Volume(_square(0.1 * k, 0, 10), None, 0, 50, 0, 60) for k in range(40))
    assert area_time._inclusion_exclusion(area_time._prisms(pile), 8 * 40) is None
    assert reserved_area_time(pile) == pytest.approx((10 + 3.9) * 10 * 60)
