"""Volumes meet exactly: outlines within 1 cm, open windows and bands; the first pair is found."""

from __future__ import annotations

import math

import numpy as np
import pytest

from service.utm import Circle, Volume, VolumeConflict, extent_of, first_conflict, volumes_meet


def _box(x0: float, y0: float, x1: float, y1: float, **when: float) -> Volume:
    band_time = {"lower_m": 0.0, "upper_m": 50.0, "start_s": 0.0, "end_s": 60.0, **when}
    outline = ((x0, y0), (x1, y0), (x1, y1), (x0, y1))
    return Volume(outline, None, **band_time)


def _disc(x: float, y: float, r: float, **when: float) -> Volume:
    band_time = {"lower_m": 0.0, "upper_m": 50.0, "start_s": 0.0, "end_s": 60.0, **when}
    return Volume((), Circle(x, y, r), **band_time)


@pytest.mark.parametrize(("gap_m", "meet"), [(0.0, True), (0.005, True), (0.02, False)])
def test_squares_meet_within_a_centimetre(gap_m, meet):
    assert volumes_meet(_box(0, 0, 10, 10), _box(10 + gap_m, 0, 20, 10)) is meet
    assert volumes_meet(_box(0, 0, 10, 10), _box(10 + gap_m, 10 + gap_m, 20, 20)) is meet


@pytest.mark.parametrize(("gap_m", "meet"), [(-1.0, True), (0.005, True), (0.02, False)])
def test_circles_meet_by_their_centres_and_a_polygon_by_its_distance(gap_m, meet):
    assert volumes_meet(_disc(0, 0, 3), _disc(3 + 4 + gap_m, 0, 4)) is meet
    diagonal = 5 + gap_m  # from the corner (10, 10) along the diagonal
    corner = 10 + diagonal / math.sqrt(2)
    assert volumes_meet(_box(0, 0, 10, 10), _disc(corner, corner, 5)) is meet
    assert volumes_meet(_disc(corner, corner, 5), _box(0, 0, 10, 10)) is meet


def test_touching_windows_and_touching_bands_do_not_meet():
    here = _box(0, 0, 10, 10)
    assert not volumes_meet(here, _box(0, 0, 10, 10, start_s=60, end_s=90))
    assert volumes_meet(here, _box(0, 0, 10, 10, start_s=59.999, end_s=90))
    assert not volumes_meet(here, _box(0, 0, 10, 10, lower_m=50, upper_m=80))
    assert volumes_meet(here, _box(0, 0, 10, 10, lower_m=49.999, upper_m=80))
    assert not volumes_meet(here, _disc(5, 5, 1, start_s=-10, end_s=0))


def _gap_of_boxes(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    """The distance between two axis-aligned boxes, by hand."""
    dx = max(0.0, b[0] - a[2], a[0] - b[2])
    dy = max(0.0, b[1] - a[3], a[1] - b[3])
    return math.hypot(dx, dy)


def test_random_boxes_meet_as_their_distance_by_hand_says():
    rng = np.random.default_rng(4)
    decided = {True: 0, False: 0}
    for _ in range(400):
        corners = rng.uniform(0, 30, size=(2, 2))
        a = (*corners.min(axis=0), *corners.max(axis=0))
        size = rng.uniform(1, 10, size=2)
        offset = a[2] + rng.choice([0.0, 0.004, 0.009, 0.011, 0.5]), rng.uniform(-5, 20)
        b = (offset[0], offset[1], offset[0] + size[0], offset[1] + size[1])
        expected = _gap_of_boxes(a, b) < 0.01
        assert volumes_meet(_box(*a), _box(*b)) is expected
        decided[expected] += 1
    assert min(decided.values()) > 50  # both answers were asked for


def _random_volumes(rng: np.random.Generator, count: int) -> list[Volume]:
    volumes = []
    for _ in range(count):
        x, y = rng.uniform(0, 300, 2)
        start, lower = rng.uniform(0, 300), rng.uniform(0, 100)
        when = {"start_s": start, "end_s": start + rng.uniform(1, 30)}
        when |= {"lower_m": lower, "upper_m": lower + rng.uniform(1, 20)}
        if rng.random() < 0.3:
            volumes.append(_disc(x, y, rng.uniform(1, 15), **when))
        else:
            volumes.append(_box(x, y, x + rng.uniform(1, 30), y + rng.uniform(1, 30), **when))
    return volumes


def _first_by_every_pair(mine: list[Volume], theirs: list[Volume]) -> VolumeConflict | None:
    for i, a in enumerate(mine):
        for j, b in enumerate(theirs):
            if volumes_meet(a, b):
                return VolumeConflict(i, j, max(a.start_s, b.start_s), min(a.end_s, b.end_s))
    return None


@pytest.mark.parametrize(("mine", "theirs"), [(30, 30), (5, 200), (150, 150)])
def test_first_conflict_is_the_lowest_pair_every_pair_would_find(mine, theirs):
    rng = np.random.default_rng(mine * 1000 + theirs)
    found = 0
    for _ in range(6):
        a, b = _random_volumes(rng, mine), _random_volumes(rng, theirs)
        expected = _first_by_every_pair(a, b)
        assert first_conflict(a, b) == expected
        found += expected is not None
    assert found >= 2  # conflicts were there to be found
    assert first_conflict([], b) is None and first_conflict(a, []) is None


def test_the_prefilter_keeps_boxes_a_centimetre_apart():
    beside = [_box(100, 0, 110, 10)] * 80 + [_box(10.005, 0, 20, 10)]  # many: an STRtree
    assert first_conflict([_box(0, 0, 10, 10)], beside) == VolumeConflict(0, 80, 0.0, 60.0)
    assert first_conflict([_box(0, 0, 10, 10)], beside[:1] + beside[-1:]) == VolumeConflict(
        0, 1, 0.0, 60.0
    )


def test_extent_holds_every_volume():
    volumes = [_box(0, 5, 10, 10, start_s=3, end_s=9), _disc(20, 0, 2, start_s=1, end_s=4)]
    assert extent_of(volumes) == (0.0, -2.0, 22.0, 10.0, 1.0, 9.0)
    with pytest.raises(ValueError, match="no volumes"):
        extent_of([])
