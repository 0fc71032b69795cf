"""The packed movers' kernels (:class:`planner.moving.movers.MoverPack`) against the closed form.

A path's margin to the movers and its separation from each, as the kernels compute them, match
:func:`planner.moving.separation.closest_approach` on random paths and tracks.
"""

import numpy as np
import pytest

from planner import TimedPath, Track
from planner.moving.movers import MoverPack, path_margin
from planner.moving.separation import closest_approach


def test_kernel_margin_matches_the_closed_form():
    rng = np.random.default_rng(3)
    for _ in range(100):
        times = np.cumsum(rng.uniform(0.0, 2.0, 5))
        points = rng.uniform(-10, 10, (5, 2))
        samples = [
            (float(t), p)
            for t, p in zip(
                np.cumsum(rng.uniform(0.1, 3.0, 3)) - 1.0, rng.uniform(-10, 10, (3, 2)), strict=True
            )
        ]
        track = Track.from_samples("r", 0.7, samples)
        pack = MoverPack.of([track], 1.1)
        margin, k, when = path_margin(*pack.arrays(), times, points, 0, len(times) - 1)
        assert pack.margin(TimedPath(points, times)) == (margin, k, when)
        distance, _ = closest_approach(TimedPath(points, times), track)
        assert k == 0
        assert margin == pytest.approx(distance - 1.8, abs=1e-9)


def test_kernel_separations_match_the_closed_form():
    from planner.moving.separation import separations

    rng = np.random.default_rng(5)
    for _ in range(50):
        times = np.cumsum(rng.uniform(0.0, 2.0, int(rng.integers(1, 6))))
        points = rng.uniform(-10, 10, (len(times), 2))
        tracks = [
            Track.from_samples(
                f"r{k}",
                0.7,
                [
                    (float(t), p)
                    for t, p in zip(
                        np.cumsum(rng.uniform(0.1, 3.0, 3)) - 1.0,
                        rng.uniform(-10, 10, (3, 2)),
                        strict=True,
                    )
                ],
            )
            for k in range(3)
        ]
        path = TimedPath(points, times)
        kernel = MoverPack.of(tracks, 1.1).separations(path)
        reference = separations(path, tracks)
        for ours, theirs in zip(kernel, reference, strict=True):
            assert ours.obstacle_id == theirs.obstacle_id
            assert ours.distance_m == pytest.approx(theirs.distance_m, abs=1e-9)


def test_keeps_says_what_the_margin_says():
    # tracks held at their ends (boxes) and ones moving on after their last sample (no box)
    rng = np.random.default_rng(8)
    broken = 0
    for _ in range(2000):
        tracks = []
        for k in range(int(rng.integers(1, 5))):
            times = np.unique(rng.uniform(-5.0, 20.0, int(rng.integers(1, 4))))
            samples = [(float(t), tuple(rng.uniform(-30, 30, 2))) for t in times]
            after = (0.0, 0.0) if rng.random() < 0.6 else tuple(rng.uniform(-2, 2, 2))
            radius = float(rng.uniform(0.3, 4.0))
            tracks.append(Track.from_samples(f"t{k}", radius, samples, velocity_after_mps=after))
        pack = MoverPack.of(tracks, 1.1)
        times = np.sort(rng.choice([0.0, 1.0, 3.0, 6.0, 10.0], size=int(rng.integers(1, 6))))
        path = TimedPath(rng.uniform(-30, 30, (len(times), 2)), times)
        keeps = pack.margin(path)[0] >= 0
        assert pack.keeps(path) == keeps
        broken += not keeps
    assert 200 < broken < 1800  # both answers are tried
