"""conflict_between's box pre-filter never drops a conflict.

The same answers as the closest approach alone, on random crossing motions.
"""

from __future__ import annotations

import numpy as np

from planner.core.timed_path import TimedPath
from planner.fleet.airspace import FleetSeparation, Motion, conflict_between
from planner.moving.separation import closest_approach
from planner.moving.tracks import Track


def _closest_only(a: Motion, b: Motion, separation: FleetSeparation):
    """The check without any pre-filter: the closest approach over the common span."""
    start, end = max(a.start_s, b.start_s), min(a.end_s, b.end_s)
    if start > end:
        return None
    samples = [
        (float(t), (float(x), float(y)))
        for t, (x, y) in zip(b.path.times_s, b.path.points, strict=True)
    ]
    keep = [samples[0]] + [s for p, s in zip(samples, samples[1:], strict=False) if s[0] > p[0]]
    track = Track.from_samples(b.id, b.radius_m, keep, velocity_after_mps=(0.0, 0.0))
    distance, when = closest_approach(a.path.between(start, end), track)
    return (distance, when) if distance < separation.required_m(a, b) else None


def _motion(rng: np.random.Generator, name: str) -> Motion:
    count = int(rng.integers(2, 6))
    points = rng.uniform(0, 60, (count, 2))
    steps = rng.uniform(0.0, 8.0, count - 1)  # a zero step is a jump in time, a wait repeats
    times = rng.uniform(0, 20) + np.concatenate([[0.0], np.cumsum(steps)])
    return Motion(name, 0.5, float(rng.uniform(0, 3)), TimedPath(points, times))


def test_boxes_keep_every_conflict_and_its_closest_approach():
    rng = np.random.default_rng(23)
    separation = FleetSeparation(horizontal_m=4.0)
    found = 0
    for _ in range(1500):
        a, b = _motion(rng, "a"), _motion(rng, "b")
        expected = _closest_only(a, b, separation)
        got = conflict_between(a, b, separation)
        if expected is None:
            assert got is None
        else:
            found += 1
            assert got is not None and (got.distance_m, got.time_s) == expected
    assert 100 < found < 1400  # both answers are common in the sample
